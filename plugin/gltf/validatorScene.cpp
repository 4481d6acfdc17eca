// Scene rules of the validation pass: meshes and primitives, nodes and scenes (loops,
// parents, roots), skins, animations (validatorChecker.h).
#include <optional>
#include <regex>

#include "validatorChecker.h"

namespace hdgltf::gltf::validation {

void Checker::Meshes() {
  const json* a = Array("meshes");
  static const std::regex semantic(R"(^(POSITION|NORMAL|TANGENT|(TEXCOORD|COLOR|JOINTS|WEIGHTS)_(0|[1-9][0-9]*)|_.*)$)");
  for (std::size_t i = 0; a && i < a->size(); ++i) {
    const json& mesh = (*a)[i];
    if (!mesh.is_object()) continue;
    const std::string ptr = "/meshes/" + std::to_string(i);
    const json* prims = Prop(mesh, ptr, "primitives", Kind::Array, true);
    if (!prims) continue;
    if (prims->empty()) Error("EMPTY_ENTITY", ptr + "/primitives", "entity cannot be empty");
    std::optional<std::size_t> targets;
    for (std::size_t p = 0; p < prims->size(); ++p) {
      const json& prim = (*prims)[p];
      const std::string pp = ptr + "/primitives/" + std::to_string(p);
      if (!prim.is_object()) continue;
      const json* attrs = Prop(prim, pp, "attributes", Kind::Object, true);
      InList<int>(prim, pp, "mode", {0, 1, 2, 3, 4, 5, 6}, Severity::Error);
      if (prim.contains("indices") && RefProp(prim, pp, "indices", "accessors")) {
        if (const json* ix = Element("accessors", prim["indices"])) {
          const int ct = ix->value("componentType", 0);
          if (ix->value("type", std::string()) != "SCALAR" || (ct != 5121 && ct != 5123 && ct != 5125)) {
            Error("MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT", pp + "/indices", "indices must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
          }
        }
      }
      if (prim.contains("material")) RefProp(prim, pp, "material", "materials");
      if (!attrs) continue;
      if (attrs->empty()) Error("EMPTY_ENTITY", pp + "/attributes", "entity cannot be empty");
      std::optional<double> count;
      std::set<int> texcoords;
      int joints = 0, weights = 0;
      for (auto it = attrs->begin(); it != attrs->end(); ++it) {
        const std::string ap = pp + "/attributes/" + Escape(it.key());
        if (!std::regex_match(it.key(), semantic)) {
          Error("MESH_PRIMITIVE_INVALID_ATTRIBUTE", ap, "invalid attribute name '" + it.key() + "'");
          continue;
        }
        if (it.key().rfind("TEXCOORD_", 0) == 0) texcoords.insert(std::stoi(it.key().substr(9)));
        joints += it.key().rfind("JOINTS_", 0) == 0;
        weights += it.key().rfind("WEIGHTS_", 0) == 0;
        if (!Ref(*it, ap, "accessors")) continue;
        const json* acc = Element("accessors", *it);
        if (!acc) continue;
        if (it.key() == "POSITION" && (!acc->contains("min") || !acc->contains("max"))) {
          Error("MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS", ap, "accessor.min and accessor.max must be defined for a POSITION accessor");
        }
        if (acc->contains("count") && (*acc)["count"].is_number()) {
          if (count && *count != (*acc)["count"].get<double>()) {
            Error("MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT", ap, "all accessors of the same primitive must have the same count");
          }
          count = (*acc)["count"].get<double>();
        }
      }
      if (joints != weights) Error("MESH_PRIMITIVE_JOINTS_WEIGHTS_MISMATCH", pp + "/attributes", "the numbers of JOINTS and WEIGHTS sets differ");
      if (attrs->contains("TANGENT") && !attrs->contains("NORMAL")) {
        Add("MESH_PRIMITIVE_TANGENT_WITHOUT_NORMAL", Severity::Warning, pp + "/attributes", "TANGENT without NORMAL");
      }
      if (!attrs->contains("POSITION")) Add("MESH_PRIMITIVE_NO_POSITION", Severity::Warning, pp + "/attributes", "no POSITION attribute");
      if (prim.contains("material")) {
        if (const json* m = Element("materials", prim["material"])) {
          for (int set : TexCoordsOf(*m)) {
            if (!texcoords.count(set)) {
              Error("MESH_PRIMITIVE_TOO_FEW_TEXCOORDS", pp + "/material", "the material reads TEXCOORD_" + std::to_string(set) + ", which the primitive lacks");
            }
          }
          // A tangent space: given (TANGENT), or generated from the normal texture's UVs
          // (MikkTSpace, §3.7.2.1); anisotropy and a clearcoat normal map need one.
          if (!attrs->contains("TANGENT")) {
            const json& ext = m->value("extensions", json::object());
            const bool needs = ext.is_object() && (ext.contains("KHR_materials_anisotropy") ||
                                                   (ext.value("KHR_materials_clearcoat", json::object()).is_object() &&
                                                    ext.value("KHR_materials_clearcoat", json::object()).contains("clearcoatNormalTexture")));
            if (m->contains("normalTexture")) {
              Add("MESH_PRIMITIVE_GENERATED_TANGENT_SPACE", Severity::Info, pp + "/material",
                  "the material's normal texture needs a tangent space, which the primitive lacks: it is generated (MikkTSpace)");
            } else if (needs) {
              Error("MESH_PRIMITIVE_NO_TANGENT_SPACE", pp + "/material",
                    "the material needs a tangent space, which the primitive lacks and no normal texture can generate");
            }
          }
        }
      }
      if (const json* t = Prop(prim, pp, "targets", Kind::Array)) {
        if (t->empty()) Error("EMPTY_ENTITY", pp + "/targets", "entity cannot be empty");
        for (std::size_t k = 0; k < t->size(); ++k) {
          if (!(*t)[k].is_object()) continue;
          for (auto it = (*t)[k].begin(); it != (*t)[k].end(); ++it) {
            const std::string tp = pp + "/targets/" + std::to_string(k) + "/" + Escape(it.key());
            if (!attrs->contains(it.key())) Error("MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR", tp, "the primitive does not define this attribute");
            Ref(*it, tp, "accessors");
          }
        }
        if (targets && *targets != t->size()) Error("MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT", pp + "/targets", "all primitives must have the same number of morph targets");
        targets = t->size();
      } else {
        if (targets && *targets != 0) Error("MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT", pp, "all primitives must have the same number of morph targets");
        targets = 0;
      }
    }
    if (const json* w = Prop(mesh, ptr, "weights", Kind::Array); w && targets && w->size() != *targets) {
      Error("MESH_INVALID_WEIGHTS_COUNT", ptr + "/weights", "the weights array has " + std::to_string(w->size()) + " entries, the mesh " +
                                                             std::to_string(*targets) + " morph targets");
    }
  }
}


void Checker::Nodes() {
  const json* a = Array("nodes");
  std::vector<int>& parent = _parent;
  parent.assign(a ? a->size() : 0, -1);
  for (std::size_t i = 0; a && i < a->size(); ++i) {
    const json& n = (*a)[i];
    if (!n.is_object()) continue;
    const std::string ptr = "/nodes/" + std::to_string(i);
    if (n.contains("mesh")) RefProp(n, ptr, "mesh", "meshes");
    if (n.contains("camera")) RefProp(n, ptr, "camera", "cameras");
    if (n.contains("skin")) RefProp(n, ptr, "skin", "skins");
    const json* matrix = NumberArray(n, ptr, "matrix", {16});
    NumberArray(n, ptr, "translation", {3});
    NumberArray(n, ptr, "scale", {3});
    if (const json* r = NumberArray(n, ptr, "rotation", {4})) {
      double len = 0;
      for (const json& c : *r) len += c.get<double>() * c.get<double>();
      if (std::abs(std::sqrt(len) - 1.0) > 6e-4) Error("ROTATION_NON_UNIT", ptr + "/rotation", "the rotation quaternion must be normalized");
    }
    if (matrix && (n.contains("translation") || n.contains("rotation") || n.contains("scale"))) {
      Error("NODE_MATRIX_TRS", ptr, "a node can have either a matrix or translation/rotation/scale");
    }
    if (const json* children = Prop(n, ptr, "children", Kind::Array)) {
      if (children->empty()) Error("EMPTY_ENTITY", ptr + "/children", "entity cannot be empty");
      std::set<std::int64_t> seen;
      for (std::size_t c = 0; c < children->size(); ++c) {
        const std::string cp = ptr + "/children/" + std::to_string(c);
        if (!Ref((*children)[c], cp, "nodes")) continue;
        const auto child = (*children)[c].get<std::int64_t>();
        if (!seen.insert(child).second) {
          Error("DUPLICATE_ELEMENTS", cp, "duplicate element");
          continue;
        }
        if (parent[std::size_t(child)] >= 0) Error("NODE_PARENT_OVERRIDE", cp, "value overrides the parent of node " + std::to_string(child));
        else parent[std::size_t(child)] = int(i);
      }
    }
    if (n.contains("weights") && n.contains("mesh")) {
      if (const json* mesh = Element("meshes", n["mesh"]); mesh && n["weights"].is_array() && n["weights"].size() != MorphTargetsOf(*mesh)) {
        Error("NODE_WEIGHTS_INVALID", ptr + "/weights", "the weights array does not match the mesh's " + std::to_string(MorphTargetsOf(*mesh)) + " morph targets");
      }
    }
  }
  // Loops: follow each node's parents (iteratively; the parent links form a forest unless
  // the children lists make a cycle).
  std::vector<int> state(parent.size(), 0);  // 0 unvisited, 1 on the current path, 2 done
  for (std::size_t start = 0; start < parent.size(); ++start) {
    std::vector<std::size_t> path;
    std::size_t n = start;
    while (true) {
      if (state[n] == 2) break;
      if (state[n] == 1) {
        Error("NODE_LOOP", "/nodes/" + std::to_string(n), "the node is part of a node loop");
        break;
      }
      state[n] = 1;
      path.push_back(n);
      if (parent[n] < 0) break;
      n = std::size_t(parent[n]);
    }
    for (std::size_t p : path) state[p] = 2;
  }
  const json* scenes = Array("scenes");
  for (std::size_t s = 0; scenes && s < scenes->size(); ++s) {
    const std::string sp = "/scenes/" + std::to_string(s);
    if (!(*scenes)[s].is_object()) continue;
    const json* nodes = Prop((*scenes)[s], sp, "nodes", Kind::Array);
    if (!nodes) continue;
    if (nodes->empty()) Error("EMPTY_ENTITY", sp + "/nodes", "entity cannot be empty");
    std::set<std::int64_t> seen;
    for (std::size_t k = 0; k < nodes->size(); ++k) {
      const std::string np = sp + "/nodes/" + std::to_string(k);
      if (!Ref((*nodes)[k], np, "nodes")) continue;
      const auto node = (*nodes)[k].get<std::int64_t>();
      if (!seen.insert(node).second) Error("DUPLICATE_ELEMENTS", np, "duplicate element");
      else if (parent[std::size_t(node)] >= 0) Error("SCENE_NON_ROOT_NODE", np, "node " + std::to_string(node) + " is not a root node");
    }
  }
  if (_root.contains("scene")) RefProp(_root, "", "scene", "scenes");
}

// The joints share a root (the topmost ancestor of each is the same node), and the
// skeleton, when given, is an ancestor of (or is) every joint. Walks are bounded: past 10^7
// steps over the hierarchy (an adversarial depth) the rule is not applied.
void Checker::SkinHierarchy(const json& skin, const std::string& ptr, const json* joints, bool skeleton) {
  if (!joints || joints->empty() || _parent.empty()) return;
  std::size_t budget = 10000000;
  auto up = [&](std::size_t n, std::size_t target, bool& found) {  // n's topmost ancestor; found: passed `target`
    found = n == target;
    for (std::size_t steps = 0; _parent[n] >= 0; ++steps) {
      if (steps > _parent.size() || budget == 0) return std::size_t(-1);  // a loop (NODE_LOOP) or no budget left
      --budget;
      n = std::size_t(_parent[n]);
      found = found || n == target;
    }
    return n;
  };
  const std::size_t sk = skeleton ? skin["skeleton"].get<std::size_t>() : std::size_t(-1);
  std::size_t root = std::size_t(-1);
  for (std::size_t j = 0; j < joints->size(); ++j) {
    const json& v = (*joints)[j];
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::size_t>() >= _parent.size()) return;
    bool passed = false;
    const std::size_t r = up(v.get<std::size_t>(), sk, passed);
    if (r == std::size_t(-1)) return;
    if (j == 0) root = r;
    if (r != root) {
      Error("SKIN_NO_COMMON_ROOT", ptr + "/joints", "joints do not have a common root (joint " + std::to_string(j) + " is under another root)");
      return;
    }
    if (skeleton && !passed) {
      Error("SKIN_SKELETON_INVALID", ptr + "/skeleton", "the skeleton node is not an ancestor of joint " + std::to_string(j));
      return;
    }
  }
}

void Checker::Skins() {
  // A node's skin needs a mesh with joints, and a mesh with joints a skin.
  const json* nodes = Array("nodes");
  for (std::size_t i = 0; nodes && i < nodes->size(); ++i) {
    const json& n = (*nodes)[i];
    if (!n.is_object() || !n.contains("mesh")) continue;
    const json* mesh = Element("meshes", n["mesh"]);
    if (!mesh || !mesh->contains("primitives") || !(*mesh)["primitives"].is_array()) continue;
    bool skinned = false;
    for (const json& p : (*mesh)["primitives"]) {
      const auto attrs = p.is_object() ? p.find("attributes") : p.end();
      skinned = skinned || (p.is_object() && attrs != p.end() && attrs->is_object() && attrs->contains("JOINTS_0"));
    }
    const std::string ptr = "/nodes/" + std::to_string(i);
    if (n.contains("skin") && !skinned) Error("NODE_SKIN_WITH_NON_SKINNED_MESH", ptr, "the node has a skin, but its mesh has no joints data");
    if (!n.contains("skin") && skinned) Add("NODE_SKINNED_MESH_WITHOUT_SKIN", Severity::Warning, ptr, "the node's mesh is skinned, but the node has no skin");
  }
  const json* a = Array("skins");
  for (std::size_t i = 0; a && i < a->size(); ++i) {
    const json& s = (*a)[i];
    if (!s.is_object()) continue;
    const std::string ptr = "/skins/" + std::to_string(i);
    const json* joints = Prop(s, ptr, "joints", Kind::Array, true);
    if (joints && joints->empty()) Error("EMPTY_ENTITY", ptr + "/joints", "entity cannot be empty");
    for (std::size_t j = 0; joints && j < joints->size(); ++j) Ref((*joints)[j], ptr + "/joints/" + std::to_string(j), "nodes");
    const bool skeleton = s.contains("skeleton") && RefProp(s, ptr, "skeleton", "nodes");
    SkinHierarchy(s, ptr, joints, skeleton);
    if (s.contains("inverseBindMatrices") && RefProp(s, ptr, "inverseBindMatrices", "accessors")) {
      const json* ibm = Element("accessors", s["inverseBindMatrices"]);
      if (ibm && (ibm->value("type", std::string()) != "MAT4" || ibm->value("componentType", 0) != 5126)) {
        Error("SKIN_IBM_INVALID_FORMAT", ptr + "/inverseBindMatrices", "inverse bind matrices must be MAT4 of FLOAT");
      }
      if (ibm && joints && ibm->value("count", 0.0) < double(joints->size())) {
        Error("INVALID_IBM_ACCESSOR_COUNT", ptr + "/inverseBindMatrices", "the accessor must have at least " + std::to_string(joints->size()) + " elements");
      }
    }
  }
}

void Checker::Animations() {
  const json* a = Array("animations");
  for (std::size_t i = 0; a && i < a->size(); ++i) {
    const json& anim = (*a)[i];
    if (!anim.is_object()) continue;
    const std::string ptr = "/animations/" + std::to_string(i);
    const json* channels = Prop(anim, ptr, "channels", Kind::Array, true);
    const json* samplers = Prop(anim, ptr, "samplers", Kind::Array, true);
    if (channels && channels->empty()) Error("EMPTY_ENTITY", ptr + "/channels", "entity cannot be empty");
    if (samplers && samplers->empty()) Error("EMPTY_ENTITY", ptr + "/samplers", "entity cannot be empty");
    for (std::size_t s = 0; samplers && s < samplers->size(); ++s) {
      const json& smp = (*samplers)[s];
      if (!smp.is_object()) continue;
      const std::string sp = ptr + "/samplers/" + std::to_string(s);
      InList<std::string>(smp, sp, "interpolation", {"LINEAR", "STEP", "CUBICSPLINE"});
      if (RefProp(smp, sp, "input", "accessors", true)) {
        const json* in = Element("accessors", smp["input"]);
        if (in && (!in->contains("min") || !in->contains("max"))) {
          Error("ANIMATION_SAMPLER_INPUT_ACCESSOR_WITHOUT_BOUNDS", sp + "/input", "accessor.min and accessor.max must be defined for an animation input");
        }
        if (in && (in->value("type", std::string()) != "SCALAR" || in->value("componentType", 0) != 5126)) {
          Error("ANIMATION_SAMPLER_INPUT_ACCESSOR_INVALID_FORMAT", sp + "/input", "an animation input must be SCALAR of FLOAT");
        }
      }
      RefProp(smp, sp, "output", "accessors", true);
    }
    std::set<std::pair<std::int64_t, std::string>> targets;
    for (std::size_t c = 0; channels && c < channels->size(); ++c) {
      const json& ch = (*channels)[c];
      if (!ch.is_object()) continue;
      const std::string cp = ptr + "/channels/" + std::to_string(c);
      const bool sampler = RefPropLocal(ch, cp, "sampler", samplers);
      const json* target = Prop(ch, cp, "target", Kind::Object, true);
      if (!target) continue;
      const std::string tp = cp + "/target";
      const json* path = Prop(*target, tp, "path", Kind::String, true);
      InList<std::string>(*target, tp, "path", {"translation", "rotation", "scale", "weights"});
      if (!target->contains("node") || !RefProp(*target, tp, "node", "nodes") || !path) continue;
      const auto nodeIndex = (*target)["node"].get<std::int64_t>();
      const std::string p = path->get<std::string>();
      // Other paths (KHR_animation_pointer's "pointer") are the extension's to check.
      if (p != "translation" && p != "rotation" && p != "scale" && p != "weights") continue;
      if (!targets.insert({nodeIndex, p}).second) Error("ANIMATION_DUPLICATE_TARGETS", tp, "the channel has the same target as another");
      const json* node = Element("nodes", (*target)["node"]);
      if (!node) continue;
      if (p != "weights" && node->contains("matrix")) {
        Error("ANIMATION_CHANNEL_TARGET_NODE_MATRIX", tp + "/path", "a channel cannot target TRS properties of a node with a matrix");
      }
      std::size_t morphs = 0;
      if (p == "weights") {
        const json* mesh = node->contains("mesh") ? Element("meshes", (*node)["mesh"]) : nullptr;
        morphs = mesh ? MorphTargetsOf(*mesh) : 0;
        if (!morphs) Error("ANIMATION_CHANNEL_TARGET_NODE_WEIGHTS_NO_MORPHS", tp + "/path", "weights are targeted but the mesh has no morph targets");
      }
      if (!sampler) continue;
      const json& smp = (*samplers)[std::size_t(ch["sampler"].get<std::int64_t>())];
      const json* in = smp.is_object() && smp.contains("input") ? Element("accessors", smp["input"]) : nullptr;
      const json* out = smp.is_object() && smp.contains("output") ? Element("accessors", smp["output"]) : nullptr;
      if (!in || !out || !in->contains("count") || !out->contains("count")) continue;
      const bool cubic = smp.value("interpolation", std::string("LINEAR")) == "CUBICSPLINE";
      const double expected = in->value("count", 0.0) * (cubic ? 3 : 1) * double(p == "weights" ? std::max<std::size_t>(morphs, 1) : 1);
      if (out->value("count", 0.0) != expected) {
        Error("ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT", cp + "/sampler", "the output accessor has " + Str((*out)["count"]) +
                                                                                  " elements, " + FormatNumber(expected) + " expected");
      }
      const std::string type = out->value("type", std::string());
      const bool okFormat = p == "rotation" ? type == "VEC4" : p == "weights" ? type == "SCALAR" : type == "VEC3";
      if (!okFormat) Error("ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_FORMAT", cp + "/sampler", "output type " + type + " does not fit path " + p);
    }
  }
}

}  // namespace hdgltf::gltf::validation

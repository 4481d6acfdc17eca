// The validation pass: how accessors, buffer views and images are used (the official
// validator's link rules): attribute formats per semantic, alignment, strides, what each
// buffer view holds (vertex data, indices, images, ...), drawing modes against counts, morph
// target counts, animation sampler views, texture image types, node matrices.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "validator.h"
#include "validatorChecker.h"

namespace hdgltf::gltf::validation {
namespace {

// Formats the specification allows per attribute semantic: "TYPE:componentType[n]" (n:
// normalized). KHR_mesh_quantization widens them; then the formats are not judged.
bool FormatAllowed(const std::string& semantic, const std::string& type, int ct, bool normalized) {
  auto is = [&](const char* t, int c, bool n) { return type == t && ct == c && normalized == n; };
  if (semantic == "POSITION" || semantic == "NORMAL") return is("VEC3", 5126, false);
  if (semantic == "TANGENT") return is("VEC4", 5126, false);
  if (semantic.rfind("TEXCOORD_", 0) == 0) return is("VEC2", 5126, false) || is("VEC2", 5121, true) || is("VEC2", 5123, true);
  if (semantic.rfind("COLOR_", 0) == 0) {
    return (type == "VEC3" || type == "VEC4") && ((ct == 5126 && !normalized) || ((ct == 5121 || ct == 5123) && normalized));
  }
  if (semantic.rfind("JOINTS_", 0) == 0) return is("VEC4", 5121, false) || is("VEC4", 5123, false);
  if (semantic.rfind("WEIGHTS_", 0) == 0) return is("VEC4", 5126, false) || is("VEC4", 5121, true) || is("VEC4", 5123, true);
  return true;  // application-specific (_NAME)
}

}  // namespace

void Checker::Links() {
  const json* accessors = Array("accessors");
  const json* views = Array("bufferViews");
  // What each buffer view holds, by the first use seen, and where.
  std::map<std::size_t, std::pair<std::string, std::string>> usage;
  auto viewOf = [&](const json& accessorIndex) -> std::optional<std::size_t> {
    const json* acc = Element("accessors", accessorIndex);
    if (!acc || !acc->contains("bufferView") || !Element("bufferViews", (*acc)["bufferView"])) return std::nullopt;
    return (*acc)["bufferView"].get<std::size_t>();
  };
  auto use = [&](std::optional<std::size_t> view, const std::string& what, const std::string& ptr) {
    if (!view) return;
    const json& v = (*views)[*view];
    const int target = v.value("target", 0);
    if ((target == 34962 && what != "vertex") || (target == 34963 && what != "index")) {
      Error("BUFFER_VIEW_TARGET_OVERRIDE", ptr, "buffer view " + std::to_string(*view) + " has target " + std::to_string(target) + " but holds " + what + " data here");
    }
    auto [it, first] = usage.emplace(*view, std::make_pair(what, ptr));
    if (!first && it->second.first != what) {
      Error("BUFFER_VIEW_TARGET_OVERRIDE", ptr, "override of buffer view " + std::to_string(*view) + "'s usage: initial '" + it->second.first + "', new '" + what + "'");
    }
  };
  auto stride = [&](std::optional<std::size_t> view) { return view && (*views)[*view].contains("byteStride"); };
  // Accessor offsets against their component size.
  for (std::size_t i = 0; accessors && i < accessors->size(); ++i) {
    const json& a = (*accessors)[i];
    if (!a.is_object()) continue;
    const auto view = a.contains("bufferView") ? viewOf(json(i)) : std::nullopt;
    const int size = ComponentSize(a.value("componentType", 0));
    if (!view || !size || !a.value("byteOffset", json(0)).is_number_integer()) continue;
    const std::int64_t total = (*views)[*view].value("byteOffset", std::int64_t(0)) + a.value("byteOffset", std::int64_t(0));
    if (total % size) {
      Error("ACCESSOR_TOTAL_OFFSET_ALIGNMENT", "/accessors/" + std::to_string(i), "the accessor's total byte offset " + std::to_string(total) +
                                                                                      " is not a multiple of its component size " + std::to_string(size));
    }
  }
  const bool quantized = [&] {
    const json* used = Array("extensionsUsed");
    return used && std::find(used->begin(), used->end(), "KHR_mesh_quantization") != used->end();
  }();
  const json* meshes = Array("meshes");
  for (std::size_t m = 0; meshes && m < meshes->size(); ++m) {
    const json& mesh = (*meshes)[m];
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (std::size_t p = 0; p < mesh["primitives"].size(); ++p) {
      const json& prim = mesh["primitives"][p];
      if (!prim.is_object() || !prim.contains("attributes") || !prim["attributes"].is_object()) continue;
      const std::string pp = "/meshes/" + std::to_string(m) + "/primitives/" + std::to_string(p);
      std::map<std::size_t, int> attributesPerView;
      std::optional<double> vertices;
      for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
        const json* acc = Element("accessors", *it);
        if (!acc) continue;
        const std::string ap = pp + "/attributes/" + Escape(it.key());
        const std::string type = acc->value("type", std::string());
        const int ct = acc->value("componentType", 0);
        if (ct == 5125) Error("MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_UNSIGNED_INT", ap, "mesh attributes cannot use UNSIGNED_INT");
        else if (!quantized && !FormatAllowed(it.key(), type, ct, acc->value("normalized", false))) {
          Error("MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT", ap, "invalid accessor format for " + it.key());
        }
        if (acc->value("count", json()).is_number()) vertices = (*acc)["count"].get<double>();
        const auto view = viewOf(*it);
        use(view, "vertex", ap);
        if (!view) continue;
        ++attributesPerView[*view];
        const json& v = (*views)[*view];
        const std::int64_t offset = v.value("byteOffset", std::int64_t(0)) + acc->value("byteOffset", std::int64_t(0));
        if (offset % 4 || v.value("byteStride", std::int64_t(0)) % 4) {
          Error("MESH_PRIMITIVE_ACCESSOR_UNALIGNED", ap, "vertex attribute data must be aligned to 4-byte boundaries");
        }
      }
      for (const auto& [view, n] : attributesPerView) {
        if (n > 1 && !(*views)[view].contains("byteStride")) {
          Error("MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE", "/bufferViews/" + std::to_string(view),
                "byteStride must be defined when two or more accessors use the same buffer view");
        }
      }
      std::optional<double> drawn = vertices;
      if (prim.contains("indices")) {
        const auto view = viewOf(prim["indices"]);
        use(view, "index", pp + "/indices");
        if (stride(view)) Error("MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE", pp + "/indices", "byteStride must not be defined for an indices accessor");
        const json* acc = Element("accessors", prim["indices"]);
        drawn = acc && acc->value("count", json()).is_number() ? std::optional<double>((*acc)["count"].get<double>()) : std::nullopt;
      }
      // Drawing modes against the count of vertices (or indices) they draw.
      const int mode = prim.value("mode", json(4)).is_number_integer() ? prim.value("mode", 4) : 4;
      if (drawn) {
        const double n = *drawn;
        const bool ok = mode == 0 ? n >= 1 : mode == 1 ? n >= 2 && std::fmod(n, 2) == 0 : mode == 2 || mode == 3 ? n >= 2
                        : mode == 4                                                   ? n >= 3 && std::fmod(n, 3) == 0
                                                                                      : n >= 3;
        if (!ok) Add("MESH_PRIMITIVE_INCOMPATIBLE_MODE", Severity::Warning, pp, "the count " + FormatNumber(n) + " does not suit drawing mode " + std::to_string(mode));
      }
      // Morph targets: each accessor as long as the base one.
      if (prim.contains("targets") && prim["targets"].is_array()) {
        for (std::size_t t = 0; t < prim["targets"].size(); ++t) {
          const json& target = prim["targets"][t];
          if (!target.is_object()) continue;
          for (auto it = target.begin(); it != target.end(); ++it) {
            const json* acc = Element("accessors", *it);
            const json* base = prim["attributes"].contains(it.key()) ? Element("accessors", prim["attributes"][it.key()]) : nullptr;
            const std::string tp = pp + "/targets/" + std::to_string(t) + "/" + Escape(it.key());
            use(viewOf(*it), "vertex", tp);
            if (acc && base && acc->value("count", json()) != base->value("count", json())) {
              Error("MESH_PRIMITIVE_MORPH_TARGET_INVALID_ATTRIBUTE_COUNT", tp, "the base accessor has a different count");
            }
          }
        }
      }
    }
  }
  // Images, inverse bind matrices, animation samplers: views without a stride.
  const json* images = Array("images");
  for (std::size_t i = 0; images && i < images->size(); ++i) {
    const json& img = (*images)[i];
    if (img.is_object() && img.contains("bufferView") && Element("bufferViews", img["bufferView"])) {
      use(img["bufferView"].get<std::size_t>(), "image", "/images/" + std::to_string(i) + "/bufferView");
    }
  }
  const json* skins = Array("skins");
  for (std::size_t i = 0; skins && i < skins->size(); ++i) {
    const json& s = (*skins)[i];
    if (!s.is_object() || !s.contains("inverseBindMatrices")) continue;
    const std::string ptr = "/skins/" + std::to_string(i) + "/inverseBindMatrices";
    const auto view = viewOf(s["inverseBindMatrices"]);
    use(view, "inverse bind matrix", ptr);
    if (stride(view)) Error("SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE", ptr, "byteStride must not be defined for inverse bind matrices");
  }
  const json* anims = Array("animations");
  for (std::size_t i = 0; anims && i < anims->size(); ++i) {
    const json& anim = (*anims)[i];
    if (!anim.is_object() || !anim.contains("samplers") || !anim["samplers"].is_array()) continue;
    for (std::size_t s = 0; s < anim["samplers"].size(); ++s) {
      const json& smp = anim["samplers"][s];
      if (!smp.is_object()) continue;
      const std::string sp = "/animations/" + std::to_string(i) + "/samplers/" + std::to_string(s);
      for (const char* key : {"input", "output"}) {
        if (!smp.contains(key)) continue;
        const auto view = viewOf(smp[key]);
        use(view, "animation", sp + "/" + key);
        if (stride(view)) Error("ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE", sp + "/" + key, "byteStride must not be defined for animation sampler accessors");
      }
      const json* input = smp.contains("input") ? Element("accessors", smp["input"]) : nullptr;
      if (input && smp.value("interpolation", std::string()) == "CUBICSPLINE" && input->value("count", 0.0) < 2) {
        Error("ANIMATION_SAMPLER_INPUT_ACCESSOR_TOO_FEW_ELEMENTS", sp + "/input", "a CUBICSPLINE sampler needs at least 2 keyframes");
      }
    }
  }
  // Vertex and index views name their target (a hint).
  for (const auto& [view, first] : usage) {
    if ((first.first == "vertex" || first.first == "index") && !(*views)[view].contains("target")) {
      Add("BUFFER_VIEW_TARGET_MISSING", Severity::Hint, "/bufferViews/" + std::to_string(view), "bufferView.target should be set for " + first.first + " data");
    }
  }
  // Textures read PNG or JPEG unless an extension names another source.
  const json* textures = Array("textures");
  for (std::size_t i = 0; textures && i < textures->size(); ++i) {
    const json& t = (*textures)[i];
    if (!t.is_object() || !t.contains("source")) continue;
    const json* img = Element("images", t["source"]);
    const std::string mime = img ? img->value("mimeType", std::string()) : std::string();
    if (!mime.empty() && mime != "image/png" && mime != "image/jpeg") {
      Error("TEXTURE_INVALID_IMAGE_MIME_TYPE", "/textures/" + std::to_string(i) + "/source", "invalid MIME type '" + mime + "' for the texture source");
    }
  }
  // A node's matrix decomposes into translation, rotation and scale (last row 0 0 0 1).
  const json* nodes = Array("nodes");
  for (std::size_t i = 0; nodes && i < nodes->size(); ++i) {
    const json& n = (*nodes)[i];
    if (!n.is_object() || !n.contains("matrix") || !n["matrix"].is_array() || n["matrix"].size() != 16) continue;
    const json& m = n["matrix"];
    bool numbers = true;
    for (const json& x : m) numbers = numbers && x.is_number();
    if (numbers && (m[3].get<double>() != 0 || m[7].get<double>() != 0 || m[11].get<double>() != 0 || m[15].get<double>() != 1)) {
      Error("NODE_MATRIX_NON_TRS", "/nodes/" + std::to_string(i) + "/matrix", "the matrix must be decomposable to TRS");
    }
  }
}

}  // namespace hdgltf::gltf::validation

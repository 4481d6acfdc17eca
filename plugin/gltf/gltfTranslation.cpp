// Translation of glTF nodes, meshes, instancers and materials into the delegate's records.
#include "gltfSceneDelegate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <cctype>
#include <cstring>
#include <optional>
#include <set>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>
#include <tiny_gltf.h>

#include "accessorReader.h"
#include "compression.h"
#include "deform.h"
#include "prepass.h"
#include "tangents.h"
#include "gltfSceneTypes.h"
#include "sandboxedFiles.h"
#include "hdgltf/schema/tokens.h"
#include "imageDecoder.h"
#include "materialTranslator.h"

namespace hdgltf::gltf {
namespace fs = std::filesystem;

namespace {
// "prim<k>": interned once for the first primitives (every node's rprims use them).
Token PrimElementName(std::size_t k) {
  static const std::vector<Token> kFirst = [] {
    std::vector<Token> t;
    for (int i = 0; i < 16; ++i) t.emplace_back("prim" + std::to_string(i));
    return t;
  }();
  return k < kFirst.size() ? kFirst[k] : Token("prim" + std::to_string(k));
}
}  // namespace

void GltfSceneDelegate::TranslateInstancer(int nodeIndex, const PrimPath& nodePath, const tinygltf::Value& ext,
                                           std::size_t firstRprim) {
  const std::string ptr = "/nodes/" + std::to_string(nodeIndex) + "/extensions/EXT_mesh_gpu_instancing/attributes";
  auto inst = std::make_unique<Instancer>();
  inst->nodeIndex = nodeIndex;
  const tinygltf::Value& attrs = ext.Get("attributes");
  std::size_t count = 0;
  bool first = true;
  auto read = [&](const char* name, int comps, auto& out) -> bool {
    if (!attrs.IsObject() || !attrs.Has(name)) return true;
    const tinygltf::Value& a = attrs.Get(name);
    auto values = ReadAccessorFloats(*_model, a.IsInt() ? a.GetNumberAsInt() : -1, comps, _file);
    if (!values) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, values.error().message, _file, ptr + "/" + name});
      return false;
    }
    using T = std::decay_t<decltype(out[0])>;
    const std::size_t n = values->size() / std::size_t(comps);
    if (!first && n != count) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, "instance attribute counts differ", _file, ptr + "/" + name});
      return false;
    }
    first = false;
    count = n;
    std::vector<T> v(n);
    std::memcpy(v.data(), values->data(), n * sizeof(T));
    out = ValueArray<T>(std::move(v));
    return true;
  };
  if (!read("TRANSLATION", 3, inst->translations) || !read("ROTATION", 4, inst->rotations) || !read("SCALE", 3, inst->scales)) return;
  if (first) {
    Warn("EXT_mesh_gpu_instancing without attributes; drawn once", ptr);
    return;
  }
  const PrimPath id = nodePath.AppendChild("instancer");
  Node& node = *_nodes[nodeIndex];
  for (std::size_t r = firstRprim; r < node.rprims.size(); ++r) _meshes[node.rprims[r]]->instancerId = id;
  _instancers[id] = std::move(inst);
}

namespace {
// UV set a material's normal map reads (KHR_texture_transform may override texCoord); -1 = none.
int NormalMapUvSet(const tinygltf::Model& model, int materialIndex) {
  if (materialIndex < 0 || std::size_t(materialIndex) >= model.materials.size()) return -1;
  const tinygltf::Material& mat = model.materials[materialIndex];
  auto setOf = [](int texCoord, const tinygltf::ExtensionMap& ext) {
    if (auto it = ext.find("KHR_texture_transform"); it != ext.end() && it->second.Has("texCoord") && it->second.Get("texCoord").IsInt()) {
      return it->second.Get("texCoord").GetNumberAsInt();
    }
    return texCoord;
  };
  if (mat.normalTexture.index >= 0) return setOf(mat.normalTexture.texCoord, mat.normalTexture.extensions);
  if (auto it = mat.extensions.find("KHR_materials_clearcoat"); it != mat.extensions.end()) {
    const tinygltf::Value& n = it->second.Get("clearcoatNormalTexture");
    if (n.IsObject() && n.Has("index")) return n.Has("texCoord") && n.Get("texCoord").IsInt() ? n.Get("texCoord").GetNumberAsInt() : 0;
  }
  return -1;
}
}  // namespace

// §3.7.2.1: MikkTSpace tangents for normal-mapped triangle prims that lack TANGENT (and have
// NORMAL: without it, flat normals are used and tangents are ignored). Nothing else pays.
void GltfSceneDelegate::GenerateMissingTangents() {
  struct Result {
    ValueArray<glm::vec3> points, normals;
    ValueArray<glm::vec4> tangents, color0;
    std::vector<ValueArray<glm::vec2>> texcoords;
    std::vector<int> triangles;
  };
  // Which prims need tangents, and the distinct arrays they share (computed once each).
  std::map<std::pair<const void*, int>, std::shared_ptr<Result>> done;  // shared arrays -> result
  std::vector<std::pair<Mesh*, std::shared_ptr<Result>>> users;
  struct Job {
    Mesh* mesh;  // first user of a distinct array set
    int set;     // the UV set the normal map reads
    Result* result;
  };
  std::vector<Job> jobs;
  // No material with a normal map: nothing to generate, no walk over the prims.
  bool anyNormalMap = false;
  for (std::size_t i = 0; i < _model->materials.size() && !anyNormalMap; ++i) anyNormalMap = NormalMapUvSet(*_model, int(i)) >= 0;
  if (!anyNormalMap) return;
  for (const PrimPath& path : _meshOrder) {
    Mesh& m = *_meshes.at(path);
    if (m.type != PrimTypeTokens().mesh || !m.tangents.empty() || m.normals.empty()) continue;
    const int material = _model->meshes[m.meshIndex].primitives[m.primIndex].material;
    const int set = NormalMapUvSet(*_model, material);
    if (set < 0) continue;
    const auto& counts = m.topology->faceVertexCounts;
    if (std::any_of(counts.begin(), counts.end(), [](int c) { return c != 3; })) continue;  // polygons: derivative frames
    const std::string ptr = "/meshes/" + std::to_string(m.meshIndex) + "/primitives/" + std::to_string(m.primIndex) + "/attributes";
    if (std::size_t(set) >= m.texcoords.size()) {
      Warn("the normal map reads TEXCOORD_" + std::to_string(set) + ", which the primitive lacks; no tangents generated", ptr);
      continue;
    }
    auto& result = done[{m.points.data(), set}];
    if (!result) {
      result = std::make_shared<Result>();
      jobs.push_back({&m, set, result.get()});
    }
    users.push_back({&m, result});
  }
  // Distinct primitives in parallel (TBB).
  std::vector<int> splits(jobs.size(), 0);
  tbb::parallel_for(std::size_t(0), jobs.size(), [&](std::size_t j) {
    const Mesh& m = *jobs[j].mesh;
    const int set = jobs[j].set;
    GeneratedTangents g = GenerateTangents(m.points.size(), m.points.data(), m.normals.data(), m.texcoords[std::size_t(set)].data(),
                                           m.topology->faceVertexIndices);
    auto extend = [&](const auto& array) {
      using T = std::decay_t<decltype(array[0])>;
      if (g.splitSource.empty() || array.empty()) return array;
      std::vector<T> v(array.begin(), array.end());
      for (std::uint32_t src : g.splitSource) v.push_back(array[src]);
      return ValueArray<T>(std::move(v));
    };
    Result& r = *jobs[j].result;
    r.points = extend(m.points);
    r.normals = extend(m.normals);
    r.color0 = extend(m.color0);
    for (const auto& st : m.texcoords) r.texcoords.push_back(extend(st));
    r.tangents = ValueArray<glm::vec4>(std::move(g.tangents));
    r.triangles = std::move(g.triangles);
    splits[j] = int(g.splitSource.size());
  });
  _tangentsGenerated += int(jobs.size());
  for (int n : splits) _tangentVerticesSplit += n;
  for (auto& [mp, result] : users) {
    Mesh& m = *mp;
    m.points = result->points;
    m.normals = result->normals;
    m.color0 = result->color0;
    m.texcoords = result->texcoords;
    m.tangents = result->tangents;
    if (m.topology->faceVertexIndices != result->triangles) m.MutableTopology().faceVertexIndices = result->triangles;
  }
}

// Morph targets and skins (deform.h): per rprim, since weights and skins belong to nodes.
Expected<void> GltfSceneDelegate::PoseDeformedMeshes() {
  // Most scenes have neither: no walk over their prims.
  const bool anySkin = !_model->skins.empty() ||
                       std::any_of(_model->nodes.begin(), _model->nodes.end(), [](const tinygltf::Node& n) { return n.skin >= 0; });
  const bool anyTargets = std::any_of(_model->meshes.begin(), _model->meshes.end(), [](const tinygltf::Mesh& mesh) {
    return std::any_of(mesh.primitives.begin(), mesh.primitives.end(), [](const tinygltf::Primitive& p) { return !p.targets.empty(); });
  });
  if (!anySkin && !anyTargets) return {};
  std::vector<glm::dmat4> globals;
  for (const PrimPath& path : _meshOrder) {
    const std::unique_ptr<Mesh>& m = _meshes.at(path);
    const tinygltf::Node& node = _model->nodes[m->nodeIndex];
    const tinygltf::Primitive& prim = _model->meshes[m->meshIndex].primitives[m->primIndex];
    const bool skinned = node.skin >= 0 && prim.attributes.count("JOINTS_0") && prim.attributes.count("WEIGHTS_0");
    const std::vector<double> weights = MorphWeights(*_model, m->nodeIndex);
    const bool morphed = !prim.targets.empty() && std::any_of(weights.begin(), weights.end(), [](double w) { return w != 0.0; });
    if (!skinned && !morphed) continue;
    DeformArrays d{m->points.vector(), m->normals.vector(), m->tangents.vector()};
    if (morphed) {
      if (auto r = ApplyMorphTargets(*_model, m->meshIndex, m->primIndex, weights, d, _file); !r) return r.error();
      ++_morphedPrims;
    }
    if (skinned) {
      if (globals.empty()) globals = ComputeGlobalTransforms(*_model);
      if (auto r = ApplySkin(*_model, m->nodeIndex, m->meshIndex, m->primIndex, globals, d, _file); !r) return r.error();
      m->skinned = true;
      m->orientation = Orientation::RightHanded;
      ++_skinnedPrims;
    }
    m->extent = Range3d();
    for (const auto& v : d.points) m->extent.Extend(glm::dvec3(v));
    m->points = ValueArray<glm::vec3>(std::move(d.points));
    if (!d.normals.empty()) m->normals = ValueArray<glm::vec3>(std::move(d.normals));
    if (!d.tangents.empty()) m->tangents = ValueArray<glm::vec4>(std::move(d.tangents));
  }
  return {};
}

// Pre-order walk of the scene's node forest with an explicit stack (no recursion bounded by
// the asset), in the order a recursive walk takes: a node, then each child's subtree in turn.
// A node reached twice (a cycle or two parents, §3.5.3) is an error at the second arrival.
void GltfSceneDelegate::TranslateHierarchy(const std::vector<int>& roots, const PrimPath& root) {
  struct Pending {
    int node;    // glTF node index; may be out of range (reported when popped)
    int parent;  // -1: a scene root
    int slot;    // index in the parent's children (or the scene's nodes)
  };
  std::vector<Pending> stack;
  for (std::size_t i = roots.size(); i-- > 0;) stack.push_back({roots[i], -1, int(i)});
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    if (p.node < 0 || std::size_t(p.node) >= _model->nodes.size()) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, "child node " + std::to_string(p.node) + " does not exist", _file,
                              "/nodes/" + std::to_string(p.parent) + "/children/" + std::to_string(p.slot)});
      continue;
    }
    if (!TranslateNode(p.node, p.parent, root)) continue;
    const auto& children = _model->nodes[p.node].children;
    for (std::size_t c = children.size(); c-- > 0;) stack.push_back({children[c], p.node, int(c)});
  }
}

bool GltfSceneDelegate::TranslateNode(int nodeIndex, int parentIndex, const PrimPath& root) {
  // JSON pointers are built only for messages (most nodes have none).
  const auto ptr = [nodeIndex] { return "/nodes/" + std::to_string(nodeIndex); };
  if (_nodes[nodeIndex]) {
    // §3.5.3: the node hierarchy is a forest; a node with two parents or a cycle is invalid.
    std::lock_guard lock(_diagMutex);
    _diagnostics.push_back({Severity::Error, "node is reached twice (a cycle or two parents)", _file, ptr()});
    return false;
  }
  const Node* parent = parentIndex >= 0 ? _nodes[parentIndex].get() : nullptr;
  const PrimPath& parentPath = parent ? parent->path : root;
  const glm::dmat4 parentWorld = parent ? parent->world : glm::dmat4(1.0);
  const bool parentVisible = parent ? parent->visible : true;
  const tinygltf::Node& n = _model->nodes[nodeIndex];
  auto node = std::make_unique<Node>();
  node->index = nodeIndex;
  node->parent = parentIndex;
  std::string name = PrimPath::MakeValidName(n.name, "node");
  if (n.name.empty()) name = "node" + std::to_string(nodeIndex);
  PrimPath path = parentPath.AppendChild(name);
  // Siblings with the same name get the node index appended (a hash lookup, not a scan).
  while (!_nodePaths.emplace(path, nodeIndex).second) {
    name += "_" + std::to_string(nodeIndex);
    path = parentPath.AppendChild(name);
  }
  node->path = path;
  node->local = NodeLocalTransform(n);
  // JSON numbers are finite, but their products need not be: a transform (local, or the
  // world transform composed with the parents) that is not finite is an error.
  auto finite = [](const glm::dmat4& m) {
    for (int c = 0; c < 16; ++c) {
      if (!std::isfinite(m[c / 4][c % 4])) return false;
    }
    return true;
  };
  if (!finite(node->local) || !finite(parentWorld * node->local)) {
    std::lock_guard lock(_diagMutex);
    _diagnostics.push_back({Severity::Error, "node transform is not finite (it overflows double precision)", _file, ptr()});
    node->local = glm::dmat4(1.0);
  }
  node->world = parentWorld * node->local;
  static const std::string kVisibility = "KHR_node_visibility", kInstancing = "EXT_mesh_gpu_instancing",
                           kLights = "KHR_lights_punctual";  // (a literal key would build a string per node)
  // KHR_node_visibility: a hidden node hides its subtree.
  if (auto it = n.extensions.find(kVisibility); it != n.extensions.end() && it->second.Has("visible") &&
                                                        it->second.Get("visible").IsBool()) {
    node->visibleSelf = it->second.Get("visible").Get<bool>();
  }
  node->visible = parentVisible && node->visibleSelf;
  Node* raw = node.get();
  _nodes[nodeIndex] = std::move(node);

  if (n.mesh >= 0) {
    if (std::size_t(n.mesh) >= _model->meshes.size()) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, "mesh " + std::to_string(n.mesh) + " does not exist", _file, ptr() + "/mesh"});
    } else {
      const std::size_t before = raw->rprims.size();
      TranslatePrimitives(nodeIndex, path, raw->world);
      if (auto it = n.extensions.find(kInstancing); it != n.extensions.end()) {
        TranslateInstancer(nodeIndex, path, it->second, before);
      }
    }
  }
  if (n.camera >= 0) {
    if (std::size_t(n.camera) >= _model->cameras.size()) {
      Warn("camera " + std::to_string(n.camera) + " does not exist; ignored", ptr() + "/camera");
    } else {
      raw->camera = path.AppendChild("camera");
      _cameras[raw->camera] = nodeIndex;
    }
  }
  if (auto it = n.extensions.find(kLights); it != n.extensions.end()) {
    const tinygltf::Value& l = it->second.Get("light");
    const int li = l.IsInt() ? l.GetNumberAsInt() : -1;
    if (li < 0 || std::size_t(li) >= _model->lights.size()) {
      Warn("light does not exist; ignored", ptr() + "/extensions/KHR_lights_punctual/light");
    } else {
      raw->light = path.AppendChild("light");
      _lights[raw->light] = nodeIndex;
    }
  }
  return true;
}

// An attribute as T[count]: a view of the parsed buffer when the accessor is tightly packed
// float data (no copy), else converted by the accessor reader (normalized ints, strides, sparse).
template <class T>
Expected<ValueArray<T>> GltfSceneDelegate::ReadAttribute(int accessor, int components) {
  const tinygltf::Model& m = *_model;
  if (accessor >= 0 && std::size_t(accessor) < m.accessors.size()) {
    const tinygltf::Accessor& a = m.accessors[accessor];
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT && !a.sparse.isSparse && a.bufferView >= 0 &&
        std::size_t(a.bufferView) < m.bufferViews.size() && AccessorComponents(a.type) == components) {
      const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
      const std::uint64_t offset = std::uint64_t(v.byteOffset) + a.byteOffset;
      const std::uint64_t bytes = std::uint64_t(a.count) * sizeof(T);
      if (v.buffer >= 0 && std::size_t(v.buffer) < m.buffers.size() && (v.byteStride == 0 || v.byteStride == sizeof(T)) &&
          offset % alignof(float) == 0 && a.byteOffset + bytes <= v.byteLength &&
          std::uint64_t(v.byteOffset) + v.byteLength <= m.buffers[v.buffer].data.size()) {
        const auto* data = reinterpret_cast<const T*>(m.buffers[v.buffer].data.data() + offset);
        ++_zeroCopyArrays;
        return ValueArray<T>(std::shared_ptr<const void>(_model, data), data, a.count);
      }
    }
  }
  auto values = ReadAccessorFloats(m, accessor, components, _file);
  if (!values) return values.error();
  std::vector<T> out(values->size() / std::size_t(components));
  std::memcpy(out.data(), values->data(), out.size() * sizeof(T));
  return ValueArray<T>(std::move(out));
}

void GltfSceneDelegate::TranslatePrimitives(int nodeIndex, const PrimPath& nodePath, const glm::dmat4& world) {
  const int meshIndex = _model->nodes[nodeIndex].mesh;
  const tinygltf::Mesh& mesh = _model->meshes[meshIndex];
  const bool mirrored = glm::determinant(glm::dmat3(world)) < 0.0;  // §3.7.4: flip the winding
  for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
    const tinygltf::Primitive& prim = mesh.primitives[p];
    const auto ptr = [meshIndex, p] { return "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(p); };
    auto fail = [&](const Error& e) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, e.message, _file, e.jsonPointer.empty() ? ptr() : e.jsonPointer});
    };
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN) {
      Warn("primitive mode " + std::to_string(mode) + " is not a glTF mode; skipped", ptr() + "/mode");
      continue;
    }
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) {
      Warn("primitive has no POSITION; skipped", ptr() + "/attributes");
      continue;
    }
    // Convert the primitive's arrays (shared by every node that uses this mesh).
    // Keyed by the accessors the primitive reads: meshes that reuse accessors share arrays.
    // First by (mesh, primitive): a mesh placed by many nodes converts once, without a key.
    std::shared_ptr<PrimitiveArrays>& byPrimitive = _primitiveByIndex[std::uint64_t(std::uint32_t(meshIndex)) << 32 | p];
    std::string cacheKey;
    if (!byPrimitive) {
      cacheKey = std::to_string(mode) + "/" + std::to_string(prim.indices);
      for (const auto& [name, accessor] : prim.attributes) cacheKey += "/" + name + "=" + std::to_string(accessor);
      byPrimitive = _primitiveCache[cacheKey];
    }
    auto& cache = _primitiveCache;
    std::shared_ptr<PrimitiveArrays> arrays = byPrimitive;
    if (!arrays) {
      arrays = std::make_shared<PrimitiveArrays>();
      auto positions = ReadAttribute<glm::vec3>(pos->second, 3);
      if (!positions) return fail(positions.error());
      const std::size_t vertexCount = positions->size();
      for (std::size_t v = 0; v < vertexCount; ++v) {
        const glm::vec3& p3 = (*positions)[v];
        if (!std::isfinite(p3.x) || !std::isfinite(p3.y) || !std::isfinite(p3.z)) {
          return fail(MakeError(ErrorCode::InvalidValue, "POSITION " + std::to_string(v) + " is not finite (NaN or Inf)", _file,
                                "/accessors/" + std::to_string(pos->second)));
        }
        arrays->extent.Extend(glm::dvec3(p3));
      }
      arrays->points = std::move(*positions);
      if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
        auto normals = ReadAttribute<glm::vec3>(it->second, 3);
        if (!normals) return fail(normals.error());
        if (normals->size() != vertexCount) return fail(MakeError(ErrorCode::InvalidGltf, "NORMAL count differs from POSITION", _file, ptr() + "/attributes/NORMAL"));
        arrays->normals = std::move(*normals);
      }
      if (auto it = prim.attributes.find("TANGENT"); it != prim.attributes.end()) {
        auto t = ReadAttribute<glm::vec4>(it->second, 4);
        if (!t) return fail(t.error());
        if (t->size() != vertexCount) return fail(MakeError(ErrorCode::InvalidGltf, "TANGENT count differs from POSITION", _file, ptr() + "/attributes/TANGENT"));
        arrays->tangents = std::move(*t);
      }
      for (int set = 0; set < 4; ++set) {
        auto it = prim.attributes.find("TEXCOORD_" + std::to_string(set));
        if (it == prim.attributes.end()) break;
        auto uv = ReadAttribute<glm::vec2>(it->second, 2);
        if (!uv) return fail(uv.error());
        if (uv->size() != vertexCount) return fail(MakeError(ErrorCode::InvalidGltf, "TEXCOORD count differs from POSITION", _file, ptr() + "/attributes/TEXCOORD_" + std::to_string(set)));
        arrays->texcoords.push_back(std::move(*uv));
      }
      if (auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
        auto c = ReadAccessorFloats(*_model, it->second, 0, _file);
        if (!c) return fail(c.error());
        const int comps = AccessorComponents(_model->accessors[it->second].type);
        if ((comps != 3 && comps != 4) || c->size() / comps != vertexCount) {
          return fail(MakeError(ErrorCode::InvalidGltf, "COLOR_0 must be VEC3/VEC4 with one value per vertex", _file, ptr() + "/attributes/COLOR_0"));
        }
        std::vector<glm::vec4> col(vertexCount, glm::vec4(1.0f));
        for (std::size_t v = 0; v < vertexCount; ++v) {
          for (int k = 0; k < comps; ++k) col[v][k] = (*c)[v * comps + k];
        }
        arrays->color0 = ValueArray<glm::vec4>(std::move(col));
      }
      std::vector<std::uint32_t> idx;
      if (prim.indices >= 0) {
        auto r = ReadAccessorIndices(*_model, prim.indices, vertexCount, _file);
        if (!r) return fail(r.error());
        idx = std::move(*r);
      } else {
        idx.resize(vertexCount);
        for (std::size_t v = 0; v < vertexCount; ++v) idx[v] = std::uint32_t(v);
      }
      const auto& pt = PrimTypeTokens();
      arrays->type = mode == TINYGLTF_MODE_POINTS ? pt.points : mode <= TINYGLTF_MODE_LINE_STRIP ? pt.basisCurves : pt.mesh;
      if (mode == TINYGLTF_MODE_POINTS && prim.indices >= 0) {
        // Indexed points draw the referenced vertices: gather them (points have no topology).
        auto gather = [&](auto& array) {
          if (array.empty()) return;
          using T = std::decay_t<decltype(array[0])>;
          std::vector<T> out;
          out.reserve(idx.size());
          for (std::uint32_t i : idx) out.push_back(array[i]);
          array = ValueArray<T>(std::move(out));
        };
        gather(arrays->points);
        gather(arrays->normals);
        gather(arrays->tangents);
        gather(arrays->color0);
        for (auto& st : arrays->texcoords) gather(st);
      }
      if (mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP || mode == TINYGLTF_MODE_LINE_STRIP) {
        BasisCurvesTopology& c = arrays->curves;
        c.wrap = mode == TINYGLTF_MODE_LINE ? BasisCurvesTopology::Wrap::Segmented
                 : mode == TINYGLTF_MODE_LINE_LOOP ? BasisCurvesTopology::Wrap::Periodic
                                                   : BasisCurvesTopology::Wrap::Nonperiodic;
        c.curveIndices.assign(idx.begin(), idx.end());
        if (mode == TINYGLTF_MODE_LINE) c.curveVertexCounts.assign(idx.size() / 2, 2);
        else c.curveVertexCounts = {int(idx.size())};
      }
      // Strips and fans become triangle lists with consistent winding (§3.7.2.1).
      std::vector<int> tris;
      if (mode < TINYGLTF_MODE_TRIANGLES) {
        // points and lines: no faces
      } else if (mode == TINYGLTF_MODE_TRIANGLES) {
        tris.assign(idx.begin(), idx.begin() + (idx.size() / 3) * 3);
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (std::size_t i = 2; i < idx.size(); ++i) {
          if (i % 2 == 0) tris.insert(tris.end(), {int(idx[i - 2]), int(idx[i - 1]), int(idx[i])});
          else tris.insert(tris.end(), {int(idx[i - 1]), int(idx[i - 2]), int(idx[i])});
        }
      } else {
        for (std::size_t i = 2; i < idx.size(); ++i) tris.insert(tris.end(), {int(idx[0]), int(idx[i - 1]), int(idx[i])});
      }
      arrays->topology->faceVertexIndices = std::move(tris);
      arrays->topology->faceVertexCounts.assign(arrays->topology->faceVertexIndices.size() / 3, 3);
      cache[cacheKey] = arrays;
      byPrimitive = arrays;
    }
    auto m = std::make_unique<Mesh>();
    m->nodeIndex = nodeIndex;
    m->meshIndex = meshIndex;
    m->primIndex = int(p);
    m->topology = arrays->topology;
    m->orientation = mirrored ? Orientation::LeftHanded : Orientation::RightHanded;
    m->type = arrays->type;
    m->curves = arrays->curves;
    m->points = arrays->points;
    m->normals = arrays->normals;
    m->tangents = arrays->tangents;
    m->texcoords = arrays->texcoords;
    m->color0 = arrays->color0;
    m->extent = arrays->extent;
    if (mode == TINYGLTF_MODE_TRIANGLES) ApplySubdivisionExtras(nodeIndex, meshIndex, *m);
    if (prim.material >= 0 && std::size_t(prim.material) >= _model->materials.size()) {
      Warn("material " + std::to_string(prim.material) + " does not exist; using the default material", ptr() + "/material");
    } else {
      m->defaultMaterial = prim.material;
    }
    VariantMappings mappings = prim.extensions.empty() ? VariantMappings() : ReadVariantMappings(prim, meshIndex, int(p));
    BindMaterial(*m, MaterialIndexFor(m->defaultMaterial, mappings, _variant));
    const PrimPath id = nodePath.AppendChild(PrimElementName(p));
    if (!mappings.empty()) _variantMeshes.push_back({id, std::move(mappings)});
    _nodes[nodeIndex]->rprims.push_back(id);
    _meshes[id] = std::move(m);
  }
}

PrimPath GltfSceneDelegate::MaterialPathFor(int materialIndex) {
  if (auto it = _materialPaths.find(materialIndex); it != _materialPaths.end()) return it->second;
  const PrimPath materials = PrimPath::AbsoluteRoot().AppendChild("Materials");
  std::string name = materialIndex < 0 ? std::string("DefaultMaterial")
                                       : PrimPath::MakeValidName(_model->materials[materialIndex].name, "material");
  if (materialIndex >= 0) name += "_" + std::to_string(materialIndex);
  const PrimPath path = materials.AppendChild(name);
  _materialPaths[materialIndex] = path;

  // Texture bprims are created here, per (image, color space), only for used materials.
  TextureResolver resolver = [this](int textureIndex, const Token& colorSpace, const std::string& ptr) -> PrimPath {
    if (textureIndex < 0 || std::size_t(textureIndex) >= _model->textures.size()) {
      Warn("texture " + std::to_string(textureIndex) + " does not exist; ignored", ptr + "/index");
      return {};
    }
    const int source = _model->textures[textureIndex].source;
    if (source < 0 || std::size_t(source) >= _model->images.size()) {
      Warn("texture has no valid source image; ignored", "/textures/" + std::to_string(textureIndex) + "/source");
      return {};
    }
    const PrimPath tex = PrimPath::AbsoluteRoot().AppendChild("Textures").AppendChild(
        "image" + std::to_string(source) + "_" + colorSpace.GetString());
    auto& entry = _textures[tex];
    if (!entry) {
      entry = std::make_unique<Texture>();
      entry->imageIndex = source;
      entry->colorSpace = colorSpace;
    }
    return tex;
  };
  std::vector<Diagnostic> diags;
  _materials[path] = _materialTranslator->Translate(*_model, materialIndex, path, resolver, diags);
  for (auto& d : diags) {
    std::lock_guard lock(_diagMutex);
    _diagnostics.push_back(std::move(d));
  }
  return path;
}

namespace {
const tinygltf::Value* SubdivisionExtras(const tinygltf::Value& extras) {
  if (!extras.IsObject() || !extras.Has("subdivision")) return nullptr;
  const tinygltf::Value& s = extras.Get("subdivision");
  return s.IsObject() ? &s : nullptr;
}
double Number(const tinygltf::Value& v, double fallback) { return v.IsNumber() ? v.GetNumberAsDouble() : fallback; }
}  // namespace

// extras.subdivision on the node (wins) or the mesh; see docs/subdivision.md.
void GltfSceneDelegate::ApplySubdivisionExtras(int nodeIndex, int meshIndex, Mesh& mesh) {
  const tinygltf::Value* sub = SubdivisionExtras(_model->nodes[nodeIndex].extras);
  const bool onNode = sub != nullptr;
  if (!sub) sub = SubdivisionExtras(_model->meshes[meshIndex].extras);
  if (!sub) return;  // the common case: no string built
  const std::string ptr = onNode ? "/nodes/" + std::to_string(nodeIndex) + "/extras/subdivision"
                                 : "/meshes/" + std::to_string(meshIndex) + "/extras/subdivision";
  MeshTopology& t = mesh.MutableTopology();
  const std::string scheme = sub->Get("scheme").IsString() ? sub->Get("scheme").Get<std::string>() : "catmullClark";
  if (scheme == "catmullClark") t.scheme = SubdivisionScheme::CatmullClark;
  else if (scheme == "loop") t.scheme = SubdivisionScheme::Loop;
  else if (scheme == "bilinear") t.scheme = SubdivisionScheme::Bilinear;
  else if (scheme == "none") t.scheme = SubdivisionScheme::None;
  else {
    Warn("unknown subdivision scheme '" + scheme + "'; not subdivided", ptr + "/scheme");
    return;
  }
  const int level = int(Number(sub->Get("level"), 1));
  if (level < 0 || level > 8) Warn("subdivision level must be 0..8; clamped", ptr + "/level");
  mesh.refineLevel = std::clamp(level, 0, 8);
  mesh.adaptive = sub->Get("adaptive").IsBool() && sub->Get("adaptive").Get<bool>();
  // Polygons authored as triangle fans: recover them when the face counts are declared.
  const tinygltf::Value& counts = sub->Get("faceVertexCounts");
  if (counts.IsArray()) {
    std::vector<int> polyCounts, polyIndices;
    const auto& tri = t.faceVertexIndices;
    std::size_t at = 0;
    bool ok = true;
    for (std::size_t f = 0; f < counts.ArrayLen() && ok; ++f) {
      const int n = counts.Get(int(f)).IsInt() ? counts.Get(int(f)).GetNumberAsInt() : 0;
      const std::size_t need = std::size_t(std::max(n - 2, 0)) * 3;
      if (n < 3 || at + need > tri.size()) { ok = false; break; }
      polyIndices.insert(polyIndices.end(), {tri[at], tri[at + 1], tri[at + 2]});
      for (int k = 1; k < n - 2; ++k) {
        const std::size_t b = at + std::size_t(k) * 3;
        // A fan: every triangle starts at the polygon's first vertex and continues the last edge.
        if (tri[b] != tri[at] || tri[b + 1] != polyIndices.back()) { ok = false; break; }
        polyIndices.push_back(tri[b + 2]);
      }
      polyCounts.push_back(n);
      at += need;
    }
    if (ok && at == tri.size()) {
      t.faceVertexCounts = std::move(polyCounts);
      t.faceVertexIndices = std::move(polyIndices);
    } else {
      Warn("faceVertexCounts do not match the triangles as fans; subdividing the triangles", ptr + "/faceVertexCounts");
    }
  }
  const std::size_t vertexCount = mesh.points.size();
  auto vertexOk = [&](int v) { return v >= 0 && std::size_t(v) < vertexCount; };
  const tinygltf::Value& creases = sub->Get("creases");
  for (std::size_t c = 0; creases.IsArray() && c < creases.ArrayLen(); ++c) {
    const tinygltf::Value& cr = creases.Get(int(c));
    const tinygltf::Value& verts = cr.Get("vertices");
    if (!verts.IsArray() || verts.ArrayLen() < 2) {
      Warn("crease needs at least two vertices; ignored", ptr + "/creases/" + std::to_string(c));
      continue;
    }
    std::vector<int> chain;
    for (std::size_t k = 0; k < verts.ArrayLen(); ++k) chain.push_back(verts.Get(int(k)).GetNumberAsInt());
    if (!std::all_of(chain.begin(), chain.end(), vertexOk)) {
      Warn("crease vertex out of range; ignored", ptr + "/creases/" + std::to_string(c));
      continue;
    }
    t.subdivTags.creaseIndices.insert(t.subdivTags.creaseIndices.end(), chain.begin(), chain.end());
    t.subdivTags.creaseLengths.push_back(int(chain.size()));
    t.subdivTags.creaseWeights.push_back(float(Number(cr.Get("sharpness"), 10.0)));
  }
  const tinygltf::Value& corners = sub->Get("corners");
  for (std::size_t c = 0; corners.IsArray() && c < corners.ArrayLen(); ++c) {
    const tinygltf::Value& co = corners.Get(int(c));
    const int v = co.Get("vertex").IsInt() ? co.Get("vertex").GetNumberAsInt() : -1;
    if (!vertexOk(v)) {
      Warn("corner vertex out of range; ignored", ptr + "/corners/" + std::to_string(c));
      continue;
    }
    t.subdivTags.cornerIndices.push_back(v);
    t.subdivTags.cornerWeights.push_back(float(Number(co.Get("sharpness"), 10.0)));
  }
  const std::string boundary = sub->Get("boundary").IsString() ? sub->Get("boundary").Get<std::string>() : "edgeAndCorner";
  using VB = SubdivTags::VertexBoundary;
  t.subdivTags.vertexInterpolation = boundary == "none" ? VB::None : boundary == "edgeOnly" ? VB::EdgeOnly : VB::EdgeAndCorner;
  const std::string fvar = sub->Get("fvarLinear").IsString() ? sub->Get("fvarLinear").Get<std::string>() : "cornersPlus1";
  using FB = SubdivTags::FaceVaryingBoundary;
  t.subdivTags.faceVaryingInterpolation = fvar == "none" ? FB::None : fvar == "cornersOnly" ? FB::CornersOnly
                                          : fvar == "cornersPlus2" ? FB::CornersPlus2 : fvar == "boundaries" ? FB::Boundaries
                                          : fvar == "all" ? FB::All : FB::CornersPlus1;
}

}  // namespace hdgltf::gltf

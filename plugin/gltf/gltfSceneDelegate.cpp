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
#include "hdgltf/schema/tokens.h"
#include "imageDecoder.h"
#include "materialTranslator.h"

namespace hdgltf::gltf {
namespace fs = std::filesystem;

// One rprim: a primitive of a mesh placed by a node. Arrays are shared between every
// instance of the same glTF primitive (a mesh used by several nodes has one topology).
struct GltfSceneDelegate::Mesh {
  int nodeIndex = -1;
  int meshIndex = -1, primIndex = -1;
  PrimPath instancerId;  // EXT_mesh_gpu_instancing: the node's instancer
  bool skinned = false;  // points are posed in world space; the node transform is ignored (§3.7.3.3)
  Token type;  // mesh, basisCurves (lines) or points
  // Shared with every instance of the glTF primitive until one needs its own (copy on write).
  std::shared_ptr<const MeshTopology> topology = std::make_shared<MeshTopology>();
  Orientation orientation = Orientation::RightHanded;
  MeshTopology& MutableTopology() {
    if (topology.use_count() != 1) topology = std::make_shared<MeshTopology>(*topology);
    return const_cast<MeshTopology&>(*topology);
  }
  BasisCurvesTopology curves;
  ValueArray<glm::vec3> points, normals;
  ValueArray<glm::vec4> tangents;
  std::vector<ValueArray<glm::vec2>> texcoords;  // TEXCOORD_n
  ValueArray<glm::vec4> color0;
  PrimPath materialId;
  bool doubleSided = false;
  Range3d extent;
  int primId = 0;
  int refineLevel = 0;  // from extras.subdivision.level (docs/subdivision.md)
  bool adaptive = false;
};

// EXT_mesh_gpu_instancing on a node: per-instance TRS; the node's world places them all.
struct GltfSceneDelegate::Instancer {
  int nodeIndex = -1;
  ValueArray<glm::vec3> translations, scales;
  ValueArray<glm::vec4> rotations;
};

struct GltfSceneDelegate::Texture {
  int imageIndex = -1;
  Token colorSpace;
  std::once_flag once;
  std::shared_ptr<const ImageData> image;
};

struct GltfSceneDelegate::Node {
  int index = -1;
  int parent = -1;
  PrimPath path;
  glm::dmat4 local{1.0};
  glm::dmat4 world{1.0};
  bool visibleSelf = true;
  bool visible = true;
  std::vector<PrimPath> rprims;
  PrimPath camera, light;
};

// Shared arrays of one glTF primitive, converted once.
struct GltfSceneDelegate::PrimitiveArrays {
  Token type;
  std::shared_ptr<MeshTopology> topology = std::make_shared<MeshTopology>();  // orientation set per instance
  BasisCurvesTopology curves;
  ValueArray<glm::vec3> points, normals;
  ValueArray<glm::vec4> tangents;
  std::vector<ValueArray<glm::vec2>> texcoords;
  ValueArray<glm::vec4> color0;
  Range3d extent;
};

namespace {

const std::set<std::string>& SupportedExtensions() {
  static const std::set<std::string> kSupported = {
      "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_unlit", "KHR_mesh_quantization",
      "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_clearcoat", "KHR_texture_transform",
      "KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression", "EXT_mesh_gpu_instancing",
      "KHR_node_visibility"};
  return kSupported;
}

// Reads files only below `base` (the asset's directory): a glTF must not reach elsewhere.
struct FsGuard {
  std::string base;
  std::vector<std::uint8_t>* glbBin = nullptr;  // the GLB's BIN chunk, read as kGlbBinName
};

// The file name buffer 0 of a GLB is given so tinygltf takes the BIN chunk through the file
// callbacks (ReadWholeFile's vector is swapped in, not copied).
constexpr const char* kGlbBinName = "hdgltf-glb-bin-chunk.bin";
bool IsGlbBin(const FsGuard& g, const std::string& path) {
  const std::string name = kGlbBinName;
  return g.glbBin && path.size() >= name.size() && path.compare(path.size() - name.size(), name.size(), name) == 0 &&
         (path.size() == name.size() || path[path.size() - name.size() - 1] == '/');
}

bool GuardedFileExists(const std::string& path, void* user) {
  auto* g = static_cast<FsGuard*>(user);
  if (IsGlbBin(*g, path)) return true;
  if (g->base.empty()) return false;
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string GuardedExpand(const std::string& path, void*) { return path; }

bool GuardedRead(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* g = static_cast<FsGuard*>(user);
  if (IsGlbBin(*g, path)) {
    out->swap(*g->glbBin);
    g->glbBin = nullptr;  // read once
    return true;
  }
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(path, ec);
  const std::string c = canon.string();
  if (g->base.empty() || ec || c.compare(0, g->base.size(), g->base) != 0) {
    if (err) *err += "refusing to read '" + path + "': outside the asset's directory";
    return false;
  }
  std::ifstream f(c, std::ios::binary | std::ios::ate);
  if (!f) {
    if (err) *err += "cannot read '" + path + "'";
    return false;
  }
  const std::streamoff size = f.tellg();
  if (size < 0 || size > (std::streamoff(1) << 32)) {
    if (err) *err += "'" + path + "' is too large";
    return false;
  }
  out->resize(std::size_t(size));
  f.seekg(0);
  f.read(reinterpret_cast<char*>(out->data()), size);
  return bool(f);
}

bool GuardedWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not allowed";
  return false;
}

// tinygltf image callback: keep the encoded bytes; decoding happens later, only if used.
// Images inside a buffer (GLB, bufferView) are kept as views of it, not copied.
struct ImageSink {
  std::vector<GltfSceneDelegate::EncodedImage>* images;
  const tinygltf::Model* model;
};
bool StoreEncodedImage(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                       const unsigned char* bytes, int size, void* user) {
  auto* sink = static_cast<ImageSink*>(user);
  if (index < 0) return false;
  if (std::size_t(index) >= sink->images->size()) sink->images->resize(std::size_t(index) + 1);
  auto& e = (*sink->images)[std::size_t(index)];
  const std::size_t n = std::size_t(std::max(size, 0));
  e = {};
  for (const tinygltf::Buffer& b : sink->model->buffers) {
    if (!b.data.empty() && bytes >= b.data.data() && bytes + n <= b.data.data() + b.data.size()) {
      e.data = bytes;
      e.size = n;
      break;
    }
  }
  if (!e.data) {
    e.owned.assign(bytes, bytes + n);
    e.data = e.owned.data();
    e.size = n;
  }
  image->as_is = true;
  return true;
}

}  // namespace

GltfSceneDelegate::GltfSceneDelegate() : _model(std::make_shared<tinygltf::Model>()) {}
GltfSceneDelegate::~GltfSceneDelegate() { FinishPrefetch(); }

void GltfSceneDelegate::FinishPrefetch() const {
  if (_prefetch) _prefetch->wait();
}

void GltfSceneDelegate::Warn(const std::string& message, const std::string& pointer) {
  std::lock_guard lock(_diagMutex);
  _diagnostics.push_back({Severity::Warning, message, _file, pointer});
}

std::vector<Diagnostic> GltfSceneDelegate::GetDiagnostics() const {
  std::lock_guard lock(_diagMutex);
  return _diagnostics;
}

Expected<void> GltfSceneDelegate::Load(const SceneSource& source, const SceneLoadOptions& options) {
  _file = source.path;
  FsGuard guard;
  std::error_code ec;
  // The asset's JSON and GLB BIN chunk. A GLB on disk is never read whole: its JSON chunk
  // and its BIN chunk are read into their own buffers, and the BIN buffer is handed to
  // tinygltf as buffer 0 without a copy (see kGlbBinName).
  Prepass prepass;
  std::string text;  // the .gltf's JSON text as tinygltf parses it
  bool binary = false;
  if (!source.bytes) {
    if (!fs::is_regular_file(source.path, ec)) return MakeError(ErrorCode::FileNotFound, "no such file", _file);
    std::ifstream f(source.path, std::ios::binary | std::ios::ate);
    const std::streamoff size = f ? std::streamoff(f.tellg()) : -1;
    if (size < 0) return MakeError(ErrorCode::FileRead, "cannot read file", _file);
    if (size > (std::streamoff(1) << 32)) return MakeError(ErrorCode::FileRead, "file is larger than 4 GiB", _file);
    char magic[4] = {};
    f.seekg(0);
    binary = size >= 4 && f.read(magic, 4) && std::equal(magic, magic + 4, "glTF");
    if (binary) {
      auto parsed = ReadGlbFile(source.path, std::uint64_t(size), _file);
      if (!parsed) return parsed.error();
      prepass = std::move(*parsed);
    } else {
      text.resize(std::size_t(size));
      f.seekg(0);
      if (!f.read(text.data(), size)) return MakeError(ErrorCode::FileRead, "cannot read file", _file);
      prepass.json = nlohmann::json::parse(text, nullptr, false);
    }
    _baseDir = fs::weakly_canonical(fs::absolute(source.path).parent_path(), ec).string();
  } else {
    const std::vector<std::uint8_t>& bytes = *source.bytes;
    binary = bytes.size() >= 4 && std::equal(bytes.begin(), bytes.begin() + 4, "glTF");
    auto parsed = ParseForPrepass(bytes, binary, _file);
    if (!parsed) return parsed.error();
    prepass = std::move(*parsed);
    if (!binary) text.assign(bytes.begin(), bytes.end());
    if (!source.baseDirectory.empty()) _baseDir = fs::weakly_canonical(source.baseDirectory, ec).string();
  }
  guard.base = _baseDir.empty() ? std::string() : (fs::path(_baseDir) / "").string();
  if (auto bad = CheckUris(prepass.json, _file)) return *bad;

  // Draco / meshopt: decoded into plain glTF first (compression.h); tinygltf loads that.
  if (prepass.json.is_object() && UsesGeometryCompression(prepass.json)) {
    BufferFileReader readFile = [&](const std::string& uri, const std::string& pointer) -> Expected<std::vector<std::uint8_t>> {
      std::vector<unsigned char> data;
      std::string why;
      if (guard.base.empty() || !GuardedRead(&data, &why, (fs::path(_baseDir) / PercentDecode(uri)).string(), &guard)) {
        return MakeError(ErrorCode::FileRead, why.empty() ? "cannot read '" + uri + "'" : why, _file, pointer);
      }
      return std::vector<std::uint8_t>(data.begin(), data.end());
    };
    auto r = ExpandGeometryCompression(prepass.json, prepass.hasBin ? &prepass.glbBin : nullptr, _file, readFile);
    if (!r) return r.error();
    prepass.json = std::move(r->json);
    prepass.glbBin = std::move(r->bin);
    prepass.hasBin = true;
    binary = true;  // buffer 0 is now the expanded BIN
  }
  // GLB: buffer 0 (no uri) reads the BIN chunk through a virtual file, swapped into
  // tinygltf's buffer; the JSON is handed over as text.
  if (binary && prepass.json.is_object()) {
    auto& buffers = prepass.json["buffers"];
    if (buffers.is_array() && !buffers.empty() && buffers[0].is_object() && !buffers[0].contains("uri")) {
      if (!prepass.hasBin) return MakeError(ErrorCode::InvalidGltf, "buffer 0 has no uri and the GLB has no BIN chunk", _file, "/buffers/0");
      const auto length = buffers[0].value("byteLength", std::int64_t(-1));
      if (length < 0 || std::uint64_t(length) > prepass.glbBin.size()) {
        return MakeError(ErrorCode::InvalidGltf, "byteLength " + std::to_string(length) + " exceeds the BIN chunk's " +
                         std::to_string(prepass.glbBin.size()) + " bytes", _file, "/buffers/0/byteLength");
      }
      prepass.glbBin.resize(std::size_t(length));  // the chunk may carry up to 3 padding bytes
      buffers[0]["uri"] = kGlbBinName;
      guard.glbBin = &prepass.glbBin;
    }
    text = prepass.json.dump();
  }
  if (binary && !prepass.json.is_object()) return MakeError(ErrorCode::InvalidGltf, "the GLB's JSON chunk is not a JSON object", _file);

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&GuardedFileExists, &GuardedExpand, &GuardedRead, &GuardedWrite, &guard});
  ImageSink sink{&_encodedImages, _model.get()};
  loader.SetImageLoader(&StoreEncodedImage, &sink);
  std::string err, warn;
  bool ok = false;
  try {
    ok = loader.LoadASCIIFromString(_model.get(), &err, &warn, text.data(), unsigned(text.size()), _baseDir);
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  }
  std::string().swap(text);
  std::vector<std::uint8_t>().swap(prepass.glbBin);  // moved into the model (or unused)
  if (!ok) {
    std::string msg = err.empty() ? "cannot parse glTF" : err;
    if (auto nl = msg.find('\n'); nl != std::string::npos) msg = msg.substr(0, nl);
    if (prepass.json.is_discarded() && !msg.empty()) msg = "not valid JSON: " + msg;
    return MakeError(ErrorCode::InvalidGltf, msg, _file, PointerForTinygltfError(msg, prepass.json));
  }
  prepass = {};
  if (!warn.empty()) Warn(warn.substr(0, warn.find('\n')), "");

  // Extensions (§3.12): required ones we lack are fatal, optional ones are ignored with a note.
  for (std::size_t i = 0; i < _model->extensionsRequired.size(); ++i) {
    const std::string& e = _model->extensionsRequired[i];
    if (!SupportedExtensions().count(e)) {
      return MakeError(ErrorCode::UnsupportedExtension, "required extension " + e + " is not supported", _file,
                       "/extensionsRequired/" + std::to_string(i));
    }
  }
  for (std::size_t i = 0; i < _model->extensionsUsed.size(); ++i) {
    if (!SupportedExtensions().count(_model->extensionsUsed[i])) {
      Warn("extension " + _model->extensionsUsed[i] + " is not supported and is ignored", "/extensionsUsed/" + std::to_string(i));
    }
  }

  // Scene selection: by name, by index, else the default scene, else scene 0 (§3.5.1).
  const int sceneCount = int(_model->scenes.size());
  _sceneIndex = _model->defaultScene >= 0 ? _model->defaultScene : (sceneCount ? 0 : -1);
  if (!options.sceneName.empty()) {
    auto it = std::find_if(_model->scenes.begin(), _model->scenes.end(), [&](const auto& s) { return s.name == options.sceneName; });
    if (it == _model->scenes.end()) return MakeError(ErrorCode::InvalidValue, "no scene named '" + options.sceneName + "'", _file, "/scenes");
    _sceneIndex = int(it - _model->scenes.begin());
  } else if (options.sceneIndex >= 0) {
    if (options.sceneIndex >= sceneCount) {
      return MakeError(ErrorCode::InvalidValue, "scene " + std::to_string(options.sceneIndex) + " does not exist", _file, "/scenes");
    }
    _sceneIndex = options.sceneIndex;
  }
  if (_sceneIndex >= sceneCount) return MakeError(ErrorCode::InvalidGltf, "default scene does not exist", _file, "/scene");

  // Animation (--time): sampled into the nodes' TRS and weights before anything reads them.
  if (options.time >= 0.0) {
    auto applied = ApplyAnimations(*_model, options.time, _file);
    if (!applied) return applied.error();
    _animationChannelsApplied = *applied;
  }

  _materialTranslator = CreateMetallicRoughnessTranslator(_file);
  _refineLevelOverride = options.refineLevel > 8 ? 8 : options.refineLevel;
  _nodes.resize(_model->nodes.size());

  // Translate the hierarchy now (cheap: no decoding); prims are inserted by Populate.
  std::vector<int> stack;
  const PrimPath root = PrimPath::AbsoluteRoot().AppendChild("Scene");
  if (_sceneIndex >= 0) {
    const auto& roots = _model->scenes[_sceneIndex].nodes;
    for (std::size_t i = 0; i < roots.size(); ++i) {
      if (roots[i] < 0 || std::size_t(roots[i]) >= _model->nodes.size()) {
        return MakeError(ErrorCode::OutOfBounds, "node " + std::to_string(roots[i]) + " does not exist", _file,
                         "/scenes/" + std::to_string(_sceneIndex) + "/nodes/" + std::to_string(i));
      }
      TranslateNode(roots[i], root, glm::dmat4(1.0), true, stack);
    }
  }
  // Errors found while translating primitives (bad accessors) are fatal: report the first.
  for (const auto& d : _diagnostics) {
    if (d.severity == Severity::Error) return MakeError(ErrorCode::InvalidGltf, d.message, d.file, d.jsonPointer);
  }
  if (auto posed = PoseDeformedMeshes(); !posed) return posed.error();
  GenerateMissingTangents();
  _primitiveCache.clear();  // only needed while translating; the meshes hold what they share
  // Prim ids in path order: deterministic across runs.
  int id = 0;
  for (auto& [path, mesh] : _meshes) mesh->primId = id++;
  if (options.prefetchImages) StartImagePrefetch();
  return {};
}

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
  for (auto& [path, mp] : _meshes) {
    Mesh& m = *mp;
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
  std::vector<glm::dmat4> globals;
  for (auto& [path, m] : _meshes) {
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

void GltfSceneDelegate::TranslateNode(int nodeIndex, const PrimPath& parentPath, const glm::dmat4& parentWorld,
                                      bool parentVisible, std::vector<int>& stack) {
  const std::string ptr = "/nodes/" + std::to_string(nodeIndex);
  if (std::find(stack.begin(), stack.end(), nodeIndex) != stack.end() || _nodes[nodeIndex]) {
    // §3.5.3: the node hierarchy is a forest; a node with two parents or a cycle is invalid.
    std::lock_guard lock(_diagMutex);
    _diagnostics.push_back({Severity::Error, "node is reached twice (a cycle or two parents)", _file, ptr});
    return;
  }
  const tinygltf::Node& n = _model->nodes[nodeIndex];
  auto node = std::make_unique<Node>();
  node->index = nodeIndex;
  node->parent = stack.empty() ? -1 : stack.back();
  std::string name = PrimPath::MakeValidName(n.name, "node");
  if (n.name.empty()) name = "node" + std::to_string(nodeIndex);
  PrimPath path = parentPath.AppendChild(name);
  // Siblings with the same name get the node index appended.
  for (const auto& other : _nodes) {
    if (other && other->path == path) {
      path = parentPath.AppendChild(name + "_" + std::to_string(nodeIndex));
      break;
    }
  }
  node->path = path;
  _nodePaths[path] = nodeIndex;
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
    _diagnostics.push_back({Severity::Error, "node transform is not finite (it overflows double precision)", _file, ptr});
    node->local = glm::dmat4(1.0);
  }
  node->world = parentWorld * node->local;
  // KHR_node_visibility: a hidden node hides its subtree.
  if (auto it = n.extensions.find("KHR_node_visibility"); it != n.extensions.end() && it->second.Has("visible") &&
                                                        it->second.Get("visible").IsBool()) {
    node->visibleSelf = it->second.Get("visible").Get<bool>();
  }
  node->visible = parentVisible && node->visibleSelf;
  Node* raw = node.get();
  _nodes[nodeIndex] = std::move(node);

  if (n.mesh >= 0) {
    if (std::size_t(n.mesh) >= _model->meshes.size()) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, "mesh " + std::to_string(n.mesh) + " does not exist", _file, ptr + "/mesh"});
    } else {
      const std::size_t before = raw->rprims.size();
      TranslatePrimitives(nodeIndex, path, raw->world);
      if (auto it = n.extensions.find("EXT_mesh_gpu_instancing"); it != n.extensions.end()) {
        TranslateInstancer(nodeIndex, path, it->second, before);
      }
    }
  }
  if (n.camera >= 0) {
    if (std::size_t(n.camera) >= _model->cameras.size()) {
      Warn("camera " + std::to_string(n.camera) + " does not exist; ignored", ptr + "/camera");
    } else {
      raw->camera = path.AppendChild("camera");
      _cameras[raw->camera] = nodeIndex;
    }
  }
  if (auto it = n.extensions.find("KHR_lights_punctual"); it != n.extensions.end()) {
    const tinygltf::Value& l = it->second.Get("light");
    const int li = l.IsInt() ? l.GetNumberAsInt() : -1;
    if (li < 0 || std::size_t(li) >= _model->lights.size()) {
      Warn("light does not exist; ignored", ptr + "/extensions/KHR_lights_punctual/light");
    } else {
      raw->light = path.AppendChild("light");
      _lights[raw->light] = nodeIndex;
    }
  }
  stack.push_back(nodeIndex);
  for (std::size_t c = 0; c < n.children.size(); ++c) {
    const int child = n.children[c];
    if (child < 0 || std::size_t(child) >= _model->nodes.size()) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, "child node " + std::to_string(child) + " does not exist", _file,
                              ptr + "/children/" + std::to_string(c)});
      continue;
    }
    TranslateNode(child, path, raw->world, raw->visible, stack);
  }
  stack.pop_back();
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
    const std::string ptr = "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(p);
    auto fail = [&](const Error& e) {
      std::lock_guard lock(_diagMutex);
      _diagnostics.push_back({Severity::Error, e.message, _file, e.jsonPointer.empty() ? ptr : e.jsonPointer});
    };
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN) {
      Warn("primitive mode " + std::to_string(mode) + " is not a glTF mode; skipped", ptr + "/mode");
      continue;
    }
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) {
      Warn("primitive has no POSITION; skipped", ptr + "/attributes");
      continue;
    }
    // Convert the primitive's arrays (shared by every node that uses this mesh).
    // Keyed by the accessors the primitive reads: meshes that reuse accessors share arrays.
    std::string cacheKey = std::to_string(mode) + "/" + std::to_string(prim.indices);
    for (const auto& [name, accessor] : prim.attributes) cacheKey += "/" + name + "=" + std::to_string(accessor);
    auto& cache = _primitiveCache;
    std::shared_ptr<PrimitiveArrays> arrays = cache[cacheKey];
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
        if (normals->size() != vertexCount) return fail(MakeError(ErrorCode::InvalidGltf, "NORMAL count differs from POSITION", _file, ptr + "/attributes/NORMAL"));
        arrays->normals = std::move(*normals);
      }
      if (auto it = prim.attributes.find("TANGENT"); it != prim.attributes.end()) {
        auto t = ReadAttribute<glm::vec4>(it->second, 4);
        if (!t) return fail(t.error());
        if (t->size() != vertexCount) return fail(MakeError(ErrorCode::InvalidGltf, "TANGENT count differs from POSITION", _file, ptr + "/attributes/TANGENT"));
        arrays->tangents = std::move(*t);
      }
      for (int set = 0; set < 4; ++set) {
        auto it = prim.attributes.find("TEXCOORD_" + std::to_string(set));
        if (it == prim.attributes.end()) break;
        auto uv = ReadAttribute<glm::vec2>(it->second, 2);
        if (!uv) return fail(uv.error());
        if (uv->size() != vertexCount) return fail(MakeError(ErrorCode::InvalidGltf, "TEXCOORD count differs from POSITION", _file, ptr + "/attributes/TEXCOORD_" + std::to_string(set)));
        arrays->texcoords.push_back(std::move(*uv));
      }
      if (auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
        auto c = ReadAccessorFloats(*_model, it->second, 0, _file);
        if (!c) return fail(c.error());
        const int comps = AccessorComponents(_model->accessors[it->second].type);
        if ((comps != 3 && comps != 4) || c->size() / comps != vertexCount) {
          return fail(MakeError(ErrorCode::InvalidGltf, "COLOR_0 must be VEC3/VEC4 with one value per vertex", _file, ptr + "/attributes/COLOR_0"));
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
    if (mode == TINYGLTF_MODE_TRIANGLES) ApplySubdivisionExtras(nodeIndex, meshIndex, ptr, *m);
    if (prim.material >= 0 && std::size_t(prim.material) >= _model->materials.size()) {
      Warn("material " + std::to_string(prim.material) + " does not exist; using the default material", ptr + "/material");
      m->materialId = MaterialPathFor(-1);
    } else {
      m->materialId = MaterialPathFor(prim.material);
      if (prim.material >= 0) m->doubleSided = _model->materials[prim.material].doubleSided;
    }
    const PrimPath id = nodePath.AppendChild("prim" + std::to_string(p));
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

// Texture bprims a material's network reads (its nodes' `file` inputs).
std::set<PrimPath> GltfSceneDelegate::TexturesOf(const PrimPath& material) const {
  std::set<PrimPath> out;
  auto it = _materials.find(material);
  if (it == _materials.end()) return out;
  for (const auto& [nodePath, node] : it->second.nodes) {
    for (const auto& [input, value] : node.parameters) {
      if (auto* p = ValueGet<PrimPath>(value); p && _textures.count(*p)) out.insert(*p);
    }
  }
  return out;
}

std::set<PrimPath> GltfSceneDelegate::VisibleTextures() const {
  std::set<PrimPath> materials, out;
  for (const auto& [path, mesh] : _meshes) {
    if (_nodes[mesh->nodeIndex]->visible) materials.insert(mesh->materialId);
  }
  for (const PrimPath& material : materials) {
    for (const PrimPath& tex : TexturesOf(material)) out.insert(tex);
  }
  return out;
}

void GltfSceneDelegate::StartImagePrefetch() {
  std::vector<std::pair<std::size_t, PrimPath>> order;
  for (const PrimPath& tex : VisibleTextures()) {
    const int image = _textures.at(tex)->imageIndex;
    const std::size_t bytes = image >= 0 && std::size_t(image) < _encodedImages.size() ? _encodedImages[image].size : 0;
    order.push_back({bytes, tex});
  }
  if (order.empty()) return;
  // Largest first: a big (often progressive) JPEG decodes while the host creates its context.
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  _prefetch = std::make_unique<tbb::task_group>();
  for (const auto& [bytes, tex] : order) {
    const PrimPath id = tex;
    _prefetch->run([this, id] { (void)Get(id, TextureTokens().image); });  // the same once-only decode Sync uses
  }
}

// Only the textures of materials bound to visible prims enter the index (and so are ever
// decoded); a prim made visible later brings its textures in and re-syncs its material.
void GltfSceneDelegate::InsertVisibleTextures(bool markMaterials) {
  if (!_index) return;
  std::set<PrimPath> materials;
  for (const auto& [path, mesh] : _meshes) {
    if (_nodes[mesh->nodeIndex]->visible) materials.insert(mesh->materialId);
  }
  for (const PrimPath& material : materials) {
    bool added = false;
    for (const PrimPath& tex : TexturesOf(material)) {
      if (_insertedTextures.insert(tex).second) {
        _index->InsertBprim(PrimTypeTokens().texture, this, tex);
        added = true;
      }
    }
    if (added && markMaterials) _index->GetChangeTracker().MarkSprimDirty(material, MaterialDirtyBits::DirtyResource);
  }
}

void GltfSceneDelegate::Populate(RenderIndex& index) {
  _index = &index;
  const auto& t = PrimTypeTokens();
  _insertedTextures.clear();
  InsertVisibleTextures(false);
  for (const auto& [path, net] : _materials) index.InsertSprim(t.material, this, path);
  for (const auto& [path, node] : _cameras) index.InsertSprim(t.camera, this, path);
  for (const auto& [path, node] : _lights) index.InsertSprim(t.light, this, path);
  for (const auto& [path, mesh] : _meshes) index.InsertRprim(mesh->type, this, path);
}

MeshTopology GltfSceneDelegate::GetMeshTopology(const PrimPath& id) {
  auto it = _meshes.find(id);
  if (it == _meshes.end()) return MeshTopology();
  MeshTopology t = *it->second->topology;
  t.orientation = it->second->orientation;
  return t;
}

BasisCurvesTopology GltfSceneDelegate::GetBasisCurvesTopology(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it == _meshes.end() ? BasisCurvesTopology() : it->second->curves;
}

Range3d GltfSceneDelegate::GetExtent(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it == _meshes.end() ? Range3d() : it->second->extent;
}

glm::dmat4 GltfSceneDelegate::GetTransform(const PrimPath& id) {
  if (auto it = _meshes.find(id); it != _meshes.end()) {
    // Skinned points are in world space; instanced prims are placed by their instancer.
    const Mesh& m = *it->second;
    return m.skinned || !m.instancerId.IsEmpty() ? glm::dmat4(1.0) : _nodes[m.nodeIndex]->world;
  }
  if (auto it = _cameras.find(id); it != _cameras.end()) return _nodes[it->second]->world;
  if (auto it = _lights.find(id); it != _lights.end()) return _nodes[it->second]->world;
  if (auto it = _nodePaths.find(id); it != _nodePaths.end() && _nodes[it->second]) return _nodes[it->second]->world;
  return glm::dmat4(1.0);
}

bool GltfSceneDelegate::GetVisible(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it != _meshes.end() && _nodes[it->second->nodeIndex]->visible;
}

bool GltfSceneDelegate::GetDoubleSided(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it != _meshes.end() && it->second->doubleSided;
}

CullStyle GltfSceneDelegate::GetCullStyle(const PrimPath& id) {
  // glTF §3.9.6: single-sided materials cull back faces; doubleSided disables culling.
  return GetDoubleSided(id) ? CullStyle::Nothing : CullStyle::BackUnlessDoubleSided;
}

Value GltfSceneDelegate::Get(const PrimPath& id, const Token& key) {
  const auto& pv = PrimvarTokens();
  if (auto it = _meshes.find(id); it != _meshes.end()) {
    const Mesh& m = *it->second;
    if (key == pv.points) return m.points;
    if (key == pv.normals) return m.normals.empty() ? Value() : Value(m.normals);
    if (key == pv.tangents) return m.tangents.empty() ? Value() : Value(m.tangents);
    if (key == pv.color0) return m.color0.empty() ? Value() : Value(m.color0);
    const Token sets[4] = {pv.st0, pv.st1, pv.st2, pv.st3};
    for (std::size_t s = 0; s < 4 && s < m.texcoords.size(); ++s) {
      if (key == sets[s]) return m.texcoords[s];
    }
    return {};
  }
  if (auto it = _instancers.find(id); it != _instancers.end()) {
    if (key == pv.instanceTranslations) return it->second->translations.empty() ? Value() : Value(it->second->translations);
    if (key == pv.instanceRotations) return it->second->rotations.empty() ? Value() : Value(it->second->rotations);
    if (key == pv.instanceScales) return it->second->scales.empty() ? Value() : Value(it->second->scales);
    return {};
  }
  if (auto it = _textures.find(id); it != _textures.end()) {
    const auto& tt = TextureTokens();
    Texture& tex = *it->second;
    if (key == tt.colorSpace) return tex.colorSpace;
    if (key == tt.sourcePath) {
      const tinygltf::Image& img = _model->images[tex.imageIndex];
      return img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? std::string() : (fs::path(_baseDir) / img.uri).string();
    }
    if (key != tt.image) return {};
    // Decode on first request, once, whichever thread asks first.
    std::call_once(tex.once, [&] {
      ++_imagesDecoded;
      const tinygltf::Image& img = _model->images[tex.imageIndex];
      const std::string ptr = "/images/" + std::to_string(tex.imageIndex);
      static const EncodedImage kNone;
      const EncodedImage& bytes = std::size_t(tex.imageIndex) < _encodedImages.size() ? _encodedImages[tex.imageIndex] : kNone;
      auto decoded = DecodeImage(bytes.data, bytes.size, img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? img.name : img.uri, img.mimeType,
                                 tex.colorSpace);
      if (!decoded) {
        Warn(decoded.error().message + "; the texture reads as its fallback", ptr);
        return;
      }
      tex.image = *decoded;
    });
    return tex.image ? Value(tex.image) : Value();
  }
  return {};
}

PrimvarDescriptorVector GltfSceneDelegate::GetPrimvarDescriptors(const PrimPath& id, Interpolation interpolation) {
  PrimvarDescriptorVector out;
  auto it = _meshes.find(id);
  if (it == _meshes.end() || interpolation != Interpolation::Vertex) return out;
  const auto& pv = PrimvarTokens();
  const Mesh& m = *it->second;
  out.push_back({pv.points, Interpolation::Vertex, PrimvarRole::Point, false});
  if (!m.normals.empty()) out.push_back({pv.normals, Interpolation::Vertex, PrimvarRole::Normal, false});
  if (!m.tangents.empty()) out.push_back({pv.tangents, Interpolation::Vertex, PrimvarRole::Vector, false});
  const Token sets[4] = {pv.st0, pv.st1, pv.st2, pv.st3};
  for (std::size_t s = 0; s < m.texcoords.size() && s < 4; ++s) {
    out.push_back({sets[s], Interpolation::Vertex, PrimvarRole::TextureCoordinate, false});
  }
  if (!m.color0.empty()) out.push_back({pv.color0, Interpolation::Vertex, PrimvarRole::Color, false});
  return out;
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
void GltfSceneDelegate::ApplySubdivisionExtras(int nodeIndex, int meshIndex, const std::string& pointer, Mesh& mesh) {
  const tinygltf::Value* sub = SubdivisionExtras(_model->nodes[nodeIndex].extras);
  std::string ptr = "/nodes/" + std::to_string(nodeIndex) + "/extras/subdivision";
  if (!sub) {
    sub = SubdivisionExtras(_model->meshes[meshIndex].extras);
    ptr = "/meshes/" + std::to_string(meshIndex) + "/extras/subdivision";
  }
  if (!sub) return;
  (void)pointer;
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

DisplayStyle GltfSceneDelegate::GetDisplayStyle(const PrimPath& id) {
  DisplayStyle s;
  auto it = _meshes.find(id);
  if (it == _meshes.end() || it->second->topology->scheme == SubdivisionScheme::None) return s;
  s.refineLevel = _refineLevelOverride >= 0 ? _refineLevelOverride : it->second->refineLevel;
  s.adaptiveRefinement = it->second->adaptive;
  return s;
}

SubdivTags GltfSceneDelegate::GetSubdivTags(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it == _meshes.end() ? SubdivTags() : it->second->topology->subdivTags;
}

PrimPath GltfSceneDelegate::GetInstancerId(const PrimPath& prototypeId) {
  auto it = _meshes.find(prototypeId);
  return it == _meshes.end() ? PrimPath() : it->second->instancerId;
}

glm::dmat4 GltfSceneDelegate::GetInstancerTransform(const PrimPath& instancerId) {
  auto it = _instancers.find(instancerId);
  return it == _instancers.end() ? glm::dmat4(1.0) : _nodes[it->second->nodeIndex]->world;
}

std::vector<PrimPath> GltfSceneDelegate::GetInstancerIds() const {
  std::vector<PrimPath> out;
  for (const auto& [path, inst] : _instancers) out.push_back(path);
  return out;
}

PrimPath GltfSceneDelegate::GetMaterialId(const PrimPath& rprimId) {
  auto it = _meshes.find(rprimId);
  return it == _meshes.end() ? PrimPath() : it->second->materialId;
}

int GltfSceneDelegate::GetPrimId(const PrimPath& rprimId) {
  auto it = _meshes.find(rprimId);
  return it == _meshes.end() ? 0 : it->second->primId;
}

MaterialNetwork GltfSceneDelegate::GetMaterialResource(const PrimPath& materialId) {
  auto it = _materials.find(materialId);
  return it == _materials.end() ? MaterialNetwork() : it->second;
}

Value GltfSceneDelegate::GetCameraParamValue(const PrimPath& cameraId, const Token& key) {
  auto it = _cameras.find(cameraId);
  if (it == _cameras.end()) return {};
  const auto& t = CameraTokens();
  const int ci = _model->nodes[it->second].camera;
  const tinygltf::Camera& c = _model->cameras[ci];
  const bool ortho = c.type == "orthographic";
  if (key == t.projection) return ortho ? t.orthographic : t.perspective;
  if (key == t.sourceName) return c.name;
  if (key == t.sourceIndex) return ci;
  if (ortho) {
    if (key == t.xmag) return c.orthographic.xmag;
    if (key == t.ymag) return c.orthographic.ymag;
    if (key == t.znear) return c.orthographic.znear;
    if (key == t.zfar) return c.orthographic.zfar;
    return {};
  }
  if (key == t.yfov) return c.perspective.yfov;
  if (key == t.aspectRatio) return c.perspective.aspectRatio;
  if (key == t.znear) return c.perspective.znear;
  if (key == t.zfar) return c.perspective.zfar;  // 0 = infinite (§5.13)
  return {};
}

Value GltfSceneDelegate::GetLightParamValue(const PrimPath& lightId, const Token& key) {
  auto it = _lights.find(lightId);
  if (it == _lights.end()) return {};
  const auto& t = LightTokens();
  const tinygltf::Value& l = _model->nodes[it->second].extensions.at("KHR_lights_punctual").Get("light");
  const tinygltf::Light& light = _model->lights[l.GetNumberAsInt()];
  if (key == t.lightType) return light.type == "spot" ? t.spot : light.type == "point" ? t.point : t.directional;
  if (key == t.color) {
    glm::vec3 c(1.0f);
    for (int i = 0; i < 3 && i < int(light.color.size()); ++i) c[i] = float(light.color[i]);
    return c;
  }
  if (key == t.intensity) return light.intensity;
  if (key == t.range) return light.range;
  if (key == t.innerConeAngle) return light.spot.innerConeAngle;
  if (key == t.outerConeAngle) return light.spot.outerConeAngle;
  if (key == t.sourceName) return light.name;
  return {};
}

std::size_t GltfSceneDelegate::GetDecodedImageCount() const {
  FinishPrefetch();  // edits and counts never race the background decodes
  std::size_t n = 0;
  for (const auto& [path, tex] : _textures) n += tex->image ? 1 : 0;
  return n;
}

std::vector<PrimPath> GltfSceneDelegate::GetCameraIds() const {
  std::vector<std::pair<int, PrimPath>> ordered;
  for (const auto& [path, node] : _cameras) ordered.push_back({_model->nodes[node].camera * 100000 + node, path});
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<PrimPath> out;
  for (auto& o : ordered) out.push_back(o.second);
  return out;
}

// --- Edits ------------------------------------------------------------------------------

Expected<void> GltfSceneDelegate::SetMaterialParameter(const PrimPath& nodePath, const Token& input, const Value& value) {
  FinishPrefetch();  // edits and counts never race the background decodes
  const PrimPath material = nodePath.GetParent();
  auto it = _materials.find(material);
  if (it == _materials.end() || !it->second.nodes.count(nodePath)) {
    return MakeError(ErrorCode::InvalidValue, "no material node " + nodePath.GetString(), _file);
  }
  it->second.nodes[nodePath].parameters[input] = value;
  if (_index) _index->GetChangeTracker().MarkSprimDirty(material, MaterialDirtyBits::DirtyParams);
  return {};
}

Expected<void> GltfSceneDelegate::SetMaterialNetwork(const PrimPath& materialId, MaterialNetwork network) {
  FinishPrefetch();  // edits and counts never race the background decodes
  auto it = _materials.find(materialId);
  if (it == _materials.end()) return MakeError(ErrorCode::InvalidValue, "no material " + materialId.GetString(), _file);
  it->second = std::move(network);
  if (_index) _index->GetChangeTracker().MarkSprimDirty(materialId, MaterialDirtyBits::DirtyResource);
  return {};
}

void GltfSceneDelegate::UpdateWorldTransforms(int nodeIndex, const glm::dmat4& parentWorld, bool parentVisible) {
  Node& n = *_nodes[nodeIndex];
  n.world = parentWorld * n.local;
  const bool wasVisible = n.visible;
  n.visible = parentVisible && n.visibleSelf;
  if (_index) {
    auto& tracker = _index->GetChangeTracker();
    DirtyBits bits = RprimDirtyBits::DirtyTransform;
    if (wasVisible != n.visible) bits |= RprimDirtyBits::DirtyVisibility;
    for (const PrimPath& r : n.rprims) {
      // An instanced prim is placed by its instancer, whose transform is this node's.
      const bool instanced = !_meshes[r]->instancerId.IsEmpty();
      tracker.MarkRprimDirty(r, instanced ? bits | RprimDirtyBits::DirtyInstancer : bits);
    }
    if (!n.camera.IsEmpty()) tracker.MarkSprimDirty(n.camera, CameraDirtyBits::DirtyTransform);
    if (!n.light.IsEmpty()) tracker.MarkSprimDirty(n.light, LightDirtyBits::DirtyTransform);
  }
  for (int child : _model->nodes[nodeIndex].children) {
    if (child >= 0 && std::size_t(child) < _nodes.size() && _nodes[child]) UpdateWorldTransforms(child, n.world, n.visible);
  }
}

namespace {
int FindNode(const tinygltf::Model& model, const std::vector<std::unique_ptr<GltfSceneDelegate::Node>>& nodes,
             const std::string& name) {
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    if (nodes[i] && model.nodes[i].name == name) return int(i);
  }
  return -1;
}
}  // namespace

Expected<void> GltfSceneDelegate::SetNodeLocalTransform(const std::string& nodeName, const glm::dmat4& local) {
  FinishPrefetch();  // edits and counts never race the background decodes
  const int i = FindNode(*_model, _nodes, nodeName);
  if (i < 0) return MakeError(ErrorCode::InvalidValue, "no node named '" + nodeName + "' in the scene", _file);
  _nodes[i]->local = local;
  const Node& n = *_nodes[i];
  const glm::dmat4 parentWorld = n.parent >= 0 ? _nodes[n.parent]->world : glm::dmat4(1.0);
  const bool parentVisible = n.parent >= 0 ? _nodes[n.parent]->visible : true;
  UpdateWorldTransforms(i, parentWorld, parentVisible);
  return {};
}

Expected<void> GltfSceneDelegate::SetNodeVisible(const std::string& nodeName, bool visible) {
  FinishPrefetch();  // edits and counts never race the background decodes
  const int i = FindNode(*_model, _nodes, nodeName);
  if (i < 0) return MakeError(ErrorCode::InvalidValue, "no node named '" + nodeName + "' in the scene", _file);
  _nodes[i]->visibleSelf = visible;
  const Node& n = *_nodes[i];
  const bool parentVisible = n.parent >= 0 ? _nodes[n.parent]->visible : true;
  // Only visibility changes here; transforms stay, so mark just DirtyVisibility.
  std::vector<int> stack{i};
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    Node& nk = *_nodes[k];
    const bool pv = nk.parent >= 0 && k != i ? _nodes[nk.parent]->visible : parentVisible;
    const bool was = nk.visible;
    nk.visible = pv && nk.visibleSelf;
    if (was != nk.visible && _index) {
      for (const PrimPath& r : nk.rprims) _index->GetChangeTracker().MarkRprimDirty(r, RprimDirtyBits::DirtyVisibility);
    }
    for (int child : _model->nodes[k].children) {
      if (child >= 0 && std::size_t(child) < _nodes.size() && _nodes[child]) stack.push_back(child);
    }
  }
  if (visible) InsertVisibleTextures(true);
  return {};
}

Expected<void> GltfSceneDelegate::SetImage(const std::string& image, std::vector<std::uint8_t> encoded) {
  FinishPrefetch();  // no decode of the old bytes is in flight while they are replaced
  int index = -1;
  for (std::size_t i = 0; i < _model->images.size() && index < 0; ++i) {
    if (!image.empty() && _model->images[i].name == image) index = int(i);
  }
  if (index < 0 && !image.empty() && image.size() < 10 &&
      std::all_of(image.begin(), image.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const int i = std::stoi(image);
    if (std::size_t(i) < _model->images.size()) index = i;
  }
  if (index < 0) return MakeError(ErrorCode::InvalidValue, "no image named '" + image + "' in the scene", _file);
  tinygltf::Image& img = _model->images[index];
  const std::string ptr = "/images/" + std::to_string(index);
  if (auto ok = ProbeImage(encoded.data(), encoded.size(), image, img.mimeType); !ok) {
    return MakeError(ErrorCode::ImageIO, ok.error().message + " (replacement for " + ptr + ")", _file, ptr);
  }
  if (_encodedImages.size() < _model->images.size()) _encodedImages.resize(_model->images.size());
  EncodedImage& e = _encodedImages[index];
  e.owned = std::move(encoded);
  e.data = e.owned.data();
  e.size = e.owned.size();
  // The bytes no longer come from a file: no source path, and the format is sniffed again.
  img.uri.clear();
  img.mimeType.clear();
  for (auto& [path, tex] : _textures) {
    if (tex->imageIndex != index) continue;
    auto fresh = std::make_unique<Texture>();
    fresh->imageIndex = index;
    fresh->colorSpace = tex->colorSpace;
    tex = std::move(fresh);
    if (_index && _insertedTextures.count(path)) _index->GetChangeTracker().MarkBprimDirty(path, BprimDirtyBits::DirtyTexture);
  }
  return {};
}

}  // namespace hdgltf::gltf

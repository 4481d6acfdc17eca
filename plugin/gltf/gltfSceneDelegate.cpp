// GltfSceneDelegate: loading (parse, extensions, scene selection), population of the
// render index and the lazy texture decode set. Translation of the hierarchy is in
// gltfTranslation.cpp, the render index's queries in gltfQueries.cpp, edits in gltfEdits.cpp.
#include "gltfSceneDelegate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <cctype>
#include <cstring>
#include <optional>
#include <set>
#include <unordered_set>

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
#include "validator.h"
#include "tangents.h"
#include "gltfSceneTypes.h"
#include "sandboxedFiles.h"
#include "splitLoad.h"
#include "hdgltf/schema/tokens.h"
#include "imageDecoder.h"
#include "materialTranslator.h"

namespace hdgltf::gltf {
namespace fs = std::filesystem;

namespace {

// The top-level members the loader reads before tinygltf does (asset, URIs, extensions):
// the rest of a large document is lexed here, not built (tinygltf builds its own).
nlohmann::json ParseLoaderMembers(const std::string& text) {
  static const std::vector<std::string> kMembers = {"asset", "buffers", "images", "extensionsUsed", "extensionsRequired"};
  // A large document: those members found by a lexical scan (splitLoad.h) and parsed alone;
  // the rest is parsed by tinygltf, which reports its syntax errors as before.
  if (text.size() >= (std::size_t(1) << 20)) {
    if (auto spans = ScanTopLevelMembers(text, kMembers, false)) {
      nlohmann::json out = nlohmann::json::object();
      bool parsed = true;
      for (const ArrayElements& m : *spans) {
        nlohmann::json value = nlohmann::json::parse(text.begin() + std::ptrdiff_t(m.begin), text.begin() + std::ptrdiff_t(m.end), nullptr, false);
        if (value.is_discarded()) {
          parsed = false;
          break;
        }
        out[m.member] = std::move(value);
      }
      if (parsed) return out;
    }
  }
  bool keep = true;
  return nlohmann::json::parse(
      text,
      [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        if (depth == 1 && event == nlohmann::json::parse_event_t::key) {
          keep = parsed == "asset" || parsed == "buffers" || parsed == "images" || parsed == "extensionsUsed" ||
                 parsed == "extensionsRequired";
          return keep;
        }
        return depth < 1 || keep;
      },
      false);
}

const std::set<std::string>& SupportedExtensions() {
  static const std::set<std::string> kSupported = {
      "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_unlit", "KHR_mesh_quantization",
      "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_clearcoat", "KHR_texture_transform",
      "KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression", "EXT_mesh_gpu_instancing",
      "KHR_node_visibility", "KHR_materials_variants", "KHR_materials_sheen", "KHR_materials_pbrSpecularGlossiness",
      "KHR_materials_iridescence", "KHR_materials_anisotropy", "KHR_materials_transmission", "KHR_materials_volume",
      "KHR_materials_dispersion"};
  return kSupported;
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

// A .gltf buffer without uri has no data (only a GLB's first buffer reads the BIN chunk).
// The specification allows it; when no buffer view reads it, it loads as an empty buffer
// (a warning); when one does, the asset cannot be drawn faithfully and it is an error
// naming the view.
Expected<void> GltfSceneDelegate::SupplyBuffersWithoutUri(Prepass& prepass, bool& filtered, std::string& text) {
  if (!prepass.json.is_object()) return {};
  auto buffers = prepass.json.find("buffers");
  if (buffers == prepass.json.end() || !buffers->is_array()) return {};
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < buffers->size(); ++i) {
    if ((*buffers)[i].is_object() && !(*buffers)[i].contains("uri")) missing.push_back(i);
  }
  if (missing.empty()) return {};
  nlohmann::json full = filtered ? nlohmann::json::parse(text, nullptr, false) : prepass.json;
  if (!full.is_object()) return {};  // tinygltf reports the syntax error
  if (auto views = full.find("bufferViews"); views != full.end() && views->is_array()) {
    for (std::size_t v = 0; v < views->size(); ++v) {
      const auto& view = (*views)[v];
      if (!view.is_object() || !view.contains("buffer") || !view["buffer"].is_number_integer()) continue;
      const auto b = view["buffer"].get<std::int64_t>();
      if (b >= 0 && std::find(missing.begin(), missing.end(), std::size_t(b)) != missing.end()) {
        return MakeError(ErrorCode::InvalidGltf, "buffer " + std::to_string(b) + " has no uri and a .gltf has no BIN chunk, but buffer view " +
                         std::to_string(v) + " reads it", _file, "/bufferViews/" + std::to_string(v) + "/buffer");
      }
    }
  }
  for (std::size_t i : missing) {
    Warn("buffer " + std::to_string(i) + " has no uri (no data in a .gltf) and no buffer view reads it; it loads as a placeholder",
         "/buffers/" + std::to_string(i));
    full["buffers"][i]["uri"] = kEmptyBufferName;
    full["buffers"][i]["byteLength"] = 1;  // tinygltf refuses an empty file: one zero byte
  }
  text = full.dump();
  prepass.json = std::move(full);
  filtered = false;
  return {};
}

// The rules read values of unexpected JSON types defensively; should one still throw, the
// pass stops with a message rather than taking the process down.
void GltfSceneDelegate::GuardValidation(const std::function<void()>& rules) {
  try {
    rules();
  } catch (const std::exception& e) {
    _validation.push_back({Severity::Error, std::string("the validation pass stopped: ") + e.what(), _file, "", "HDGLTF_VALIDATION_STOPPED"});
  }
}

Expected<void> GltfSceneDelegate::Load(const SceneSource& source, const SceneLoadOptions& options) {
  _file = source.path;
  _validation.clear();
  FsGuard guard;
  std::error_code ec;
  // The asset's JSON and GLB BIN chunk. A GLB on disk is never read whole: its JSON chunk
  // and its BIN chunk are read into their own buffers, and the BIN buffer is handed to
  // tinygltf as buffer 0 without a copy (see kGlbBinName).
  Prepass prepass;
  bool filtered = false;  // prepass.json holds only the members the loader reads (text .gltf)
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
      if (options.validate) {
        std::ifstream g(source.path, std::ios::binary);
        _validation = ValidateGlb(std::uint64_t(size), [&](std::uint64_t offset, std::size_t n, std::uint8_t* out) {
          g.seekg(std::streamoff(offset));
          return bool(g.read(reinterpret_cast<char*>(out), std::streamsize(n)));
        }, _file);
      }
      auto parsed = ReadGlbFile(source.path, std::uint64_t(size), _file);
      if (!parsed) return parsed.error();
      prepass = std::move(*parsed);
    } else {
      text.resize(std::size_t(size));
      f.seekg(0);
      if (!f.read(text.data(), size)) return MakeError(ErrorCode::FileRead, "cannot read file", _file);
      NormalizeIntegerFloats(text);  // 3.0 where an integer belongs (allowed; tinygltf refuses it)
      prepass.json = ParseLoaderMembers(text);
      filtered = true;
    }
    _baseDir = fs::weakly_canonical(fs::absolute(source.path).parent_path(), ec).string();
  } else {
    const std::vector<std::uint8_t>& bytes = *source.bytes;
    binary = bytes.size() >= 4 && std::equal(bytes.begin(), bytes.begin() + 4, "glTF");
    if (binary && options.validate) {
      _validation = ValidateGlb(bytes.size(), [&](std::uint64_t offset, std::size_t n, std::uint8_t* out) {
        if (offset > bytes.size() || n > bytes.size() - offset) return false;
        std::memcpy(out, bytes.data() + offset, n);
        return true;
      }, _file);
    }
    auto parsed = ParseForPrepass(bytes, binary, _file);
    if (!parsed) return parsed.error();
    prepass = std::move(*parsed);
    if (!binary) {
      text.assign(bytes.begin(), bytes.end());
      if (NormalizeIntegerFloats(text)) prepass.json = nlohmann::json::parse(text, nullptr, false);
    }
    if (!source.baseDirectory.empty()) _baseDir = fs::weakly_canonical(source.baseDirectory, ec).string();
  }
  guard.base = _baseDir.empty() ? std::string() : (fs::path(_baseDir) / "").string();
  if (auto bad = CheckUris(prepass.json, _file)) return *bad;
  for (const std::string& w : prepass.warnings) Warn(w, "");
  // The validation pass (hdgltf validate): over the document as written, before anything
  // is rewritten for loading; its findings never stop the load.
  nlohmann::json validated;
  if (options.validate) {
    validated = filtered ? nlohmann::json::parse(text, nullptr, false) : prepass.json;
    // After the GLB container's messages (ValidateGlb, GLB_EXTRA_DATA among them).
    GuardValidation([&] {
      for (Diagnostic& d : ValidateDocument(validated, _file)) _validation.push_back(std::move(d));
    });
  }

  // Draco / meshopt: decoded into plain glTF first (compression.h); tinygltf loads that.
  if (prepass.json.is_object() && UsesGeometryCompression(prepass.json)) {
    if (filtered) prepass.json = nlohmann::json::parse(text, nullptr, false);  // the expander rewrites all of it
    filtered = false;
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
  // After decompression (an EXT_meshopt_compression fallback buffer has no uri and is
  // replaced by the decoded data).
  if (!binary) {
    if (auto ok = SupplyBuffersWithoutUri(prepass, filtered, text); !ok) return ok.error();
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
    // Large `nodes` and `materials` arrays parse in chunks on the other cores (splitLoad.h).
    SplitLoadOptions split;
    split.beforeWholeLoad = [this] { _encodedImages.clear(); };
    ok = LoadAsciiSplit(loader, _model.get(), &err, &warn, text, _baseDir, split);
  } catch (const std::exception& e) {
    ok = false;
    err = e.what();
  }
  // A failure names a JSON pointer: the whole document is needed for it.
  if (!ok && filtered && !prepass.json.is_discarded()) prepass.json = nlohmann::json::parse(text, nullptr, false);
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
  // The data rules read the buffers as loaded (not for compressed assets: their views are
  // rewritten to the decoded data).
  if (options.validate && validated.is_object() && !UsesGeometryCompression(validated)) {
    std::vector<const std::vector<unsigned char>*> buffers;
    for (const auto& b : _model->buffers) buffers.push_back(&b.data);
    GuardValidation([&] { ValidateData(validated, buffers, _file, _validation); });
  }
  if (options.validate && validated.is_object()) {
    std::vector<ImageBytes> images;
    for (const EncodedImage& e : _encodedImages) images.push_back({e.data, e.size});
    GuardValidation([&] { ValidateImages(validated, images, _file, _validation); });
  }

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

  if (auto variants = ReadMaterialVariants(options.materialVariant); !variants) return variants;
  _materialTranslator = CreateMetallicRoughnessTranslator(_file);
  _refineLevelOverride = options.refineLevel > 8 ? 8 : options.refineLevel;
  _nodes.resize(_model->nodes.size());
  // The maps translation fills, sized once (a large scene would rehash them a dozen times).
  std::size_t primitives = 0;
  for (const tinygltf::Node& n : _model->nodes) {
    if (n.mesh >= 0 && std::size_t(n.mesh) < _model->meshes.size()) primitives += _model->meshes[std::size_t(n.mesh)].primitives.size();
  }
  _nodePaths.reserve(_model->nodes.size());
  _meshes.reserve(primitives);
  // Each node adds its name and path, each primitive a path: the interning tables grow once.
  if (_model->nodes.size() > 1024) {
    Token::ReserveInterned(_model->nodes.size());
    PrimPath::ReserveInterned(_model->nodes.size() + primitives);
  }

  // Translate the hierarchy now (cheap: no decoding); prims are inserted by Populate.
  const PrimPath root = PrimPath::AbsoluteRoot().AppendChild("Scene");
  if (_sceneIndex >= 0) {
    const auto& roots = _model->scenes[_sceneIndex].nodes;
    for (std::size_t i = 0; i < roots.size(); ++i) {
      if (roots[i] < 0 || std::size_t(roots[i]) >= _model->nodes.size()) {
        return MakeError(ErrorCode::OutOfBounds, "node " + std::to_string(roots[i]) + " does not exist", _file,
                         "/scenes/" + std::to_string(_sceneIndex) + "/nodes/" + std::to_string(i));
      }
    }
    TranslateHierarchy(roots, root);
  }
  // Errors found while translating primitives (bad accessors) are fatal: report the first.
  for (const auto& d : _diagnostics) {
    if (d.severity == Severity::Error) return MakeError(ErrorCode::InvalidGltf, d.message, d.file, d.jsonPointer);
  }
  _meshOrder.clear();
  _meshOrder.reserve(_meshes.size());
  for (const auto& [path, mesh] : _meshes) _meshOrder.push_back(path);
  PrimPath::Sort(_meshOrder);
  if (auto posed = PoseDeformedMeshes(); !posed) return posed.error();
  GenerateMissingTangents();
  _primitiveCache.clear();
  _primitiveByIndex.clear();  // only needed while translating; the meshes hold what they share
  // Prim ids in path order: deterministic across runs.
  int id = 0;
  for (const PrimPath& path : _meshOrder) _meshes.at(path)->primId = id++;
  _imageCache = options.imageCache;
  if (options.prefetchImages) StartImagePrefetch();
  return {};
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

std::vector<PrimPath> GltfSceneDelegate::VisibleMaterials() const {
  // A hash set (a scene may bind 10^4 materials to 10^6 prims), then path order.
  std::unordered_set<PrimPath> seen;
  std::vector<PrimPath> out;
  const PrimPath* last = nullptr;
  for (const auto& [path, mesh] : _meshes) {
    if (!_nodes[mesh->nodeIndex]->visible || (last && *last == mesh->materialId)) continue;
    last = &mesh->materialId;
    if (seen.insert(mesh->materialId).second) out.push_back(mesh->materialId);
  }
  PrimPath::Sort(out);
  return out;
}

std::set<PrimPath> GltfSceneDelegate::VisibleTextures() const {
  std::set<PrimPath> out;
  for (const PrimPath& material : VisibleMaterials()) {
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
  for (const PrimPath& material : VisibleMaterials()) {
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
  for (const PrimPath& path : _meshOrder) index.InsertRprim(_meshes.at(path)->type, this, path);
}

}  // namespace hdgltf::gltf

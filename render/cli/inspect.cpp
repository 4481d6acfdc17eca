#include "inspect.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include <set>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hdgltf/schema/nodeRegistry.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/tokens.h"
#include "batch.h"
#include "programKeys.h"
#include "recordingDelegate.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct Inspection {
  std::string file;
  std::optional<Error> error;
  std::vector<Diagnostic> diagnostics;
  json info;
};

Inspection Inspect(const std::string& path) {
  Inspection r;
  r.file = path;
  PluginRegistry& reg = PluginRegistry::GetInstance();
  auto type = reg.FindSceneDelegateForExtension(fs::path(path).extension().string());
  if (!type) {
    Error e = type.error();
    e.file = path;
    r.error = e;
    return r;
  }
  auto scene = reg.CreateSceneDelegate(type->typeName);
  if (!scene) {
    r.error = scene.error();
    return r;
  }
  SceneSource src;
  src.path = path;
  if (auto ok = (*scene)->Load(src, {}); !ok) {
    r.error = ok.error();
    r.diagnostics = (*scene)->GetDiagnostics();
    return r;
  }
  RecordingRenderDelegate rd;
  RenderIndex index(rd);
  (*scene)->Populate(index);
  r.diagnostics = (*scene)->GetDiagnostics();
  const auto& t = PrimTypeTokens();
  std::size_t triangles = 0, vertices = 0, subdivided = 0;
  json primitives = {{"mesh", 0}, {"basisCurves", 0}, {"points", 0}};
  std::set<PrimPath> instancers;
  std::size_t instances = 0;
  for (const PrimPath& id : index.GetRprimIds()) {
    const MeshTopology topo = (*scene)->GetMeshTopology(id);
    const auto pts = ValueGetOr((*scene)->Get(id, PrimvarTokens().points), ValueArray<glm::vec3>());
    triangles += topo.Triangulate().size() / 3;
    vertices += pts.size();
    subdivided += topo.scheme != SubdivisionScheme::None;
    const std::string kind = index.GetRprimType(id).GetString();
    primitives[kind] = primitives.value(kind, 0) + 1;
    if (const PrimPath inst = (*scene)->GetInstancerId(id); !inst.IsEmpty()) {
      instancers.insert(inst);
      instances += ComputeInstanceTransforms(**scene, id).size();
    }
  }
  // The asset's declared extensions (read from its JSON: the generic interface has none).
  // Only those two top-level arrays are kept: the rest of the document is lexed, not built.
  json extensionsUsed = json::array(), extensionsRequired = json::array();
  {
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    const std::streamoff size = f ? std::streamoff(f.tellg()) : 0;
    std::string text;
    std::string head(20, '\0');
    f.seekg(0);
    f.read(head.data(), 20);
    if (f.gcount() == 20 && head.compare(0, 4, "glTF") == 0) {
      std::uint32_t length = 0;
      std::memcpy(&length, head.data() + 12, 4);
      if (length < (1u << 28)) {
        text.resize(length);
        f.read(text.data(), length);
      }
    } else if (size > 0 && size < (std::streamoff(1) << 32)) {
      text.resize(std::size_t(size));
      f.clear();
      f.seekg(0);
      f.read(text.data(), size);
    }
    bool keep = true;
    const json j = json::parse(
        text,
        [&](int depth, json::parse_event_t event, json& parsed) {
          if (depth == 1 && event == json::parse_event_t::key) {
            keep = parsed == "extensionsUsed" || parsed == "extensionsRequired";
            return keep;
          }
          return depth < 1 || keep;
        },
        false);
    if (j.is_object()) {
      extensionsUsed = j.value("extensionsUsed", json::array());
      extensionsRequired = j.value("extensionsRequired", json::array());
    }
  }
  // A large scene's teardown is left to the process exit (`info` ends it).
  struct Release {
    std::unique_ptr<SceneDelegate>& scene;
    const RenderIndex& index;
    ~Release() {
      if (index.GetRprimIds().size() > 10000) (void)scene.release();
    }
  } release{*scene, index};
  json textures = json::array();
  for (const PrimPath& id : index.GetBprimIds(t.texture)) {
    textures.push_back({{"id", id.GetString()},
                        {"colorSpace", ValueGetOr((*scene)->Get(id, TextureTokens().colorSpace), Token()).GetString()}});
  }
  json cameras = json::array();
  for (const PrimPath& id : index.GetSprimIds(t.camera)) {
    cameras.push_back({{"id", id.GetString()},
                       {"name", ValueGetOr((*scene)->GetCameraParamValue(id, CameraTokens().sourceName), std::string())},
                       {"index", ValueGetOr((*scene)->GetCameraParamValue(id, CameraTokens().sourceIndex), 0)}});
  }
  json materials = json::array();
  for (const PrimPath& id : index.GetSprimIds(t.material)) {
    const MaterialNetwork net = (*scene)->GetMaterialResource(id);
    materials.push_back({{"id", id.GetString()}, {"nodes", net.nodes.size()},
                         {"valid", NodeRegistry::GetBuiltin().Validate(net).empty()}});
  }
  // Programs the GL delegate would compile: one per distinct feature key.
  const gl::SceneProgramKeys keys = gl::CollectProgramKeys(**scene, index, NodeRegistry::GetBuiltin());
  json programs = json::array();
  for (const auto& [key, entry] : keys.keys) programs.push_back({{"key", entry.first}, {"rprims", entry.second}});
  r.info = {{"file", path},
            {"sceneDelegate", type->typeName.GetString()},
            {"meshes", index.GetRprimIds().size()},
            {"primitives", primitives},
            {"instancers", instancers.size()},
            {"instances", instances},
            {"extensionsUsed", extensionsUsed},
            {"extensionsRequired", extensionsRequired},
            {"subdividedMeshes", subdivided},
            {"triangles", triangles},
            {"vertices", vertices},
            {"materials", materials},
            {"texturesToDecode", textures},
            {"programs", programs},
            {"rprimsWithInvalidMaterials", keys.invalidMaterials},
            {"cameras", cameras},
            {"lights", index.GetSprimIds(t.light).size()},
            {"materialVariants", (*scene)->GetMaterialVariants()}};
  return r;
}

json DiagnosticsJson(const std::vector<Diagnostic>& ds) {
  json out = json::array();
  for (const Diagnostic& d : ds) {
    out.push_back({{"severity", d.severity == Severity::Error ? "error" : d.severity == Severity::Warning ? "warning" : "info"},
                   {"message", d.message},
                   {"pointer", d.jsonPointer}});
  }
  return out;
}

}  // namespace

int RunInfo(const std::string& input, bool asJson) {
  Inspection r = Inspect(input);
  if (r.error) {
    if (asJson) {
      std::cout << json{{"file", input}, {"valid", false}, {"error", r.error->ToString()}}.dump(2) << "\n";
    }
    std::cerr << "hdgltf: " << r.error->ToString() << "\n";
    return 1;
  }
  r.info["diagnostics"] = DiagnosticsJson(r.diagnostics);
  if (asJson) {
    std::cout << r.info.dump(2) << "\n";
    return 0;
  }
  const json& i = r.info;
  std::printf("%s (%s)\n", input.c_str(), i["sceneDelegate"].get<std::string>().c_str());
  std::printf("  meshes %zu (%zu subdivided), %zu triangles, %zu vertices\n", i["meshes"].get<std::size_t>(),
              i["subdividedMeshes"].get<std::size_t>(), i["triangles"].get<std::size_t>(), i["vertices"].get<std::size_t>());
  std::printf("  primitives: mesh %d, basisCurves %d, points %d; instancers %zu (%zu instances)\n",
              i["primitives"]["mesh"].get<int>(), i["primitives"]["basisCurves"].get<int>(), i["primitives"]["points"].get<int>(),
              i["instancers"].get<std::size_t>(), i["instances"].get<std::size_t>());
  std::printf("  materials %zu, textures to decode %zu, cameras %zu, lights %zu\n", i["materials"].size(),
              i["texturesToDecode"].size(), i["cameras"].size(), i["lights"].get<std::size_t>());
  if (!i["materialVariants"].empty()) {
    std::string names;
    for (const auto& v : i["materialVariants"]) names += (names.empty() ? "" : ", ") + v.get<std::string>();
    std::printf("  material variants %zu (--variant NAME): %s\n", i["materialVariants"].size(), names.c_str());
  }
  for (const auto& tex : i["texturesToDecode"]) {
    std::printf("    %s (%s)\n", tex["id"].get<std::string>().c_str(), tex["colorSpace"].get<std::string>().c_str());
  }
  std::printf("  programs (distinct feature keys) %zu\n", i["programs"].size());
  for (const auto& p : i["programs"]) {
    std::printf("    %s  (%d rprims)\n", p["key"].get<std::string>().c_str(), p["rprims"].get<int>());
  }
  for (const Diagnostic& d : r.diagnostics) std::printf("  %s\n", d.ToString().c_str());
  return 0;
}

}  // namespace hdgltf::cli

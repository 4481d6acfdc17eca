// hdgltf bench load: load + translate time and peak memory of scene loading, split into the
// phases the overhead target is about (issue: translation overhead = load time minus file
// read and image decode; peak memory against the decoded payload).
//
// One run, for one asset:
//   read     the asset's bytes from disk (the file and its external buffers/images)
//   load     SceneDelegate::Load (parse, validate, translate: what the plugin adds)
//   decode   every texture bprim the scene needs, decoded in parallel (TBB), as SyncAll does
//   sync     what a render delegate pulls for every rprim (topology, primvars)
// total = load + decode + sync; overhead = total - read - decode (reading the file is part
// of load, so it is subtracted once). Peak memory is the process's high-water mark (VmHWM,
// reset through /proc/self/clear_refs before the run) above the resident size at the start.
// The decoded payload is what the render index receives: distinct vertex arrays, topology
// and decoded pixels.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <cstring>
#include <functional>
#include <map>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "bench.h"
#include "gltfWriter.h"
#include "recordingDelegate.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

long StatusKiB(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(f, line)) {
    if (line.compare(0, n, key) == 0) return std::stol(line.substr(n));
  }
  return -1;
}
void ResetPeak() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";  // resets VmHWM to the current RSS (Linux >= 4.0)
}

std::vector<std::uint8_t> ReadFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary | std::ios::ate);
  std::vector<std::uint8_t> out(f ? std::size_t(f.tellg()) : 0);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size()));
  return out;
}

// GLB -> (JSON, BIN) for building the copies scenes (scenegen::MakeGlb joins them again).
bool SplitGlb(const std::vector<std::uint8_t>& b, json& j, std::vector<std::uint8_t>& bin) {
  if (b.size() < 20) return false;
  std::uint32_t jl = 0;
  std::memcpy(&jl, b.data() + 12, 4);
  if (20 + std::size_t(jl) > b.size()) return false;
  j = json::parse(b.begin() + 20, b.begin() + 20 + jl, nullptr, false);
  if (20 + std::size_t(jl) + 8 <= b.size()) bin.assign(b.begin() + 20 + jl + 8, b.end());
  return j.is_object();
}
// `copies` copies of a GLB's meshes, each with its own accessors and vertex bytes (so the
// translation work scales), all sharing the images (decoded once), placed side by side.
Expected<std::vector<std::uint8_t>> MakeCopies(const std::vector<std::uint8_t>& glb, int copies, const std::string& name) {
  json j;
  std::vector<std::uint8_t> bin;
  if (!SplitGlb(glb, j, bin)) return MakeError(ErrorCode::InvalidGltf, "not a GLB", name);
  const json meshes0 = j["meshes"], accessors0 = j["accessors"], views0 = j["bufferViews"];
  std::set<int> meshViews;  // bufferViews used by mesh accessors (not images)
  for (const auto& m : meshes0) {
    for (const auto& p : m["primitives"]) {
      std::vector<int> acc;
      for (auto it = p["attributes"].begin(); it != p["attributes"].end(); ++it) acc.push_back(it.value());
      if (p.contains("indices")) acc.push_back(p["indices"]);
      for (int a : acc) {
        if (accessors0[a].contains("bufferView")) meshViews.insert(accessors0[a]["bufferView"].get<int>());
      }
    }
  }
  const json roots = j["scenes"][j.value("scene", 0)]["nodes"];
  const json nodes0 = j["nodes"];
  for (int c = 1; c < copies; ++c) {
    std::map<int, int> viewMap, accMap, meshMap;
    for (int v : meshViews) {
      json nv = views0[v];
      while (bin.size() % 4) bin.push_back(0);
      const std::size_t at = bin.size();
      const std::size_t off = nv.value("byteOffset", 0), len = nv["byteLength"];
      bin.insert(bin.end(), bin.begin() + std::ptrdiff_t(off), bin.begin() + std::ptrdiff_t(off + len));
      nv["byteOffset"] = at;
      j["bufferViews"].push_back(nv);
      viewMap[v] = int(j["bufferViews"].size()) - 1;
    }
    for (std::size_t m = 0; m < meshes0.size(); ++m) {
      json nm = meshes0[m];
      for (auto& p : nm["primitives"]) {
        auto remap = [&](int a) {
          if (!accMap.count(a)) {
            json na = accessors0[a];
            if (na.contains("bufferView")) na["bufferView"] = viewMap[na["bufferView"].get<int>()];
            j["accessors"].push_back(na);
            accMap[a] = int(j["accessors"].size()) - 1;
          }
          return accMap[a];
        };
        for (auto it = p["attributes"].begin(); it != p["attributes"].end(); ++it) it.value() = remap(it.value());
        if (p.contains("indices")) p["indices"] = remap(p["indices"]);
      }
      j["meshes"].push_back(nm);
      meshMap[int(m)] = int(j["meshes"].size()) - 1;
    }
    // The scene's hierarchy again, over the copied meshes, under an offset root.
    std::function<int(int)> clone = [&](int n) {
      json nn = nodes0[n];
      if (nn.contains("mesh")) nn["mesh"] = meshMap[nn["mesh"].get<int>()];
      nn.erase("camera");
      nn.erase("extensions");
      json kids = json::array();
      for (int k : nodes0[n].value("children", json::array())) kids.push_back(clone(k));
      if (!kids.empty()) nn["children"] = kids;
      if (nn.contains("name")) nn["name"] = nn["name"].get<std::string>() + "_copy" + std::to_string(c);
      j["nodes"].push_back(nn);
      return int(j["nodes"].size()) - 1;
    };
    json kids = json::array();
    for (int r : roots) kids.push_back(clone(r));
    j["nodes"].push_back({{"name", "copy" + std::to_string(c)}, {"translation", {2.5 * c, 0.0, 0.0}}, {"children", kids}});
    j["scenes"][j.value("scene", 0)]["nodes"].push_back(int(j["nodes"].size()) - 1);
  }
  j["buffers"][0]["byteLength"] = bin.size();
  return scenegen::MakeGlb(j.dump(), std::move(bin));
}

struct Sample {
  double readMs = 0, loadMs = 0, decodeMs = 0, syncMs = 0;
  double peakMiB = 0, vertexMiB = 0, imageMiB = 0;
  std::size_t triangles = 0, images = 0;
  double Total() const { return loadMs + decodeMs + syncMs; }
  double Overhead() const { return Total() - readMs - decodeMs; }
};

// Files the asset reads: itself and, for .gltf, its external buffers and images.
double TimeRead(const fs::path& path) {
  const auto t0 = Clock::now();
  std::vector<std::uint8_t> main = ReadFile(path);
  std::size_t total = main.size();
  if (path.extension() == ".gltf") {
    const json j = json::parse(main.begin(), main.end(), nullptr, false);
    for (const char* key : {"buffers", "images"}) {
      if (!j.is_object() || !j.contains(key)) continue;
      for (const auto& e : j[key]) {
        if (e.contains("uri") && e["uri"].is_string() && e["uri"].get<std::string>().rfind("data:", 0) != 0) {
          total += ReadFile(path.parent_path() / e["uri"].get<std::string>()).size();
        }
      }
    }
  }
  const auto t1 = Clock::now();
  return total ? Ms(t0, t1) : 0.0;
}

Expected<Sample> MeasureOnce(const fs::path& path) {
  Sample s;
  s.readMs = TimeRead(path);
  PluginRegistry& reg = PluginRegistry::GetInstance();
  auto type = reg.FindSceneDelegateForExtension(path.extension().string().substr(1));
  if (!type) return type.error();
  {
    // Warm-up outside the measurement: the plugin and the libraries it loads (OpenImageIO,
    // its PNG/JPEG readers, TBB) are resident code, not memory the loader uses.
    scenegen::GltfWriter w = scenegen::BuildTexturedQuadScene();
    auto warm = reg.CreateSceneDelegate(type->typeName);
    if (!warm) return warm.error();
    SceneSource src;
    src.path = "warmup.glb";
    src.bytes = std::make_shared<std::vector<std::uint8_t>>(w.ToGlb());
    if (auto ok = (*warm)->Load(src, {}); ok) {
      RecordingRenderDelegate rd;
      RenderIndex index(rd);
      (*warm)->Populate(index);
      const auto ids = index.GetBprimIds(PrimTypeTokens().texture);
      tbb::parallel_for(std::size_t(0), ids.size(), [&](std::size_t i) { (void)(*warm)->Get(ids[i], TextureTokens().image); });
    }
  }
  ResetPeak();
  const long base = StatusKiB("VmRSS:");
  std::vector<std::shared_ptr<const ImageData>> images;
  {
    auto scene = reg.CreateSceneDelegate(type->typeName);
    if (!scene) return scene.error();
    SceneSource src;
    src.path = path.string();
    const auto t0 = Clock::now();
    if (auto ok = (*scene)->Load(src, {}); !ok) return ok.error();  // no prefetch: phases one after the other
    const auto t1 = Clock::now();
    RecordingRenderDelegate rd;
    RenderIndex index(rd);
    (*scene)->Populate(index);
    const std::vector<PrimPath> textures = index.GetBprimIds(PrimTypeTokens().texture);
    images.resize(textures.size());
    tbb::parallel_for(std::size_t(0), textures.size(), [&](std::size_t i) {
      images[i] = ValueGetOr((*scene)->Get(textures[i], TextureTokens().image), std::shared_ptr<const ImageData>());
    });
    const auto t2 = Clock::now();
    // What a render delegate pulls per rprim; distinct arrays are counted once.
    std::set<const void*> seen;
    std::uint64_t vertexBytes = 0;
    for (const PrimPath& id : index.GetRprimIds()) {
      MeshTopology t = (*scene)->GetMeshTopology(id);
      s.triangles += t.faceVertexCounts.size();
      vertexBytes += (t.faceVertexIndices.size() + t.faceVertexCounts.size()) * sizeof(int);
      for (const auto& d : (*scene)->GetPrimvarDescriptors(id, Interpolation::Vertex)) {
        const Value v = (*scene)->Get(id, d.name);
        std::visit([&](const auto& a) {
          using T = std::decay_t<decltype(a)>;
          if constexpr (std::is_same_v<T, ValueArray<glm::vec2>> || std::is_same_v<T, ValueArray<glm::vec3>> ||
                        std::is_same_v<T, ValueArray<glm::vec4>>) {
            if (seen.insert(a.data()).second) vertexBytes += a.size() * sizeof(a[0]);
          }
        }, v);
      }
    }
    const auto t3 = Clock::now();
    s.loadMs = Ms(t0, t1);
    s.decodeMs = Ms(t1, t2);
    s.syncMs = Ms(t2, t3);
    s.peakMiB = double(StatusKiB("VmHWM:") - base) / 1024.0;
    s.vertexMiB = double(vertexBytes) / 1048576.0;
    for (const auto& img : images) {
      if (img) s.imageMiB += double(img->pixels.size()) / 1048576.0;
    }
    s.images = std::size_t(std::count_if(images.begin(), images.end(), [](const auto& p) { return bool(p); }));
  }
  return s;
}

json ToJson(const Sample& s) {
  return {{"read", s.readMs}, {"load", s.loadMs}, {"decode", s.decodeMs}, {"sync", s.syncMs}, {"peak", s.peakMiB},
          {"vertex", s.vertexMiB}, {"image", s.imageMiB}, {"triangles", s.triangles}, {"images", s.images}};
}
Sample FromJson(const json& j) {
  Sample s;
  s.readMs = j["read"];
  s.loadMs = j["load"];
  s.decodeMs = j["decode"];
  s.syncMs = j["sync"];
  s.peakMiB = j["peak"];
  s.vertexMiB = j["vertex"];
  s.imageMiB = j["image"];
  s.triangles = j["triangles"];
  s.images = j["images"];
  return s;
}

// Each run in a fresh process (`hdgltf bench load-one`), so the resident size and the
// allocator start clean and the peak is the run's own.
Expected<Sample> MeasureInChild(const fs::path& path) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);  // popen runs a shell: resolve first
  const std::string cmd = "'" + self.string() + "' bench load-one --input '" + path.string() + "'";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return MakeError(ErrorCode::Unsupported, "cannot start " + cmd);
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int rc = ::pclose(p);
  const json j = json::parse(out, nullptr, false);
  if (rc != 0 || !j.is_object()) return MakeError(ErrorCode::Unsupported, "measurement failed: " + out.substr(0, 200), path.string());
  return FromJson(j);
}

Expected<Sample> MeasureMedian(const fs::path& path, int repeats) {
  std::vector<Sample> runs;
  for (int r = 0; r < repeats; ++r) {
    auto s = MeasureInChild(path);
    if (!s) return s.error();
    runs.push_back(*s);
  }
  auto median = [&](auto get) {
    std::vector<double> v;
    for (const Sample& s : runs) v.push_back(get(s));
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  Sample m = runs.front();
  m.readMs = median([](const Sample& s) { return s.readMs; });
  m.loadMs = median([](const Sample& s) { return s.loadMs; });
  m.decodeMs = median([](const Sample& s) { return s.decodeMs; });
  m.syncMs = median([](const Sample& s) { return s.syncMs; });
  m.peakMiB = median([](const Sample& s) { return s.peakMiB; });
  return m;
}

std::string Row(const std::string& name, const Sample& s) {
  const double payload = s.vertexMiB + s.imageMiB;
  char buf[512];
  std::snprintf(buf, sizeof buf, "| %s | %zu | %zu | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | **%.1f %%** | %.1f | %.1f | %.1f | **%.2f** |\n",
                name.c_str(), s.triangles, s.images, s.readMs, s.loadMs, s.decodeMs, s.syncMs, s.Total(), s.Overhead(),
                100.0 * s.Overhead() / std::max(1e-9, s.Total()), s.vertexMiB, s.imageMiB, s.peakMiB, s.peakMiB / std::max(1e-9, payload));
  return buf;
}

}  // namespace

int RunLoadBench(const BenchOptions& o) {
  if (o.what == "load-one") {
    auto s = MeasureOnce(o.input);
    if (!s) {
      std::fprintf(stderr, "hdgltf: bench load-one: %s\n", s.error().ToString().c_str());
      return 1;
    }
    std::printf("%s\n", ToJson(*s).dump().c_str());
    return 0;
  }
  std::vector<std::pair<std::string, fs::path>> scenes;
  const fs::path tmp = fs::temp_directory_path() / ("hdgltf_loadbench_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  if (!o.input.empty()) scenes.push_back({fs::path(o.input).filename().string(), o.input});
  {
    const fs::path large = tmp / "large.glb";
    if (!scenegen::BuildLargeScene().Write(large.string())) {
      std::fprintf(stderr, "hdgltf: bench load: cannot write %s\n", large.c_str());
      return 1;
    }
    scenes.push_back({"generated large scene (500 meshes, 100 materials, 50 textures)", large});
  }
  std::ostringstream t;
  const char* header =
      "| scene | triangles | images decoded | read ms | load ms | decode ms | sync ms | total ms | overhead ms | overhead / total | vertex MiB | image MiB | peak MiB | peak / payload |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  t << header;
  int status = 0;
  for (const auto& [name, path] : scenes) {
    auto s = MeasureMedian(path, o.repeats);
    if (!s) {
      std::fprintf(stderr, "hdgltf: bench load: %s\n", s.error().ToString().c_str());
      return 1;
    }
    t << Row(name, *s);
    std::fprintf(stderr, "%s", Row(name, *s).c_str());
  }
  // Scaling: 1..64 copies of the first scene's meshes (own vertex data, shared images).
  if (!o.input.empty()) {
    t << "\nScaling over copies of " << fs::path(o.input).filename().string() << " (each copy has its own vertex data; images are shared and decoded once):\n\n" << header;
    const std::vector<std::uint8_t> glb = ReadFile(o.input);
    for (int copies : {1, 2, 4, 8, 16, 32, 64}) {
      auto bytes = MakeCopies(glb, copies, o.input);
      if (!bytes) {
        std::fprintf(stderr, "hdgltf: bench load: %s\n", bytes.error().ToString().c_str());
        status = 1;
        break;
      }
      const fs::path p = tmp / ("copies" + std::to_string(copies) + ".glb");
      std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes->data()), std::streamsize(bytes->size()));
      auto s = MeasureMedian(p, o.repeats);
      fs::remove(p);
      if (!s) {
        std::fprintf(stderr, "hdgltf: bench load: %s\n", s.error().ToString().c_str());
        status = 1;
        break;
      }
      t << Row(std::to_string(copies) + " copies", *s);
      std::fprintf(stderr, "%s", Row(std::to_string(copies) + " copies", *s).c_str());
    }
  }
  fs::remove_all(tmp);
  std::printf("%s", t.str().c_str());
  if (!o.table.empty()) std::ofstream(o.table) << t.str();
  return status;
}

}  // namespace hdgltf::cli

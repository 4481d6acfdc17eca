#include "manifest.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "digest.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

enum class Type { Int, Number, Bool, String, Path, Vec3, Aovs, IntOrString };

struct KeySpec {
  const char* name;
  Type type;
  double lo = 0, hi = 0;   // range of numbers (lo < hi)
  bool convert = false;    // also a convert job's key
};

// The options of `hdgltf render`, by their long names (main.cpp), and their ranges.
const std::vector<KeySpec>& Keys() {
  static const std::vector<KeySpec> keys = {
      {"input", Type::Path, 0, 0, true},
      {"output", Type::Path, 0, 0, true},
      {"width", Type::Int, 1, 16384},
      {"height", Type::Int, 1, 16384},
      {"camera", Type::IntOrString},
      {"orbit", Type::Vec3},
      {"target", Type::Vec3},
      {"yfov", Type::Number, 1, 179},
      {"aov", Type::Aovs},
      {"msaa", Type::Int, 1, 16},
      {"msaa-pixel-shading", Type::Bool},
      {"scene", Type::IntOrString},
      {"time", Type::Number, 0, 1e9},
      {"variant", Type::String},
      {"refine-level", Type::Int, 0, 8},
      {"display", Type::String},
      {"view", Type::String},
      {"ocio-config", Type::Path},
      {"working-space", Type::String},
      {"env", Type::Path},
      {"env-intensity", Type::Number, 0, 1e6},
      {"env-rotation", Type::Number, -3600, 3600},
      {"env-cube-size", Type::Int, 16, 2048},
      {"env-samples", Type::Int, 1, 65536},
      {"env-specular-samples", Type::Int, 0, 1024},
      {"lut-size", Type::Int, 8, 1024},
      {"reference", Type::Int, 1, 1 << 20},
      {"reference-noise", Type::Number, 1e-6, 1.0},
      {"ibl-multiscatter", Type::Bool},
      {"all-texture-levels", Type::Bool},
      {"no-depth-prepass", Type::Bool},
  };
  return keys;
}

const KeySpec* FindKey(const std::string& name) {
  for (const KeySpec& k : Keys()) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

std::string KnownKeys() {
  std::string s;
  for (const KeySpec& k : Keys()) s += (s.empty() ? "" : ", ") + std::string(k.name);
  return s;
}

std::string TypeName(Type t) {
  switch (t) {
    case Type::Int: return "an integer";
    case Type::Number: return "a number";
    case Type::Bool: return "true or false";
    case Type::String: return "a string";
    case Type::Path: return "a path (string)";
    case Type::Vec3: return "three numbers ([a, b, c] or \"a,b,c\")";
    case Type::Aovs: return "AOV names (\"color,depth\" or [\"color\", \"depth\"])";
    case Type::IntOrString: return "an index or a name";
  }
  return "";
}

std::string FormatNumber(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// Checks `v` against `k`; returns "" or why not.
std::string CheckValue(const KeySpec& k, const json& v) {
  auto range = [&](double x) -> std::string {
    if (k.lo < k.hi && (x < k.lo || x > k.hi)) return "must be in " + FormatNumber(k.lo) + ".." + FormatNumber(k.hi);
    return {};
  };
  switch (k.type) {
    case Type::Int:
      if (!v.is_number_integer()) return "must be " + TypeName(k.type);
      if (std::string why = range(v.get<double>()); !why.empty()) return why;
      if (std::string(k.name) == "env-cube-size") {
        const long long s = v.get<long long>();
        if ((s & (s - 1)) != 0) return "must be a power of two (16..2048)";
      }
      return {};
    case Type::Number:
      if (!v.is_number()) return "must be " + TypeName(k.type);
      if (!std::isfinite(v.get<double>())) return "must be finite";
      return range(v.get<double>());
    case Type::Bool: return v.is_boolean() ? std::string() : "must be " + TypeName(k.type);
    case Type::String: return v.is_string() ? std::string() : "must be " + TypeName(k.type);
    case Type::Path:
      if (!v.is_string() || v.get<std::string>().empty()) return "must be " + TypeName(k.type);
      return {};
    case Type::Vec3: {
      if (v.is_array() && v.size() == 3 && std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); })) return {};
      double a, b, c;
      if (v.is_string() && std::sscanf(v.get<std::string>().c_str(), "%lf,%lf,%lf", &a, &b, &c) == 3) return {};
      return "must be " + TypeName(k.type);
    }
    case Type::Aovs: {
      std::vector<std::string> names;
      if (v.is_string()) {
        std::stringstream ss(v.get<std::string>());
        for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
      } else if (v.is_array() && std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_string(); })) {
        for (const json& x : v) names.push_back(x.get<std::string>());
      } else {
        return "must be " + TypeName(k.type);
      }
      if (names.empty()) return "names no AOV";
      for (const std::string& n : names) {
        if (n != "color" && n != "depth" && n != "normal" && n != "primId") return "unknown AOV '" + n + "' (color, depth, normal, primId)";
      }
      return {};
    }
    case Type::IntOrString:
      if (v.is_string() || (v.is_number_integer() && v.get<long long>() >= 0)) return {};
      return "must be " + TypeName(k.type);
  }
  return {};
}

glm::dvec3 Vec3Of(const json& v) {
  if (v.is_array()) return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  glm::dvec3 out(0.0);
  std::sscanf(v.get<std::string>().c_str(), "%lf,%lf,%lf", &out.x, &out.y, &out.z);
  return out;
}

std::string StringOf(const json& v) { return v.is_string() ? v.get<std::string>() : std::to_string(v.get<long long>()); }

// The effective options applied to a render job (every value already checked).
void ApplyRender(const json& o, BatchJob& job) {
  RenderOptions& r = job.render.options;
  for (const auto& [key, v] : o.items()) {
    if (key == "width") r.width = v.get<int>();
    else if (key == "height") r.height = v.get<int>();
    else if (key == "camera") r.camera = StringOf(v);
    else if (key == "orbit") r.orbit = Vec3Of(v);
    else if (key == "target") r.target = Vec3Of(v);
    else if (key == "yfov") r.yfovDegrees = v.get<double>();
    else if (key == "aov") {
      r.aovs.clear();
      if (v.is_string()) {
        std::stringstream ss(v.get<std::string>());
        for (std::string n; std::getline(ss, n, ',');) r.aovs.push_back(n);
      } else {
        for (const json& x : v) r.aovs.push_back(x.get<std::string>());
      }
    } else if (key == "msaa") r.msaa = v.get<int>();
    else if (key == "msaa-pixel-shading") r.sampleShading = !v.get<bool>();
    else if (key == "scene") {
      if (v.is_string()) job.render.load.sceneName = v.get<std::string>();
      else job.render.load.sceneIndex = v.get<int>();
    } else if (key == "time") job.render.load.time = v.get<double>();
    else if (key == "variant") job.render.load.materialVariant = v.get<std::string>();
    else if (key == "refine-level") r.refineLevel = v.get<int>();
    else if (key == "display") r.display = v.get<std::string>();
    else if (key == "view") r.view = v.get<std::string>();
    else if (key == "ocio-config") r.ocioConfig = v.get<std::string>();
    else if (key == "working-space") r.workingSpace = v.get<std::string>();
    else if (key == "env") r.environmentMap = v.get<std::string>();
    else if (key == "env-intensity") r.environmentIntensity = v.get<float>();
    else if (key == "env-rotation") r.environmentRotation = v.get<float>();
    else if (key == "env-cube-size") r.environmentCubeSize = v.get<int>();
    else if (key == "env-samples") r.environmentSamples = v.get<int>();
    else if (key == "env-specular-samples") r.environmentSpecularSamples = v.get<int>();
    else if (key == "lut-size") r.brdfLutSize = v.get<int>();
    else if (key == "reference") r.referenceSamples = v.get<int>();
    else if (key == "reference-noise") r.referenceNoiseTarget = v.get<float>();
    else if (key == "ibl-multiscatter") r.iblMultiScatter = v.get<bool>();
    else if (key == "all-texture-levels") r.allTextureLevels = v.get<bool>();
    else if (key == "no-depth-prepass") r.noDepthPrepass = v.get<bool>();
  }
}

std::string Resolve(const std::string& path, const std::string& baseDir) {
  const fs::path p(path);
  if (p.is_absolute() || baseDir.empty()) return p.lexically_normal().string();
  return (fs::path(baseDir) / p).lexically_normal().string();
}

}  // namespace

Manifest ParseManifest(const std::string& text, const std::string& name, const std::string& baseDir) {
  std::vector<std::string> errors;
  std::vector<BatchJob> jobs;
  json defaults = json::object();
  std::map<std::string, int> outputs;  // resolved output -> line
  std::istringstream in(text);
  std::string lineText;
  int line = 0;
  bool seenJob = false;
  auto fail = [&](int l, const std::string& key, const std::string& why) {
    errors.push_back(name + ":" + std::to_string(l) + ": " + (key.empty() ? std::string() : "key '" + key + "': ") + why);
  };
  while (std::getline(in, lineText)) {
    ++line;
    const auto first = lineText.find_first_not_of(" \t\r");
    if (first == std::string::npos || lineText[first] == '#') continue;
    json obj;
    try {
      obj = json::parse(lineText);
    } catch (const json::exception& e) {
      fail(line, "", std::string("not JSON: ") + e.what());
      continue;
    }
    if (!obj.is_object()) {
      fail(line, "", "a job must be a JSON object");
      continue;
    }
    if (obj.contains("defaults")) {
      if (seenJob || obj.size() != 1 || !obj["defaults"].is_object()) {
        fail(line, "defaults", seenJob ? "the defaults header must come before the first job"
                                       : "the header is {\"defaults\": {...}} and nothing else");
        continue;
      }
      for (const auto& [key, v] : obj["defaults"].items()) {
        const KeySpec* k = FindKey(key);
        if (!k) fail(line, key, "unknown key (known: " + KnownKeys() + ")");
        else if (key == "input" || key == "output") fail(line, key, "belongs to each job, not to the defaults");
        else if (std::string why = CheckValue(*k, v); !why.empty()) fail(line, key, why);
        else defaults[key] = v;
      }
      continue;
    }
    seenJob = true;
    BatchJob job;
    job.index = jobs.size();
    job.line = line;
    bool ok = true;
    for (const auto& [key, v] : obj.items()) {
      const KeySpec* k = FindKey(key);
      if (!k) {
        fail(line, key, "unknown key (known: " + KnownKeys() + ")");
        ok = false;
      } else if (std::string why = CheckValue(*k, v); !why.empty()) {
        fail(line, key, why);
        ok = false;
      }
    }
    if (!obj.contains("input")) fail(line, "input", "missing"), ok = false;
    if (!obj.contains("output")) fail(line, "output", "missing"), ok = false;
    if (!ok) continue;
    const std::string ext = fs::path(obj["output"].get<std::string>()).extension().string();
    if (ext == ".png" || ext == ".exr") job.kind = BatchJob::Kind::Render;
    else if (ext == ".usda" || ext == ".mtlx" || ext == ".json") job.kind = BatchJob::Kind::Convert;
    else {
      fail(line, "output", "must end in .png or .exr (render) or .usda, .mtlx or .json (convert)");
      continue;
    }
    // Effective options: the defaults a job's kind takes, then the job's own keys.
    json options = json::object();
    for (const auto& [key, v] : defaults.items()) {
      if (job.kind == BatchJob::Kind::Render || FindKey(key)->convert) options[key] = v;
    }
    for (const auto& [key, v] : obj.items()) {
      if (job.kind == BatchJob::Kind::Convert && !FindKey(key)->convert) {
        fail(line, key, "not an option of a convert job (" + ext + ")");
        ok = false;
      }
      options[key] = v;
    }
    if (!ok) continue;
    if (options.contains("target") && !options.contains("orbit")) fail(line, "target", "needs 'orbit'"), ok = false;
    if (options.contains("orbit") && options.contains("camera")) fail(line, "orbit", "'camera' and 'orbit' exclude each other"), ok = false;
    if (options.contains("orbit") && !(Vec3Of(options["orbit"]).z > 0.0)) fail(line, "orbit", "the radius must be > 0"), ok = false;
    if (options.contains("reference-noise") && !options.contains("reference")) fail(line, "reference-noise", "needs 'reference'"), ok = false;
    if (!ok) continue;
    for (const char* key : {"input", "output", "env", "ocio-config"}) {
      if (options.contains(key)) options[key] = Resolve(options[key].get<std::string>(), baseDir);
    }
    job.input = options["input"].get<std::string>();
    job.output = options["output"].get<std::string>();
    if (auto [it, inserted] = outputs.emplace(job.output, line); !inserted) {
      fail(line, "output", "the same output as line " + std::to_string(it->second) + " (" + job.output + ")");
      continue;
    }
    if (job.kind == BatchJob::Kind::Render) {
      job.render.source.path = job.input;
      job.render.inputLabel = job.input;
      job.render.output = job.output;
      ApplyRender(options, job);
    }
    job.options = std::move(options);
    jobs.push_back(std::move(job));
  }
  Manifest m;
  if (errors.empty()) m.jobs = std::move(jobs);
  m.errors = std::move(errors);
  return m;
}

Manifest ReadManifest(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {{}, {path + ": cannot read the manifest"}};
  std::ostringstream text;
  text << f.rdbuf();
  return ParseManifest(text.str(), path, fs::path(path).parent_path().string());
}

const char* HdgltfVersion() { return HDGLTF_VERSION_STRING; }

std::string JobOptionsHash(const BatchJob& job) {
  json identity;
  identity["hdgltf"] = HdgltfVersion();
  identity["options"] = job.options;
  struct stat st {};
  if (::stat(job.input.c_str(), &st) == 0) {
    identity["inputSize"] = static_cast<long long>(st.st_size);
    identity["inputModified"] = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  }
  return Sha256Hex(identity.dump());
}

}  // namespace hdgltf::cli

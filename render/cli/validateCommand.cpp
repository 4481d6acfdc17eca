// `hdgltf validate`: the scene delegate's validation pass (codes of the official
// glTF-Validator's vocabulary), then its load, for every input. A file is valid when no
// message is more severe than --max-severity (default: warnings pass) after --ignore.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "hdgltf/schema/pluginRegistry.h"
#include "batch.h"
#include "inspect.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The official report's severities: 0 error, 1 warning, 2 information, 3 hint.
int SeverityNumber(Severity s) {
  switch (s) {
    case Severity::Error: return 0;
    case Severity::Warning: return 1;
    case Severity::Info: return 2;
    case Severity::Hint: return 3;
  }
  return 2;
}

// A load error as a validation message, when the validation pass found no error itself.
Diagnostic FromLoadError(const Error& e) {
  Diagnostic d;
  d.file = e.file;
  d.jsonPointer = e.jsonPointer;
  d.message = e.message;
  d.severity = Severity::Error;
  switch (e.code) {
    case ErrorCode::FileNotFound:
    case ErrorCode::FileRead: d.code = "IO_ERROR"; break;
    case ErrorCode::InvalidJson: d.code = "INVALID_JSON"; break;
    case ErrorCode::UnsupportedExtension:
      // Valid glTF that this loader cannot render (docs/gltf.md): information, as the
      // official validator reports extensions it does not know.
      d.code = "UNSUPPORTED_EXTENSION";
      d.severity = Severity::Info;
      break;
    default:
      d.code = e.message.rfind("not valid JSON", 0) == 0 ? "INVALID_JSON" : "HDGLTF_LOAD_ERROR";
  }
  return d;
}

struct FileReport {
  std::string file;
  std::vector<Diagnostic> messages;
  bool valid = true;
};

FileReport ValidateFile(const std::string& path, const ValidateOptions& o, int maxSeverity) {
  FileReport r;
  r.file = path;
  PluginRegistry& reg = PluginRegistry::GetInstance();
  std::optional<Error> loadError;
  auto type = reg.FindSceneDelegateForExtension(fs::path(path).extension().string());
  if (!type) {
    loadError = type.error();
    loadError->file = path;
  } else if (auto scene = reg.CreateSceneDelegate(type->typeName); !scene) {
    loadError = scene.error();
  } else {
    SceneSource src;
    src.path = path;
    SceneLoadOptions load;
    load.validate = true;
    if (auto ok = (*scene)->Load(src, load); !ok) loadError = ok.error();
    r.messages = (*scene)->GetValidationMessages();
  }
  const bool validatorFoundErrors =
      std::any_of(r.messages.begin(), r.messages.end(), [](const Diagnostic& d) { return d.severity == Severity::Error; });
  if (loadError && (!validatorFoundErrors || loadError->code == ErrorCode::UnsupportedExtension)) r.messages.push_back(FromLoadError(*loadError));
  r.messages.erase(std::remove_if(r.messages.begin(), r.messages.end(),
                                  [&](const Diagnostic& d) { return std::find(o.ignore.begin(), o.ignore.end(), d.code) != o.ignore.end(); }),
                   r.messages.end());
  for (const Diagnostic& d : r.messages) r.valid &= SeverityNumber(d.severity) >= maxSeverity;
  return r;
}

json OfficialReport(const FileReport& r) {
  json messages = json::array();
  int counts[4] = {0, 0, 0, 0};
  for (const Diagnostic& d : r.messages) {
    const int s = SeverityNumber(d.severity);
    ++counts[s];
    messages.push_back({{"code", d.code}, {"message", d.message}, {"severity", s}, {"pointer", d.jsonPointer}});
  }
  const std::string ext = fs::path(r.file).extension().string();
  return {{"uri", r.file},
          {"mimeType", ext == ".glb" ? "model/gltf-binary" : "model/gltf+json"},
          {"validatorVersion", "hdgltf 0.1.0"},
          {"valid", r.valid},
          {"issues", {{"numErrors", counts[0]}, {"numWarnings", counts[1]}, {"numInfos", counts[2]}, {"numHints", counts[3]},
                      {"messages", messages}, {"truncated", false}}}};
}

}  // namespace

int RunValidate(const std::vector<std::string>& inputs, const ValidateOptions& o) {
  static const char* kLevels[] = {"error", "warning", "info", "hint"};
  int maxSeverity = -1;
  for (int i = 0; i < 4; ++i) {
    if (o.maxSeverity == kLevels[i]) maxSeverity = i;
  }
  if (maxSeverity < 0) {
    std::cerr << "hdgltf: --max-severity must be error, warning, info or hint\n";
    return 2;
  }
  std::vector<std::string> missing;
  const std::vector<std::string> files = ExpandInputs(inputs, missing);
  std::vector<FileReport> results(files.size());
  RunBatch(files, o.jobs, o.json, [&](std::size_t k) {
    results[k] = ValidateFile(files[k], o, maxSeverity);
    return results[k].valid ? std::string() : files[k] + ": invalid";
  });
  for (const std::string& m : missing) {
    FileReport r;
    r.file = m;
    r.valid = false;
    r.messages.push_back({Severity::Error, "no such file", m, "", "IO_ERROR"});
    results.push_back(r);
  }
  std::size_t invalid = 0;
  for (const FileReport& r : results) invalid += !r.valid;
  if (o.json) {
    if (results.size() == 1) {
      std::cout << OfficialReport(results[0]).dump(2) << "\n";
    } else {
      json all = json::array();
      for (const FileReport& r : results) all.push_back(OfficialReport(r));
      std::cout << json{{"files", results.size()}, {"invalid", invalid}, {"results", all}}.dump(2) << "\n";
    }
  } else {
    std::printf("%zu files, %zu valid, %zu invalid\n", results.size(), results.size() - invalid, invalid);
    for (const FileReport& r : results) {
      for (const Diagnostic& d : r.messages) {
        if (r.valid && d.severity == Severity::Error) continue;
        if (SeverityNumber(d.severity) >= maxSeverity && SeverityNumber(d.severity) > 0) continue;
        std::printf("  %s: %s%s%s: %s\n", r.file.c_str(), d.jsonPointer.c_str(), d.jsonPointer.empty() ? "" : ": ", d.code.c_str(),
                    d.message.c_str());
      }
    }
  }
  return invalid ? 1 : 0;
}

}  // namespace hdgltf::cli

#pragma once
// `hdgltf info` and `hdgltf validate`: read scenes through their scene delegate plugin
// without rendering (validate: docs/gltf.md#validation). Exit codes: 0 valid, 1 invalid (or unreadable), 2 usage error.
#include <string>
#include <vector>

namespace hdgltf::cli {

/// What the scene holds and what rendering it would need (prims, materials, the textures
/// that would be decoded, cameras, lights, warnings). Text or JSON on stdout.
int RunInfo(const std::string& input, bool json);

struct ValidateOptions {
  bool json = false;          ///< reports shaped like the official glTF-Validator's on stdout
  int jobs = 1;
  std::string maxSeverity = "warning";  ///< the most severe level a valid file may have
  std::vector<std::string> ignore;      ///< codes dropped from the reports
};

/// Validates files and directories (searched recursively for .gltf/.glb) with `jobs`
/// threads: the scene delegate's validation pass, then its load. One bad file never stops
/// the batch; a summary of failures at the end (validateCommand.cpp).
int RunValidate(const std::vector<std::string>& inputs, const ValidateOptions& options);

}  // namespace hdgltf::cli

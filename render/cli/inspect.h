#pragma once
// `hdgltf info` and `hdgltf validate`: read scenes through their scene delegate plugin
// without rendering. Exit codes: 0 valid, 1 invalid (or unreadable), 2 usage error.
#include <string>
#include <vector>

namespace hdgltf::cli {

/// What the scene holds and what rendering it would need (prims, materials, the textures
/// that would be decoded, cameras, lights, warnings). Text or JSON on stdout.
int RunInfo(const std::string& input, bool json);

/// Validates files and directories (searched recursively for .gltf/.glb) with `jobs`
/// threads; one bad file never stops the batch; a summary of failures at the end.
int RunValidate(const std::vector<std::string>& inputs, bool json, int jobs);

}  // namespace hdgltf::cli

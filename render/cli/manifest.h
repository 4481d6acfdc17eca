#pragma once
// The `hdgltf batch` manifest (docs/batch.md): JSON Lines, one job per line, each an object
// with "input", "output" and the options of `hdgltf render` under their command-line names
// ("width", "env", "env-rotation", "msaa-pixel-shading", ...). The output's extension picks
// the job: .png/.exr render, .usda/.mtlx/.json convert. An optional first line
// {"defaults": {...}} gives options every job starts from. Blank lines and lines starting
// with '#' are skipped. Relative paths are relative to the manifest's directory.
//   auto jobs = cli::ReadManifest("renders.jsonl");   // errors: "FILE:LINE: key 'k': why"
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hdgltf/schema/result.h"
#include "renderJob.h"

namespace hdgltf::cli {

struct BatchJob {
  enum class Kind { Render, Convert };
  std::size_t index = 0;   ///< 0-based, in manifest order (what --shard divides)
  int line = 0;            ///< 1-based line of the manifest
  Kind kind = Kind::Render;
  std::string input, output;  ///< resolved against the manifest's directory
  RenderJob render;           ///< Kind::Render: everything `hdgltf render` would get
  nlohmann::json options;     ///< the effective options (defaults applied, paths resolved)
};

struct Manifest {
  std::vector<BatchJob> jobs;       ///< empty when there is any error
  std::vector<std::string> errors;  ///< every error found, one line each: "FILE:LINE: key 'k': why"
};

/// Reads and checks the whole manifest.
Manifest ReadManifest(const std::string& path);
/// The same on text (for tests); `baseDir` resolves relative paths, `name` names errors.
Manifest ParseManifest(const std::string& text, const std::string& name, const std::string& baseDir);

/// "hdgltf X.Y.Z": the version recorded in options hashes and reports.
const char* HdgltfVersion();

/// Hex digest of what a job's result depends on: its effective options, the input file's size
/// and modification time, and the hdgltf version. --skip-existing compares it.
std::string JobOptionsHash(const BatchJob& job);

}  // namespace hdgltf::cli

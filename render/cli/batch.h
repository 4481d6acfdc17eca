#pragma once
// Batch runs of the CLI (validate, convert): inputs expanded from files, directories
// (searched recursively for .gltf/.glb) and glob patterns; N worker threads; a progress bar
// on a terminal, plain progress lines otherwise; one bad file never stops the batch.
#include <functional>
#include <string>
#include <vector>

namespace hdgltf::cli {

/// Files named by `inputs`; inputs that match nothing go to `missing`.
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs, std::vector<std::string>& missing);

/// Runs `task(index)` for every index in [0, count) on `jobs` threads. `task` returns an
/// empty string on success or a one-line error. Progress goes to stderr (a bar when stderr is
/// a terminal, "[k/n] file: ok|FAILED" lines otherwise) unless `quiet`. Returns the errors
/// in input order (empty entries for successes).
std::vector<std::string> RunBatch(const std::vector<std::string>& files, int jobs, bool quiet,
                                  const std::function<std::string(std::size_t)>& task);

}  // namespace hdgltf::cli

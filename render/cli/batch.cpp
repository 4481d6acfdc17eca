#include "batch.h"

#include <glob.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

namespace hdgltf::cli {
namespace fs = std::filesystem;

std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs, std::vector<std::string>& missing) {
  std::vector<std::string> files;
  auto addDirectory = [&](const std::string& dir) {
    std::error_code ec;
    std::vector<std::string> found;
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string ext = it->path().extension().string();
      if (it->is_regular_file(ec) && (ext == ".gltf" || ext == ".glb")) found.push_back(it->path().string());
    }
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  };
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      addDirectory(in);
    } else if (fs::exists(in, ec)) {
      files.push_back(in);
    } else if (in.find_first_of("*?[") != std::string::npos) {
      // A quoted glob the shell did not expand.
      glob_t g{};
      if (::glob(in.c_str(), 0, nullptr, &g) == 0) {
        for (std::size_t i = 0; i < g.gl_pathc; ++i) {
          if (fs::is_directory(g.gl_pathv[i], ec)) addDirectory(g.gl_pathv[i]);
          else files.push_back(g.gl_pathv[i]);
        }
      } else {
        missing.push_back(in);
      }
      globfree(&g);
    } else {
      missing.push_back(in);
    }
  }
  return files;
}

std::vector<std::string> RunBatch(const std::vector<std::string>& files, int jobs, bool quiet,
                                  const std::function<std::string(std::size_t)>& task) {
  std::vector<std::string> errors(files.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex printMutex;
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  std::size_t failed = 0;
  auto worker = [&] {
    for (std::size_t k = next++; k < files.size(); k = next++) {
      std::string error;
      try {
        error = task(k);
      } catch (const std::exception& e) {
        error = files[k] + ": " + e.what();
      }
      errors[k] = error;
      const std::size_t n = ++done;
      if (quiet) continue;
      std::lock_guard lock(printMutex);
      failed += !error.empty();
      if (terminal) {
        const int width = 30, filled = int(width * n / std::max<std::size_t>(files.size(), 1));
        std::fprintf(stderr, "\r[%s%s] %zu/%zu, %zu failed  %-40.40s", std::string(std::size_t(filled), '#').c_str(),
                     std::string(std::size_t(width - filled), '.').c_str(), n, files.size(), failed,
                     fs::path(files[k]).filename().string().c_str());
        if (n == files.size()) std::fprintf(stderr, "\n");
      } else {
        std::fprintf(stderr, "[%zu/%zu] %s: %s\n", n, files.size(), files[k].c_str(), error.empty() ? "ok" : "FAILED");
      }
      std::fflush(stderr);
    }
  };
  std::vector<std::thread> pool;
  const int threads = std::clamp(jobs, 1, std::max(1, int(files.size())));
  for (int j = 0; j < threads; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return errors;
}

}  // namespace hdgltf::cli

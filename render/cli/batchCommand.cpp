#include "batchCommand.h"

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "atomicFile.h"
#include "convert.h"
#include "digest.h"
#include "hdgltf/schema/imageCache.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "manifest.h"
#include "renderJob.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Temporary files of the job in flight, removed when the batch is stopped (SIGTERM from
// scancel or a scheduler's time limit, SIGINT): fixed buffers, as a signal handler may only
// call async-signal-safe functions (unlink, _exit).
constexpr int kTempSlots = 3;
char g_temporary[kTempSlots][4096];

extern "C" void StopBatch(int sig) {
  for (auto& path : g_temporary) {
    if (path[0]) ::unlink(path);
  }
  ::_exit(128 + sig);
}

void SetTemporaries(const std::vector<std::string>& paths) {
  // Cleared first and each name's first byte written last, so the handler never reads a
  // half-written name.
  for (auto& path : g_temporary) path[0] = '\0';
  for (std::size_t i = 0; i < paths.size() && i < std::size_t(kTempSlots); ++i) {
    if (paths[i].empty()) continue;
    const std::size_t n = std::min(paths[i].size(), sizeof g_temporary[i] - 1);
    std::memcpy(g_temporary[i] + 1, paths[i].data() + 1, n - 1);
    g_temporary[i][n] = '\0';
    g_temporary[i][0] = paths[i][0];
  }
}

std::string SidecarPath(const std::string& output) { return output + ".hdgltf.json"; }

double PeakRssMiB() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

int StatInt(const std::map<std::string, Value>& stats, const char* key) {
  auto it = stats.find(key);
  return it == stats.end() ? 0 : ValueGetOr(it->second, 0);
}

// True when `job`'s output exists and its sidecar records this options hash and the file's
// current digest (a file changed or truncated since is done again).
bool UpToDate(const BatchJob& job, const std::string& optionsHash) {
  std::error_code ec;
  if (!fs::is_regular_file(job.output, ec)) return false;
  std::ifstream f(SidecarPath(job.output));
  if (!f) return false;
  json side;
  try {
    f >> side;
  } catch (const json::exception&) {
    return false;
  }
  if (!side.is_object() || side.value("optionsHash", std::string()) != optionsHash) return false;
  auto digest = Sha256OfFile(job.output);
  return digest && side.value("sha256", std::string()) == *digest;
}

}  // namespace

bool ResolveShard(const std::string& spec, int& k, int& n, std::string& error) {
  k = 0;
  n = 1;
  if (spec.empty()) return true;
  if (spec == "slurm") {
    auto env = [](const char* name) -> const char* { return std::getenv(name); };
    const char* id = env("SLURM_ARRAY_TASK_ID");
    const char* count = env("SLURM_ARRAY_TASK_COUNT");
    if (!id || !count) {
      error = "--shard slurm: SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT are not set (run it as a task of an sbatch --array job)";
      return false;
    }
    const long first = env("SLURM_ARRAY_TASK_MIN") ? std::atol(env("SLURM_ARRAY_TASK_MIN")) : 0;
    const long step = env("SLURM_ARRAY_TASK_STEP") ? std::max(1L, std::atol(env("SLURM_ARRAY_TASK_STEP"))) : 1;
    k = int((std::atol(id) - first) / step);
    n = std::atoi(count);
    if (n < 1 || k < 0 || k >= n) {
      error = "--shard slurm: task " + std::string(id) + " is not one of the array's " + count + " tasks";
      return false;
    }
    return true;
  }
  char tail = 0;
  if (std::sscanf(spec.c_str(), "%d/%d%c", &k, &n, &tail) != 2 || n < 1 || k < 0 || k >= n) {
    error = "--shard expects K/N with 0 <= K < N, or slurm (got '" + spec + "')";
    return false;
  }
  return true;
}

int RunBatchCommand(const BatchCommandOptions& options) {
  const Manifest manifest = ReadManifest(options.manifest);
  if (!manifest.errors.empty()) {
    for (const std::string& e : manifest.errors) std::cerr << "hdgltf: " << e << "\n";
    return 2;
  }
  int shardK = 0, shardN = 1;
  std::string shardError;
  if (!ResolveShard(options.shard, shardK, shardN, shardError)) {
    std::cerr << "hdgltf: " << shardError << "\n";
    return 2;
  }
  std::vector<const BatchJob*> mine;
  for (const BatchJob& j : manifest.jobs) {
    if (int(j.index % std::size_t(shardN)) == shardK) mine.push_back(&j);
  }
  if (options.list) {
    for (const BatchJob* j : mine) std::printf("%zu\t%d\t%s\t%s\n", j->index, j->line, j->input.c_str(), j->output.c_str());
    return 0;
  }

  struct sigaction sa {};
  sa.sa_handler = StopBatch;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);

  auto imageCache = std::make_shared<ImageCache>(std::size_t(std::max(0, options.imageCacheMiB)) << 20);
  Host host(PluginRegistry::GetInstance());
  const auto batchStart = std::chrono::steady_clock::now();
  auto epochSeconds = [] {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  };
  const double startedAt = epochSeconds();
  json report = {{"hdgltf", HdgltfVersion()},
                 {"manifest", options.manifest},
                 {"shard", std::to_string(shardK) + "/" + std::to_string(shardN)},
                 {"jobs", json::array()}};
  std::size_t ok = 0, failed = 0, skipped = 0;
  auto lastReport = std::chrono::steady_clock::now();
  auto writeReport = [&](bool final) {
    if (options.report.empty()) return true;
    const auto now = std::chrono::steady_clock::now();
    if (!final && now - lastReport < std::chrono::seconds(1)) return true;
    lastReport = now;
    const auto cacheStats = imageCache->GetStats();
    std::map<std::string, Value> stats;
    if (host.GetRenderDelegate()) stats = host.GetRenderDelegate()->GetRenderStats();
    report["summary"] = {{"jobs", mine.size()}, {"ok", ok}, {"failed", failed}, {"skipped", skipped},
                         {"finished", final},
                         {"seconds", std::chrono::duration<double>(now - batchStart).count()},
                         {"startedAt", startedAt},
                         {"updatedAt", epochSeconds()},
                         {"peakRssMiB", PeakRssMiB()},
                         {"programsCompiled", StatInt(stats, "programsCompiled")},
                         {"environmentBuilds", StatInt(stats, "environmentBuilds")},
                         {"imageCache", {{"hits", cacheStats.hits}, {"misses", cacheStats.misses},
                                         {"evictions", cacheStats.evictions}, {"bytes", cacheStats.bytes},
                                         {"budgetBytes", imageCache->GetBudget()}}}};
    SetTemporaries({io::TemporaryPathFor(options.report)});
    auto written = io::WriteFileAtomically(options.report, report.dump(1) + "\n");
    SetTemporaries({});
    if (!written) std::cerr << "hdgltf: " << written.error().ToString() << "\n";
    return bool(written);
  };

  for (std::size_t k = 0; k < mine.size(); ++k) {
    const BatchJob& job = *mine[k];
    const auto start = std::chrono::steady_clock::now();
    const std::string hash = JobOptionsHash(job);
    json entry = {{"index", job.index}, {"line", job.line}, {"kind", job.kind == BatchJob::Kind::Render ? "render" : "convert"},
                  {"input", job.input}, {"output", job.output}, {"optionsHash", hash}};
    std::string error, note;
    std::vector<std::string> messages;
    if (options.skipExisting && UpToDate(job, hash)) {
      entry["status"] = "skipped";
      ++skipped;
      note = "skipped (up to date)";
    } else {
      SetTemporaries({io::TemporaryPathFor(job.output), io::TemporaryPathFor(SidecarPath(job.output))});
      std::error_code ec;
      if (fs::path(job.output).has_parent_path()) fs::create_directories(fs::path(job.output).parent_path(), ec);
      const auto before = imageCache->GetStats();
      std::map<std::string, Value> statsBefore;
      if (host.GetRenderDelegate()) statsBefore = host.GetRenderDelegate()->GetRenderStats();
      try {
        if (job.kind == BatchJob::Kind::Render) {
          RenderJob r = job.render;
          r.load.imageCache = imageCache;
          r.options.environmentCacheMiB = options.environmentCacheMiB;
          auto done = RunRenderJob(host, std::move(r));
          if (!done) {
            error = done.error().ToString();
          } else {
            messages = done->diagnostics;
            for (const std::string& w : done->warnings) messages.push_back("warning: " + w);
            entry["programsCompiled"] = StatInt(done->stats, "programsCompiled") - StatInt(statsBefore, "programsCompiled");
            entry["environmentBuilds"] = StatInt(done->stats, "environmentBuilds") - StatInt(statsBefore, "environmentBuilds");
            entry["camera"] = done->frame.cameraDescription;
          }
        } else {
          SceneLoadOptions load;
          load.imageCache = imageCache;
          error = ConvertFile(job.input, job.output, load, messages);
        }
      } catch (const std::exception& e) {
        error = job.input + ": " + e.what();
      }
      const auto after = imageCache->GetStats();
      entry["imageCacheHits"] = after.hits - before.hits;
      entry["imagesDecoded"] = after.misses - before.misses;
      if (error.empty()) {
        auto digest = Sha256OfFile(job.output);
        if (!digest) {
          error = digest.error().ToString();
        } else {
          entry["sha256"] = *digest;
          const json side = {{"optionsHash", hash}, {"sha256", *digest}, {"input", job.input}, {"options", job.options}};
          if (auto w = io::WriteFileAtomically(SidecarPath(job.output), side.dump(1) + "\n"); !w) error = w.error().ToString();
        }
      }
      SetTemporaries({});
      if (error.empty()) {
        entry["status"] = "ok";
        ++ok;
        note = "ok";
      } else {
        entry["status"] = "failed";
        entry["error"] = error;
        ++failed;
        // Only the first line: errors are one line each, but a caught exception may not be.
        note = "FAILED: " + error.substr(0, error.find('\n'));
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    entry["seconds"] = seconds;
    if (!messages.empty()) entry["messages"] = messages;
    report["jobs"].push_back(entry);
    if (!options.quiet) {
      std::fprintf(stderr, "[%zu/%zu] %s: %s", k + 1, mine.size(), job.input.c_str(), note.c_str());
      if (note == "ok") std::fprintf(stderr, " (%.2f s)", seconds);
      std::fprintf(stderr, "\n");
      for (const std::string& m : messages) std::fprintf(stderr, "  %s\n", m.c_str());
      std::fflush(stderr);
    }
    writeReport(false);
  }
  const bool reportOk = writeReport(true);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - batchStart).count();
  if (!options.quiet) {
    std::fprintf(stderr, "hdgltf: batch %s (shard %d/%d): %zu jobs, %zu ok, %zu skipped, %zu failed in %.2f s; peak memory %.0f MiB\n",
                 options.manifest.c_str(), shardK, shardN, mine.size(), ok, skipped, failed, total, PeakRssMiB());
  }
  return failed || !reportOk ? 1 : 0;
}

}  // namespace hdgltf::cli

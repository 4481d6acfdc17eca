// `hdgltf bench batch`: the same renders as one `hdgltf batch` process and as one
// `hdgltf render` process each, timed side by side (wall time, peak memory), the outputs
// compared byte for byte; with --slurm-array N also as an N-task Slurm job array
// (testenv/slurm/bench.sh starts a cluster and runs this). docs/benchmarks.md#batch.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "batch.h"
#include "bench.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;

namespace {

struct ProcessResult {
  int status = -1;
  double seconds = 0;
  double peakRssMiB = 0;
};

// Runs argv (no shell) and waits; the child's own peak RSS comes from wait4.
ProcessResult RunProcess(const std::vector<std::string>& args, const std::string& log) {
  ProcessResult r;
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!log.empty()) {
      if (std::FILE* f = std::freopen(log.c_str(), "a", stderr)) (void)f;
      ::dup2(STDERR_FILENO, STDOUT_FILENO);
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid < 0) return r;
  int status = 0;
  rusage u{};
  ::wait4(pid, &status, 0, &u);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.peakRssMiB = double(u.ru_maxrss) / 1024.0;
  return r;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string HdgltfExecutable() {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return "hdgltf";
  self[n] = '\0';
  const std::string dir = fs::path(self).parent_path().string();
  return fs::exists(dir + "/hdgltf") ? dir + "/hdgltf" : std::string(self);
}

}  // namespace

int RunBatchBench(const BenchOptions& o) {
  if (o.input.empty()) {
    std::cerr << "hdgltf: bench batch needs --input DIR (a directory of .glb/.gltf assets, e.g. ../shared/corpus)\n";
    return 2;
  }
  std::vector<std::string> missing;
  std::vector<std::string> assets = ExpandInputs({o.input}, missing);
  if (assets.empty()) {
    std::cerr << "hdgltf: bench batch: no .glb/.gltf under " << o.input << "\n";
    return 1;
  }
  const std::string exe = HdgltfExecutable();
  const fs::path work = fs::temp_directory_path() / ("hdgltf-bench-batch-" + std::to_string(::getpid()));
  fs::create_directories(work);
  // The jobs: asset k % n under environment rotation 360 k / count (each image differs; the
  // environment is prepared once per process either way).
  struct Job {
    std::string input, name;
    double rotation;
  };
  std::vector<Job> jobs;
  for (int k = 0; k < o.batchJobs; ++k) {
    jobs.push_back({assets[std::size_t(k) % assets.size()], "job" + std::to_string(k) + ".png", 360.0 * k / o.batchJobs});
  }
  auto manifestFor = [&](const fs::path& dir) {
    fs::create_directories(dir);
    const std::string path = (dir / "jobs.jsonl").string();
    std::ofstream m(path);
    nlohmann::json defaults = {{"width", o.width}, {"height", o.height}};
    if (!o.env.empty()) defaults["env"] = fs::absolute(o.env).string();
    m << nlohmann::json{{"defaults", defaults}}.dump() << "\n";
    for (const Job& j : jobs) {
      m << nlohmann::json{{"input", fs::absolute(j.input).string()}, {"output", j.name}, {"env-rotation", j.rotation}}.dump() << "\n";
    }
    return path;
  };
  std::vector<double> batchTimes, processTimes, arrayTimes;
  double batchPeak = 0, processPeak = 0;
  int identical = 0, failures = 0;
  const std::string log = (work / "bench.log").string();
  for (int rep = 0; rep < o.repeats; ++rep) {
    // One process for every job.
    const fs::path batchDir = work / ("batch" + std::to_string(rep));
    const std::string manifest = manifestFor(batchDir);
    ProcessResult b = RunProcess({exe, "batch", manifest, "--quiet"}, log);
    failures += b.status != 0;
    batchTimes.push_back(b.seconds);
    batchPeak = std::max(batchPeak, b.peakRssMiB);
    // One process per job, the same options.
    const fs::path procDir = work / ("process" + std::to_string(rep));
    fs::create_directories(procDir);
    double total = 0;
    for (const Job& j : jobs) {
      std::vector<std::string> args = {exe, "render", fs::absolute(j.input).string(), "-o", (procDir / j.name).string(),
                                       "--width", std::to_string(o.width), "--height", std::to_string(o.height),
                                       "--env-rotation", nlohmann::json(j.rotation).dump(), "-q"};
      if (!o.env.empty()) args.insert(args.end(), {"--env", fs::absolute(o.env).string()});
      ProcessResult p = RunProcess(args, log);
      failures += p.status != 0;
      total += p.seconds;
      processPeak = std::max(processPeak, p.peakRssMiB);
    }
    processTimes.push_back(total);
    if (rep == 0) {
      for (const Job& j : jobs) identical += ReadAll((batchDir / j.name).string()) == ReadAll((procDir / j.name).string());
    }
    // A Slurm job array over the same manifest (the cluster must be up: testenv/slurm/bench.sh).
    if (o.slurmArray > 0) {
      const fs::path arrayDir = work / ("array" + std::to_string(rep));
      const std::string arrayManifest = manifestFor(arrayDir);
      const double submitted = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
      ProcessResult a = RunProcess({"sbatch", "--wait", "--quiet", "--array=0-" + std::to_string(o.slurmArray - 1),
                                    "--output=" + (arrayDir / "task-%a.out").string(), o.slurmScript, exe, arrayManifest},
                                   log);
      failures += a.status != 0;
      // From submission to the end of the last task, by the tasks' reports (sbatch --wait
      // itself returns only at its next poll of the job's state, seconds later).
      double last = 0;
      int reports = 0;
      for (const auto& e : fs::directory_iterator(arrayDir)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("report-", 0) != 0 || e.path().extension() != ".json") continue;
        try {
          const nlohmann::json r = nlohmann::json::parse(ReadAll(e.path().string()));
          last = std::max(last, r["summary"]["updatedAt"].get<double>());
          ++reports;
        } catch (const std::exception&) {
        }
      }
      failures += reports != o.slurmArray;
      arrayTimes.push_back(reports ? last - submitted : a.seconds);
    }
  }
  const double n = double(jobs.size());
  std::ostringstream t;
  t << "| " << jobs.size() << " renders of " << assets.size() << " assets at " << o.width << "x" << o.height
    << " | wall time (median of " << o.repeats << ") | per render | peak memory |\n|---|---:|---:|---:|\n";
  char row[256];
  std::snprintf(row, sizeof row, "| one `hdgltf render` process each | %.2f s | %.3f s | %.0f MiB (largest process) |\n",
                Median(processTimes), Median(processTimes) / n, processPeak);
  t << row;
  std::snprintf(row, sizeof row, "| one `hdgltf batch` process | %.2f s | %.3f s | %.0f MiB |\n", Median(batchTimes),
                Median(batchTimes) / n, batchPeak);
  t << row;
  if (!arrayTimes.empty()) {
    std::snprintf(row, sizeof row, "| Slurm job array, %d tasks (`--shard slurm`; submission to the last task's end) | %.2f s | %.3f s | — |\n", o.slurmArray,
                  Median(arrayTimes), Median(arrayTimes) / n);
    t << row;
  }
  std::snprintf(row, sizeof row, "\nbatch / processes: %.2fx the time; outputs byte-identical: %d of %zu; failed runs: %d\n",
                Median(batchTimes) / std::max(1e-9, Median(processTimes)), identical, jobs.size(), failures);
  t << row;
  std::cout << t.str();
  if (!o.table.empty()) std::ofstream(o.table) << t.str();
  std::error_code ec;
  fs::remove_all(work, ec);
  return failures == 0 && identical == int(jobs.size()) ? 0 : 1;
}

}  // namespace hdgltf::cli

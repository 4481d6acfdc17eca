#pragma once
// `hdgltf batch MANIFEST`: the jobs of a manifest (manifest.h) in one process. Renders share
// one render delegate (EGL context, compiled programs, prepared environments, BRDF tables,
// OCIO processors) and one cache of decoded images; a bad job fails alone; outputs are
// written atomically with a sidecar (OUTPUT.hdgltf.json: options hash, SHA-256) that
// --skip-existing checks; --shard K/N (or slurm) runs every Nth job. docs/batch.md.
#include <string>

namespace hdgltf::cli {

struct BatchCommandOptions {
  std::string manifest;
  std::string shard;          ///< "" (all), "K/N" (jobs with index % N == K) or "slurm"
  bool skipExisting = false;  ///< skip jobs whose output and sidecar match the job
  std::string report;         ///< JSON report path; empty: none
  int imageCacheMiB = 1024;   ///< decoded images kept between jobs
  int environmentCacheMiB = 512;  ///< prepared environments kept besides the current one
  bool list = false;          ///< print the shard's jobs and exit
  bool quiet = false;         ///< no progress lines
};

/// Exit code: 0 every job ok or skipped, 1 any failed, 2 usage or manifest errors.
int RunBatchCommand(const BatchCommandOptions& options);

/// Parses --shard: "K/N" or "slurm" (SLURM_ARRAY_TASK_ID, _MIN, _STEP and _COUNT). An
/// empty spec is 0/1. Returns false with `error` set when it cannot.
bool ResolveShard(const std::string& spec, int& k, int& n, std::string& error);

}  // namespace hdgltf::cli

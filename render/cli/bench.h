#pragma once
// `hdgltf bench`: time-versus-error sweeps, printed as a markdown table and plotted to PNG.
#include <string>
#include <vector>

namespace hdgltf::cli {

struct BenchOptions {
  std::string what = "subdivision";
  int maxLevel = 4;
  int repeats = 5;
  std::string input;     ///< an extra asset (its largest mesh, refined with Loop)
  std::string plot;      ///< PNG path for the error plot; empty: none
  std::string table;     ///< markdown path for the table; empty: stdout only
  // bench render
  std::string env;       ///< environment for every scene (empty: the default environment)
  int width = 256, height = 256;
  int referenceSamples = 1024;
  bool quick = false;    ///< three knob settings only (default, low, high)
  bool withGenerated = false;  ///< with --input: also the generated scenes
  // bench render --exact (exactBench.cpp)
  bool exact = false;
  std::vector<std::string> exactEnvs;       ///< captured HDRIs, besides the synthetic set
  std::vector<std::string> exactMaterials;  ///< material names to keep (empty: all)
  bool exactRealOnly = false;               ///< skip the synthetic environments
  int exactSize = 128, exactStride = 4, exactReference = 0;
  int exactCubeSize = 128, exactSamples = 64, exactSpecularSamples = 64, exactMsaa = 1;
  bool exactPixelShading = false;
  std::string exactExport;    ///< write each case's sphere scene there (MATERIAL.glb)
  std::string exactDump;      ///< write each case's compared pixels there (ENV/MATERIAL.tsv)
  std::string exactExternal;  ///< another renderer's images of them (ENV/MATERIAL.png), compared too
  // bench scale (scaleBench.cpp)
  long long scaleMax = 1000000;  ///< largest generated scene (nodes)
  bool scaleEditOnly = false;    ///< only the transform-edit measurement
  // bench batch (batchBench.cpp)
  int batchJobs = 50;            ///< renders (assets cycled, each under its own environment rotation)
  int slurmArray = 0;            ///< > 0: also as a Slurm job array of this many tasks
  std::string slurmScript;       ///< the sbatch script (testenv/slurm/render-array.sbatch)
};

/// Returns a process exit code (0 ok, 1 failure).
int RunBench(const BenchOptions& options);
/// `bench load`: load/translate phases and peak memory (loadBench.cpp).
int RunLoadBench(const BenchOptions& options);
/// `bench render`: quality knobs against time and error vs the reference mode (renderBench.cpp).
int RunRenderBench(const BenchOptions& options);
/// `bench render --exact`: the fast path against the exact integral (exactBench.cpp).
int RunExactBench(const BenchOptions& options);
/// `bench batch`: one batch process against one process per render (batchBench.cpp).
int RunBatchBench(const BenchOptions& options);
/// `bench scale`: generated flat/chain/tree scenes of 10^3..10^6 nodes (scaleBench.cpp).
int RunScaleBench(const BenchOptions& options);

}  // namespace hdgltf::cli

// `hdgltf bench render --exact`: the fast path (and optionally the reference mode) against
// the exact integral on analytic spheres (render/harness), per environment and material.
// Prints a markdown table with the linear mean ratio, per-pixel relative errors and display
// MADs, and a summary of the targets on captured HDRIs (mean within 1 %, MAD <= 1/255).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bench.h"
#include "exactHarness.h"

namespace hdgltf::cli {
namespace {

bool MeetsTargets(const harness::ErrorStats& e) {
  return std::abs(e.meanRatio - 1.0) <= 0.01 && e.madCompat <= 1.0 && e.madStandard <= 1.0;
}

}  // namespace

int RunExactBench(const BenchOptions& o) {
  harness::HarnessOptions ho;
  ho.size = o.exactSize;
  ho.stride = o.exactStride;
  ho.referenceSamples = o.exactReference;
  ho.cubeSize = o.exactCubeSize;
  ho.samples = o.exactSamples;
  ho.specularSamples = o.exactSpecularSamples;
  ho.msaa = o.exactMsaa;
  ho.sampleShading = !o.exactPixelShading;
  ho.exportDir = o.exactExport;
  ho.dumpDir = o.exactDump;
  ho.externalDir = o.exactExternal;
  harness::ExactHarness h;
  if (auto ok = h.Init(ho); !ok) {
    std::fprintf(stderr, "hdgltf: bench: %s\n", ok.error().ToString().c_str());
    return 1;
  }
  std::vector<harness::HarnessEnvironment> envs;
  if (!o.exactRealOnly) envs = harness::SyntheticEnvironments();
  for (const std::string& f : o.exactEnvs) {
    auto e = harness::LoadHarnessEnvironment(std::filesystem::path(f).stem().string(), f);
    if (!e) {
      std::fprintf(stderr, "hdgltf: bench: %s\n", e.error().ToString().c_str());
      return 1;
    }
    envs.push_back(std::move(*e));
  }
  std::vector<gl::exact::Material> materials = harness::HarnessMaterials();
  if (!o.exactMaterials.empty()) {
    std::vector<gl::exact::Material> pick;
    for (const auto& m : materials) {
      for (const std::string& want : o.exactMaterials) {
        if (m.name == want) pick.push_back(m);
      }
    }
    materials = pick;
  }
  std::vector<harness::CaseResult> rows;
  for (const auto& env : envs) {
    auto r = h.Run(env, materials);
    if (!r) {
      std::fprintf(stderr, "hdgltf: bench: %s: %s\n", env.name.c_str(), r.error().ToString().c_str());
      return 1;
    }
    for (const auto& c : *r) {
      std::fprintf(stderr, "hdgltf: bench: exact %s / %s: mean %.4f, MAD %.2f/255\n", c.environment.c_str(), c.material.c_str(),
                   c.fast.meanRatio, c.fast.madCompat);
    }
    rows.insert(rows.end(), r->begin(), r->end());
  }
  std::ostringstream t;
  const bool ref = ho.referenceSamples > 0;
  const bool ext = std::any_of(rows.begin(), rows.end(), [](const harness::CaseResult& r) { return r.hasExternal; });
  t << "| environment | material | fast mean / exact | rel. error mean | median | p99 | MAD SR Compat (/255) | MAD Standard (/255) | targets |";
  if (ref) t << " reference mean / exact | reference MAD SR Compat |";
  if (ext) t << " fast bias SR Compat (/255) | other renderer: MAD SR Compat | its bias |";
  t << "\n|---|---|---:|---:|---:|---:|---:|---:|:-:|";
  if (ref) t << "---:|---:|";
  if (ext) t << "---:|---:|---:|";
  t << "\n";
  int realCases = 0, realMet = 0;
  double worstRatio = 0, worstMad = 0;
  for (const auto& r : rows) {
    const bool met = MeetsTargets(r.fast);
    if (r.real) {
      ++realCases;
      realMet += met ? 1 : 0;
      worstRatio = std::max(worstRatio, std::abs(r.fast.meanRatio - 1.0));
      worstMad = std::max({worstMad, r.fast.madCompat, r.fast.madStandard});
    }
    char buf[512];
    std::snprintf(buf, sizeof buf, "| %s | %s | %.4f | %.2f %% | %.2f %% | %.1f %% | %.2f | %.2f | %s |", r.environment.c_str(),
                  r.material.c_str(), r.fast.meanRatio, 100 * r.fast.relMean, 100 * r.fast.relMedian, 100 * r.fast.relP99,
                  r.fast.madCompat, r.fast.madStandard, met ? "✓" : "✗");
    t << buf;
    if (ref) {
      std::snprintf(buf, sizeof buf, " %.4f | %.2f |", r.reference.meanRatio, r.reference.madCompat);
      t << buf;
    }
    if (ext) {
      if (r.hasExternal) std::snprintf(buf, sizeof buf, " %+.2f | %.2f | %+.2f |", r.fastBias, r.externalMad, r.externalBias);
      else std::snprintf(buf, sizeof buf, " %+.2f | — | — |", r.fastBias);
      t << buf;
    }
    t << "\n";
  }
  char summary[320];
  const int points = rows.empty() ? 1 : rows[0].exactPoints;
  std::snprintf(summary, sizeof summary,
                "\nCaptured HDRIs: %d of %d cases within 1 %% and 1/255; worst |mean - 1| %.2f %%, worst MAD %.2f/255; %d pixels per case%s.\n",
                realMet, realCases, 100 * worstRatio, worstMad, rows.empty() ? 0 : rows[0].pixels,
                points > 1 ? (", the exact answer the mean over the " + std::to_string(points) + " MSAA sample positions").c_str() : "");
  t << summary;
  std::fputs(t.str().c_str(), stdout);
  if (!o.table.empty()) std::ofstream(o.table) << t.str();
  return 0;
}

}  // namespace hdgltf::cli

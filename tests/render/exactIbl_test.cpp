// The fast path against the exact integral (render/harness): spheres under synthetic
// environments and royal_esplanade (../shared/corpus, skipped when absent), with explicit
// bounds on the linear mean and the display error. Before the energy-exact environment
// (commit 361dab1) Lambert under royal_esplanade was 10.7 % too bright, dielectric r0.30
// 9.4 %, a mirror 21 % too dark, and a rough metal in a white furnace 1.9 % too bright.
#include <gtest/gtest.h>

#include <filesystem>

#include "../support/renderHelpers.h"
#include "exactHarness.h"

using namespace hdgltf;
namespace fs = std::filesystem;

namespace {

// 64 x 64 pixels, every third one compared: a few hundred pixels a case.
harness::ExactHarness& Harness() {
  static harness::ExactHarness h;
  static const bool ready = [] {
    harness::HarnessOptions o;
    o.size = 64;
    o.stride = 3;
    o.registry = &test::BuildRegistry();
    auto ok = h.Init(o);
    if (!ok) ADD_FAILURE() << ok.error().ToString();
    return bool(ok);
  }();
  EXPECT_TRUE(ready);
  return h;
}

gl::exact::Material Find(const std::string& name) {
  for (const auto& m : harness::HarnessMaterials()) {
    if (m.name == name) return m;
  }
  ADD_FAILURE() << "no material " << name;
  return {};
}

void ExpectWithin(const harness::CaseResult& r, double meanBound, double madBound) {
  EXPECT_NEAR(r.fast.meanRatio, 1.0, meanBound) << r.environment << " / " << r.material;
  EXPECT_LE(r.fast.madCompat, madBound) << r.environment << " / " << r.material;
  EXPECT_LE(r.fast.madStandard, madBound) << r.environment << " / " << r.material;
  EXPECT_GT(r.pixels, 100);
}

}  // namespace

TEST(ExactIbl, RoyalEsplanadeDiffuseDielectricAndMirrorMatchTheExactIntegral) {
  const fs::path file = fs::path(HDGLTF_CORPUS_DIR) / "gltf-transform" / "royal_esplanade_1k.hdr";
  if (!fs::exists(file)) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  auto env = harness::LoadHarnessEnvironment("royal_esplanade", file.string());
  ASSERT_TRUE(env) << env.error().ToString();
  auto rows = Harness().Run(*env, {Find("lambert"), Find("dielectric r0.30"), Find("metal r0.00")});
  ASSERT_TRUE(rows) << rows.error().ToString();
  for (const auto& r : *rows) ExpectWithin(r, 0.01, 1.0);
}

TEST(ExactIbl, SunsAndFurnacesKeepTheirEnergy) {
  // The sun near the zenith and at the horizon, and the white furnace where the BRDF table
  // alone decides: diffuse, rough dielectric and rough metal.
  const auto envs = harness::SyntheticEnvironments(256, 128);
  for (const auto& env : envs) {
    if (env.name != "uniform" && env.name != "sun zenith 1px" && env.name != "sun horizon 3px") continue;
    auto rows = Harness().Run(env, {Find("lambert"), Find("dielectric r1.00"), Find("metal r1.00")});
    ASSERT_TRUE(rows) << rows.error().ToString();
    for (const auto& r : *rows) ExpectWithin(r, env.name == "uniform" ? 0.005 : 0.01, 1.0);
  }
}

// The fast path against the exact integral (render/harness): spheres under synthetic
// environments and royal_esplanade (../shared/corpus, skipped when absent), with explicit
// bounds on the linear mean and the display error. Before the energy-exact environment
// (commit 361dab1) Lambert under royal_esplanade was 10.7 % too bright, dielectric r0.30
// 9.4 %, a mirror 21 % too dark, and a rough metal in a white furnace 1.9 % too bright.
// With the split sum (environmentSpecularSamples 0) the metals below miss their bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <vector>

#include "../support/renderHelpers.h"
#include "exactHarness.h"

using namespace hdgltf;
namespace fs = std::filesystem;

namespace {

// 64 x 64 pixels, every third one compared: a few hundred pixels a case; `msaa` samples a
// pixel, each shaded (4: as `hdgltf render` does).
harness::ExactHarness& MakeHarness(harness::ExactHarness& h, int specularSamples, int msaa = 1) {
  harness::HarnessOptions o;
  o.size = 64;
  o.stride = 3;
  o.msaa = msaa;
  o.specularSamples = specularSamples;
  o.registry = &test::BuildRegistry();
  auto ok = h.Init(o);
  EXPECT_TRUE(ok) << (ok ? std::string() : ok.error().ToString());
  return h;
}
// The defaults.
harness::ExactHarness& Harness() {
  static harness::ExactHarness h;
  static harness::ExactHarness& ready = MakeHarness(h, 64);
  return ready;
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

// The corpus environments (name, path under ../shared/corpus) in order, or none if any file is
// absent (the caller skips); a file that does not load fails the test.
std::vector<harness::HarnessEnvironment> CorpusEnvironments(const std::vector<std::pair<const char*, const char*>>& files) {
  std::vector<harness::HarnessEnvironment> envs;
  for (const auto& [name, file] : files) {
    if (!fs::exists(fs::path(HDGLTF_CORPUS_DIR) / file)) return {};
  }
  for (const auto& [name, file] : files) {
    auto e = harness::LoadHarnessEnvironment(name, (fs::path(HDGLTF_CORPUS_DIR) / file).string());
    if (!e) {
      ADD_FAILURE() << e.error().ToString();
      return {};
    }
    envs.push_back(std::move(*e));
  }
  return envs;
}

struct Bounds {
  double mean, mad;
};
// Each material under the furnace, venice and royal_esplanade (FurnaceVeniceAndRoyal) within
// bounds(the environment is a captured HDRI, the material is a metal).
void ExpectUnderFurnaceVeniceAndRoyal(const char* label, const std::vector<gl::exact::Material>& materials,
                                      const std::function<Bounds(bool, bool)>& bounds);

// The white furnace, and venice and royal_esplanade where the corpus has them.
void FurnaceVeniceAndRoyal(std::vector<harness::HarnessEnvironment>& envs) {
  for (auto& env : harness::SyntheticEnvironments(256, 128)) {
    if (env.name == "uniform") envs.push_back(std::move(env));
  }
  for (const auto& [name, file] : {std::pair{"venice", "env/venice.exr"}, std::pair{"royal_esplanade", "gltf-transform/royal_esplanade_1k.hdr"}}) {
    const fs::path path = fs::path(HDGLTF_CORPUS_DIR) / file;
    if (!fs::exists(path)) continue;
    auto e = harness::LoadHarnessEnvironment(name, path.string());
    ASSERT_TRUE(e) << e.error().ToString();
    envs.push_back(std::move(*e));
  }
}

void ExpectUnderFurnaceVeniceAndRoyal(const char* label, const std::vector<gl::exact::Material>& materials,
                                      const std::function<Bounds(bool, bool)>& bounds) {
  std::vector<harness::HarnessEnvironment> envs;
  ASSERT_NO_FATAL_FAILURE(FurnaceVeniceAndRoyal(envs));
  for (const auto& env : envs) {
    auto rows = Harness().Run(env, materials);
    ASSERT_TRUE(rows) << rows.error().ToString();
    for (const auto& r : *rows) {
      std::printf("%s exact: %s / %s: mean %.4f, MAD %.2f/255 (Standard %.2f)\n", label, r.environment.c_str(), r.material.c_str(),
                  r.fast.meanRatio, r.fast.madCompat, r.fast.madStandard);
      const Bounds b = bounds(env.real, r.material.find("metal") != std::string::npos);
      ExpectWithin(r, b.mean, b.mad);
    }
  }
}

// The materials under one corpus HDRI (name, path under ../shared/corpus) as rendered: 64^2,
// 4 samples a pixel, each shaded, every case within the bounds; skips when the corpus is absent.
void ExpectAsRenderedUnder(const char* label, const char* name, const char* file, const std::vector<gl::exact::Material>& materials,
                           double meanBound, double madBound) {
  const auto envs = CorpusEnvironments({{name, file}});
  if (envs.empty()) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  harness::ExactHarness h;
  auto rows = MakeHarness(h, 64, 4).Run(envs[0], materials);
  ASSERT_TRUE(rows) << rows.error().ToString();
  for (const auto& r : *rows) {
    std::printf("%s: %s / %s: mean %.4f, MAD %.2f/255\n", label, r.environment.c_str(), r.material.c_str(), r.fast.meanRatio, r.fast.madCompat);
    ExpectWithin(r, meanBound, madBound);
  }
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

// Metals, where the split sum's N = V = R lobe is wrong at grazing views: the per-pixel
// lobe (32 samples) against the exact integral, and the split sum shown to miss the same
// bounds (venice r0.10 2.4/255, r0.60 2.6, r1.00 2.4; royal_esplanade r0.10 9.1/255 and
// 5 % dark), so the test fails when the per-pixel lobe is lost.
TEST(ExactIbl, MetalsFollowTheLobeOfTheTrueView) {
  const auto envs = CorpusEnvironments({{"venice", "env/venice.exr"}, {"royal_esplanade", "gltf-transform/royal_esplanade_1k.hdr"}});
  if (envs.empty()) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  // (environment, materials, mean bound, MAD bound); one exact pass per environment.
  struct Case { const harness::HarnessEnvironment* env; std::vector<std::string> materials; std::vector<std::pair<double, double>> bounds; };
  const std::vector<Case> cases = {{&envs[0], {"metal r0.10", "metal r0.60", "metal r1.00"}, {{0.01, 1.0}, {0.01, 2.0}, {0.01, 2.0}}},
                                   {&envs[1], {"metal r0.10"}, {{0.02, 3.0}}}};
  harness::ExactHarness splitSum;
  MakeHarness(splitSum, 0);
  int splitSumMisses = 0, count = 0;
  for (const Case& c : cases) {
    std::vector<gl::exact::Material> materials;
    for (const auto& m : c.materials) materials.push_back(Find(m));
    auto rows = Harness().Run(*c.env, materials);
    auto old = splitSum.Run(*c.env, materials);
    ASSERT_TRUE(rows && old);
    for (std::size_t k = 0; k < materials.size(); ++k) {
      const auto [mean, mad] = c.bounds[k];
      ExpectWithin((*rows)[k], mean, mad);
      const auto& e = (*old)[k].fast;
      if (std::abs(e.meanRatio - 1.0) > mean || e.madCompat > mad) ++splitSumMisses;
      ++count;
    }
  }
  EXPECT_EQ(splitSumMisses, count) << "the split sum should miss every bound here";
}

// Bright regions larger than a block (environment.h) are groups of blocks, the extended
// lights: the wide lobes take them from the lights, a narrow lobe from the source cube's A.
// Under a sun 10 texels across (14 degrees), when its blocks were lights or in the cube one by
// one, the wide lobes read 1.02-1.05 of exact and 1.5-2.5/255 (r0.30, r0.60, r1.00). Under
// warehouse's windows r0.60 and r1.00 read 0.989 / 2.9 and 0.964 / 4.8. With the lights
// answering the narrow lobe as well (no share for the cube), studio's r0.10 read 1.048.
TEST(ExactIbl, ExtendedLightsServeWideLobesAndTheCubeNarrowOnes) {
  bool found = false;
  for (const auto& env : harness::SyntheticEnvironments(256, 128)) {
    if (env.name != "sun mid 10px") continue;
    found = true;
    auto rows = Harness().Run(env, {Find("metal r0.10"), Find("metal r0.30"), Find("metal r0.60"), Find("metal r1.00"), Find("gold r0.30")});
    ASSERT_TRUE(rows) << rows.error().ToString();
    for (const auto& r : *rows) {
      std::printf("extended lights exact: %s / %s: mean %.4f, MAD %.2f/255\n", r.environment.c_str(), r.material.c_str(), r.fast.meanRatio, r.fast.madCompat);
      ExpectWithin(r, 0.005, 0.3);
    }
  }
  EXPECT_TRUE(found) << "no \"sun mid 10px\" among the synthetic environments";
  const auto envs = CorpusEnvironments({{"studio", "env/studio.exr"}, {"warehouse", "env/warehouse.exr"}});
  if (envs.empty()) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  auto narrow = Harness().Run(envs[0], {Find("metal r0.10")});
  auto wide = Harness().Run(envs[1], {Find("metal r0.60"), Find("metal r1.00")});
  ASSERT_TRUE(narrow && wide);
  ExpectWithin((*narrow)[0], 0.03, 4.0);
  for (const auto& r : *wide) ExpectWithin(r, 0.01, 2.0);
}

// An extended light wide against a lobe is shaded in parts (kLightPartSpread), each a light
// of its own whose spread widens the lobe, not as one light: one blob of studio's ring light,
// widened by the whole ring's spread, made its glossy and rough metals off per pixel by
// several percent (brighter beside the ring, darker on it). At 64^2, one sample per pixel,
// every third pixel, the extended lights whole for every lobe (kLightPartsFrom past 1):
// metal r0.30 4.09/255 (Standard 4.18), gold r0.30 3.02 (3.56), metal r0.60 1.25 (1.19); in
// parts 3.35 (3.45), 2.39 (2.90), 1.03 (0.99). As rendered (128^2, 4 samples) the same three
// went from 1.40, 1.19, 1.13 to 0.57, 0.47, 0.83 (docs/rendering.md#exact-integral).
TEST(ExactIbl, ExtendedLightsAreShadedInParts) {
  const auto envs = CorpusEnvironments({{"studio", "env/studio.exr"}});
  if (envs.empty()) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  auto rows = Harness().Run(envs[0], {Find("metal r0.30"), Find("gold r0.30"), Find("metal r0.60")});
  ASSERT_TRUE(rows) << rows.error().ToString();
  const double bounds[] = {3.7, 3.2, 1.15};
  for (std::size_t k = 0; k < rows->size(); ++k) {
    const auto& r = (*rows)[k];
    std::printf("light parts exact: %s / %s: mean %.4f, MAD %.2f/255 (Standard %.2f)\n", r.environment.c_str(), r.material.c_str(), r.fast.meanRatio,
                r.fast.madCompat, r.fast.madStandard);
    ExpectWithin(r, 0.01, bounds[k]);
  }
}

// Each lobe reads a light partly from the images (the mirror image, the source cube, the
// prefiltered maps) and the rest from the light; the parts must add up to the light once,
// whatever the lobe's width. At 5ad8195 they did not (64^2, every third pixel): a compact
// sun's specular was split between the mirror image and the light by the maps' weight, not
// by how wide the lobe is against the sun (sun zenith 1px: dielectric r0.10 0.9897, metal
// r0.05 0.9872, metal r0.10 0.9555; royal_esplanade metal r0.10 0.9821); the clear coat's
// share of every light followed the base lobe's, so a glossy coat over a rough base saw a sun
// in the mirror image and again through the light (sun zenith 1px 1.0083), and the glossy
// maps held no part of an extended light (studio: a glossy coat alone 1.264, a coated red
// paint 1.024).
TEST(ExactIbl, EveryLobeTakesEachLightOnce) {
  const gl::exact::Material coat = Find("clear coat r0.10 over black");
  bool found = false;
  for (const auto& env : harness::SyntheticEnvironments(256, 128)) {
    if (env.name != "sun zenith 1px") continue;
    found = true;
    auto rows = Harness().Run(env, {Find("dielectric r0.10"), Find("metal r0.05"), Find("metal r0.10"), coat});
    ASSERT_TRUE(rows) << rows.error().ToString();
    for (const auto& r : *rows) {
      std::printf("lights once exact: %s / %s: mean %.4f, MAD %.2f/255\n", r.environment.c_str(), r.material.c_str(), r.fast.meanRatio, r.fast.madCompat);
      // The lobes of alpha 0.01 sampled per pixel (the metal's and, since session 30, the
      // coat's) read 0.989 of this one-texel sun at 64^2 (both within 0.2 % at 128^2).
      const bool sampledGlossy = r.material == "metal r0.10" || r.material == coat.name;
      ExpectWithin(r, sampledGlossy ? 0.015 : 0.005, 0.3);
    }
  }
  EXPECT_TRUE(found) << "no \"sun zenith 1px\" among the synthetic environments";
  const auto envs = CorpusEnvironments({{"royal_esplanade_1k", "gltf-transform/royal_esplanade_1k.hdr"}, {"studio", "env/studio.exr"}});
  if (envs.empty()) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  auto royal = Harness().Run(envs[0], {Find("metal r0.10")});
  auto studio = Harness().Run(envs[1], {coat, Find("red paint r0.50 coat r0.10")});
  ASSERT_TRUE(royal && studio);
  ExpectWithin((*royal)[0], 0.01, 2.5);
  for (const auto& r : *studio) ExpectWithin(r, 0.02, 3.0);
}

// KHR_materials_clearcoat as the extension layers it: mix(material, coat, clearcoat Fc(V.H))
// per direction. Until session 30 the fast path took Fc at N_c.V for all of it (the Khronos
// Sample Renderer's form) and read the coat's lobe from the prefiltered maps, at N = V = R:
// here (64^2) the coated red paint was 0.9916 of exact in the white furnace and the coated
// metal 1.0040; under royal_esplanade a glossy coat alone 0.9878 (MAD 2.22/255), the coated
// paint 0.9868 (1.58/255), the coated metal 1.0188 (2.19/255). Now the coat's lobe is sampled
// per pixel as a metal's is, and the base keeps 1 - clearcoat times Fc's mean over its lobe:
// 1.0023, 1.0001; 1.0067 (0.43/255), 1.0008 (0.84/255), 1.0066 (1.38/255).
TEST(ExactIbl, TheClearCoatIsMixedByItsFresnelPerDirection) {
  ExpectUnderFurnaceVeniceAndRoyal("clear coat",
                                   {Find("clear coat r0.10 over black"), Find("red paint r0.50 coat r0.10"), Find("metal r0.10 coat r0.50")},
                                   [](bool real, bool metal) { return real ? Bounds{0.01, metal ? 1.5 : 1.0} : Bounds{0.004, 0.2}; });
}

// A compact light's glint on a glossy metal is the lobe convolved with the light: wide as the
// light where it peaks, and beyond it the lobe's own tail. Under a black sky with one sun of
// 2 x 2 texels (1024 x 512: a spread alpha of about 0.0025, as royal_esplanade's sun) nearly
// every pixel sees only that tail, so the median per-pixel error measures it. With the lobe
// widened by the light (GGX of alpha sqrt(alpha^2 + spread^2), before hdSpreadD) the tail was
// the widened lobe's, (alpha^2 + spread^2) / alpha^2 times too bright, less the mirror image's
// share of the light: median error 15.1 % for r0.05 and 3.7 % for r0.10 (now 0.1 and 0.03 %).
TEST(ExactIbl, ACompactLightsGlintKeepsTheLobesTail) {
  const double omega = gl::exact::TexelSolidAngle(int(45.0 / 180.0 * 512), 1024, 512) * 4.0;
  harness::HarnessEnvironment env{"black sky, sun mid 2px", {},
                                  gl::exact::MakeSunEnvironment(1024, 512, glm::vec3(0.0f), 45.0, 0.75, 2, glm::vec3(float(0.5 / omega))), false};
  auto rows = Harness().Run(env, {Find("metal r0.05"), Find("metal r0.10")});
  ASSERT_TRUE(rows) << rows.error().ToString();
  for (const auto& r : *rows) {
    std::printf("glint tail: %s / %s: median error %.2f %%, mean %.4f, MAD %.2f/255\n", r.environment.c_str(), r.material.c_str(),
                r.fast.relMedian * 100.0, r.fast.meanRatio, r.fast.madCompat);
    EXPECT_LE(r.fast.relMedian, 0.02) << r.material;
  }
}

// A compact light about as wide as a glossy lobe, seen near grazing. Its footprint in the
// half-vector domain is its own along the plane of incidence and 1 / V.H wider across it, an
// ellipse at N.V 0.37, which the radially even hdSpreadD of its centroid is not (1.6 times the
// exact value at a disc's centre there, half of it 0.01 rad across). Royal_esplanade as the
// report renders it (128^2, every fifth pixel, 4 samples a pixel): one rim pixel, (77, 12),
// whose lobe meets a light of 24 texels 1.2 degrees off its mirror direction, held the whole
// of metal r0.10's and the glossy coat's missing light. hdSpreadD: 0.9881 and 0.9745 of exact
// (the image's share of the light read a level too blurred made up part of it); the light as
// a disc of seven points, each at its own half vector, and left to the image only where the
// lobe is narrow against it: 1.0009 and 1.0067.
TEST(ExactIbl, ACompactLightIsADiscSeenFromTheView) {
  const auto envs = CorpusEnvironments({{"royal_esplanade", "gltf-transform/royal_esplanade_1k.hdr"}});
  if (envs.empty()) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  harness::ExactHarness h;
  harness::HarnessOptions o;
  o.size = 128;
  o.stride = 5;
  o.msaa = 4;
  o.specularSamples = 64;
  o.registry = &test::BuildRegistry();
  auto ok = h.Init(o);
  ASSERT_TRUE(ok) << ok.error().ToString();
  auto rows = h.Run(envs[0], {Find("metal r0.10"), Find("clear coat r0.10 over black")});
  ASSERT_TRUE(rows) << rows.error().ToString();
  for (const auto& r : *rows) {
    std::printf("compact disc: %s / %s: mean %.4f, MAD %.2f/255 (Standard %.2f)\n", r.environment.c_str(), r.material.c_str(), r.fast.meanRatio,
                r.fast.madCompat, r.fast.madStandard);
    ExpectWithin(r, 0.01, 1.0);
  }
}

// A glossy metal's lobe under royal_esplanade as rendered (4 samples a pixel, each shaded):
// below the source cube's texel it read the image at the mirror direction alone, and the
// compact lights' part of it came from their radially even lobe; the texels a lobe of alpha
// 0.0025 or 0.01 reaches (a sun's halo beside a darker sky, the sun's own shape) were missed:
// MAD 1.83 and 1.30/255, r0.05's mean 0.962, before hdEnvLobeImage (now 0.80 and 0.81, 1.001).
TEST(ExactIbl, ANarrowLobeReadsTheImageItsCoreReaches) {
  ExpectAsRenderedUnder("narrow lobe", "royal_esplanade", "gltf-transform/royal_esplanade_1k.hdr", {Find("metal r0.05"), Find("metal r0.10")},
                        0.01, 1.0);
}

// A lobe of alpha 0.01 (metal r0.10) the lights leave the extended lights to: its samples read
// the source cube, resampled from the image (a second blur about as wide as the lobe), and the
// grid of its image part stopped at 3.5 alpha, though GGX sends a fourteenth of the lobe
// beyond it (a window a few degrees off lights it). Session 31 read its samples from the image
// and gave the grid's part its tail (hdEnvLobeTail); session 32 leaves such a lobe whole to the
// image: no samples, a finer grid (7^2) that each sample frame moves, and the tail. Here (64^2,
// 4x): sunset 0.9911 of exact (MAD 0.35/255) with a614a62, 0.9956 (0.18) with 29fdac4, 0.9900
// (0.13) now; warehouse 1.0104 (1.36), 1.0056 (1.10), 1.0107 (0.82). The means at this size
// are a few hundred pixels'; as rendered at 128^2 (docs/rendering.md) they are 1.0009 and 1.0035.
TEST(ExactIbl, ANarrowLobeIsLeftToTheImage) {
  ExpectAsRenderedUnder("narrow lobe from the image", "sunset", "env/sunset.exr", {Find("metal r0.10")}, 0.012, 0.16);
  ExpectAsRenderedUnder("narrow lobe from the image", "warehouse", "env/warehouse.exr", {Find("metal r0.10")}, 0.013, 0.95);
}

// KHR_materials_sheen against the exact integral of the layered BRDF (the Charlie lobe plus the
// base scaled per direction by min(1 - m E(N.V), 1 - m E(N.L))): in the white furnace, where
// the sampled lobe's ratio estimate and the tabulated albedo decide, and under venice. Ignoring
// the layer (measured at 128^2 in the furnace) gives velvet r0.30 0.899, r0.80 0.571 and the
// sheen over gold 1.062; scaling the base by E(N.V) alone, as the extension's simplified form
// does, gave the sheen over gold 1.052.
TEST(ExactIbl, SheenLayersMatchTheExactIntegral) {
  const std::vector<gl::exact::Material> materials = {Find("velvet sheen r0.30"), Find("velvet sheen r0.80"), Find("sheen over gold r0.50")};
  for (const auto& env : harness::SyntheticEnvironments(256, 128)) {
    if (env.name != "uniform") continue;
    auto rows = Harness().Run(env, materials);
    ASSERT_TRUE(rows) << rows.error().ToString();
    for (const auto& r : *rows) {
      std::printf("sheen exact: %s / %s: mean %.4f, MAD %.2f/255\n", r.environment.c_str(), r.material.c_str(), r.fast.meanRatio, r.fast.madCompat);
      ExpectWithin(r, 0.007, 0.6);
    }
  }
  const fs::path venice = fs::path(HDGLTF_CORPUS_DIR) / "env" / "venice.exr";
  if (!fs::exists(venice)) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  auto v = harness::LoadHarnessEnvironment("venice", venice.string());
  ASSERT_TRUE(v) << v.error().ToString();
  auto rows = Harness().Run(*v, materials);
  ASSERT_TRUE(rows) << rows.error().ToString();
  for (const auto& r : *rows) {
    std::printf("sheen exact: %s / %s: mean %.4f, MAD %.2f/255\n", r.environment.c_str(), r.material.c_str(), r.fast.meanRatio, r.fast.madCompat);
    ExpectWithin(r, 0.01, 1.5);
  }
}

// What the base keeps under a sheen is 1 - m max(E(N.V), E(N.L)) of each direction's light. The
// environment's diffuse took it as the cosine-weighted mean (the table's G) times the
// irradiance: exact in the furnace, but where the light comes from matters (grazing light
// keeps less). Now the sheen lobe's own samples weigh it by the light they see, against the
// same samples' mean in a uniform light (so the furnace stays exact). Under city, where it
// mattered most, here (64^2, 4x as rendered): velvet r0.30 and r0.80 read 1.0254 (MAD
// 1.50/255) and 1.0225 (1.66/255) of exact before, 1.0099 (0.64) and 1.0108 (0.98) with it
// at 32 samples, 1.0094 (0.54) and 1.0093 (0.71) at 64 (the default since).
TEST(ExactIbl, TheBaseUnderASheenKeepsWhatEachDirectionLeaves) {
  ExpectAsRenderedUnder("sheen base exact", "city", "env/city.exr", {Find("velvet sheen r0.30"), Find("velvet sheen r0.80")}, 0.012, 1.0);
}

// A lobe of alpha 0.04 (specular-glossiness gold r0.20) against warehouse's windows, as
// rendered: until session 30 it took a third of each extended light as one blob widened by
// the whole window's spread (the parts only from alpha 0.05); now in parts from 0.03. Here
// (64^2, 4x): 1.0081 of exact (MAD 0.77/255) before, 1.0031 (0.55) now.
TEST(ExactIbl, ALobeWiderThanACubeTexelSeesTheWindowsInParts) {
  ExpectAsRenderedUnder("lobe in parts exact", "warehouse", "env/warehouse.exr", {Find("specgloss gold r0.20")}, 0.006, 1.0);
}

// KHR_materials_pbrSpecularGlossiness, written as the extension and rendered through its
// translation: dielectrics of a colored F0 (a tinted specular over blue, and the workflow's
// "metal", gold F0 without diffuse), against the exact integral of the inputs it defines. Their
// specular is most of their light, so the fast path samples its lobe as it does a metal's: the
// split sum (what a dielectric got before) misses each HDRI bound of 2/255 (MAD 2.9-5.0/255,
// gold under royal_esplanade +2.5 %, when the lights' threshold was 16 times the mean; at 8,
// 2.3-4.3/255).
TEST(ExactIbl, SpecularGlossinessMatchesTheExactIntegral) {
  const std::vector<gl::exact::Material> materials = {Find("specgloss tinted r0.30"), Find("specgloss gold r0.20")};
  std::vector<harness::HarnessEnvironment> envs;
  ASSERT_NO_FATAL_FAILURE(FurnaceVeniceAndRoyal(envs));
  harness::ExactHarness splitSum;
  MakeHarness(splitSum, 0);
  int misses = 0, real = 0;
  for (const auto& env : envs) {
    auto rows = Harness().Run(env, materials);
    auto old = splitSum.Run(env, materials);
    ASSERT_TRUE(rows && old) << (rows ? old.error().ToString() : rows.error().ToString());
    for (std::size_t k = 0; k < rows->size(); ++k) {
      const auto& r = (*rows)[k];
      const auto& e = (*old)[k].fast;
      std::printf("specgloss exact: %s / %s: mean %.4f, MAD %.2f/255 (split sum %.4f, %.2f)\n", r.environment.c_str(),
                  r.material.c_str(), r.fast.meanRatio, r.fast.madCompat, e.meanRatio, e.madCompat);
      if (!env.real) {
        ExpectWithin(r, 0.003, 0.1);
        continue;
      }
      ExpectWithin(r, 0.01, 2.0);
      ++real;
      if (std::abs(e.meanRatio - 1.0) > 0.01 || e.madCompat > 2.0) ++misses;
    }
  }
  EXPECT_EQ(misses, real) << "the split sum should miss every HDRI bound here";
}

// KHR_materials_iridescence against the exact integral of the film's BRDF (its Fresnel at each
// direction's V.H): a soap-like film over a dark dielectric and a film of IOR 1.8 over a glossy
// metal. The fast path samples their lobes per pixel with the film's Fresnel per sample, and
// the dielectric's diffuse keeps 1 - the film's mean loss. The film ignored (the fast path
// rendering the base alone) misses by MAD 5.6-12.7/255 and up to +57 % in the mean (128^2,
// 4x MSAA; 7.4-12.7/255 in this test); see
// docs/rendering.md#iridescence.
TEST(ExactIbl, IridescenceMatchesTheExactIntegral) {
  // The glossy metal's lobe at one sample per pixel is the noisier (as metal r0.10's).
  ExpectUnderFurnaceVeniceAndRoyal("iridescence", {Find("iridescent dielectric r0.30"), Find("iridescent metal r0.20")},
                                   [](bool real, bool metal) { return real ? Bounds{0.01, metal ? 3.0 : 1.0} : Bounds{0.003, 0.3}; });
}

// KHR_materials_anisotropy against the exact integral of the anisotropic GGX lobe (the
// sphere's tangent is its UV's u direction, which the renderer derives from TEXCOORD_0): a
// brushed metal along the tangent and across it, and a dielectric rotated 0.5 rad toward the
// bitangent. The fast path samples the anisotropic lobe per pixel (visible normals of the
// stretched lobe). The lobe rendered isotropic (measured by disabling it) is 36-40 % bright on
// the metal and 5 % on the dielectric (MAD 16-27 and 2.2-3.9/255); see
// docs/rendering.md#anisotropy.
TEST(ExactIbl, AnisotropyMatchesTheExactIntegral) {
  // At one sample per pixel a glossy metal's lobe over an HDRI is the noisy case (metal r0.30
  // measures 5.1/255 there in the full report, and a sun's glint moves metal r0.10's mean 2 %;
  // 4x MSAA halves it).
  ExpectUnderFurnaceVeniceAndRoyal(
      "anisotropy", {Find("brushed metal r0.30"), Find("brushed metal r0.30 rotated 90"), Find("anisotropic dielectric r0.40")},
      [](bool real, bool metal) { return real ? Bounds{metal ? 0.02 : 0.01, metal ? 6.0 : 0.6} : Bounds{0.008, metal ? 0.8 : 0.2}; });
}

// KHR_materials_transmission (thin-walled) against the exact integral of the BTDF over the
// environment behind the sphere's surface: clear glass, smooth and at roughness 0.2 (its lobe
// sampled per pixel, mirrored through the surface), and a frosted tinted glass at
// transmission 0.6. Transmission ignored, the spheres render as white or tinted dielectrics;
// see docs/rendering.md#transmission.
TEST(ExactIbl, TransmissionMatchesTheExactIntegral) {
  ExpectUnderFurnaceVeniceAndRoyal("transmission",
                                   {Find("thin glass r0.00"), Find("thin glass r0.20"), Find("frosted tinted glass r0.50")},
                                   [](bool real, bool) { return real ? Bounds{0.03, 3.5} : Bounds{0.003, 0.3}; });
}

namespace {
// The solid glass spheres under the white furnace, venice and royal_esplanade (64², one
// sample per pixel), with the reference mode at `samples`, tracing volumes or not.
void ForEachVolumeCase(int samples, bool traced, const std::function<void(const harness::HarnessEnvironment&, const harness::CaseResult&)>& check) {
  harness::ExactHarness h;
  harness::HarnessOptions o;
  o.size = 64;
  o.stride = 3;
  o.referenceSamples = samples;
  o.referenceTracesVolumes = traced;
  o.registry = &test::BuildRegistry();
  auto ok = h.Init(o);
  ASSERT_TRUE(ok) << ok.error().ToString();
  std::vector<harness::HarnessEnvironment> envs;
  ASSERT_NO_FATAL_FAILURE(FurnaceVeniceAndRoyal(envs));
  for (const auto& env : envs) {
    auto rows = h.Run(env, {Find("solid glass r0.00"), Find("solid blue glass r0.00")});
    ASSERT_TRUE(rows) << rows.error().ToString();
    for (const auto& r : *rows) {
      ASSERT_TRUE(r.hasReference);
      check(env, r);
    }
  }
}
}  // namespace

// KHR_materials_volume, the reference mode against the truth: it traces the light through the
// sphere's own mesh (refraction at entry and exit, internal reflections, Beer-Lambert per
// chord), where the exact harness traces the analytic sphere. Before the trace the reference
// read the screen-space model, 0.35-1.98 of exact in the mean here (MAD 50-73/255); see
// docs/rendering.md#transmission. The smooth glass's lobe is taken as a delta and the
// samples at the pixel centres (the harness's), so what remains is the exits' sampling noise.
TEST(ExactIbl, VolumeReferenceTracesTheMeshToTheExactAnswer) {
  ForEachVolumeCase(48, true, [](const harness::HarnessEnvironment& env, const harness::CaseResult& r) {
    std::printf("volume traced: %s / %s: reference %.4f of exact (MAD %.2f/255), fast %.4f (MAD %.2f/255)\n", r.environment.c_str(),
                r.material.c_str(), r.reference.meanRatio, r.reference.madCompat, r.fast.meanRatio, r.fast.madCompat);
    EXPECT_NEAR(r.reference.meanRatio, 1.0, 0.01) << r.environment << " / " << r.material;
    // The per-pixel distance is the reference's noise at 48 samples (0-0.7/255 in the
    // furnace, 2.2-3.9/255 under venice measured), not a shift: the screen-space model is
    // 36-73/255 away.
    EXPECT_LT(r.reference.madCompat, env.real ? 6.0 : 1.5) << r.environment << " / " << r.material;
    if (!env.real && r.material == "solid glass r0.00") {
      EXPECT_NEAR(r.fast.meanRatio, 1.0, 0.003);
    }
  });
}

// The fast path's screen-space volume model (the light read along the eye's ray to the exit
// point of the refracted path) against the reference mode integrating the same model
// (render setting referenceTracesVolumes off): they agree on solid glass spheres (both take
// the smooth lobe in its one direction: measured within 0.01 % in the mean), so the gap to the
// traced reference above is the model's, not its implementation's.
TEST(ExactIbl, VolumeFastPathAndTheScreenSpaceReferenceIntegrateOneModel) {
  ForEachVolumeCase(16, false, [](const harness::HarnessEnvironment&, const harness::CaseResult& r) {
    const double ratio = r.fast.meanRatio / r.reference.meanRatio;
    std::printf("volume screen-space: %s / %s: fast %.4f, reference %.4f of exact; fast / reference %.4f\n", r.environment.c_str(),
                r.material.c_str(), r.fast.meanRatio, r.reference.meanRatio, ratio);
    EXPECT_NEAR(ratio, 1.0, 0.005) << r.environment << " / " << r.material;
  });
}

// Shaded per MSAA sample (as `hdgltf render` does by default), the fast path's pixel is the
// mean of its samples, so the exact answer it is held to is the mean over the driver's sample
// positions (render stat samplePositions), not the value at the pixel centre: a glossy lobe's
// reflection of a sharp environment moves across a pixel. Held to the centres (before the
// harness read the positions), the same renders measured metal r0.05 14.49/255 and r0.10
// 8.66/255 (1.98 and 0.94 against the sample positions).
TEST(ExactIbl, ShadedPerSampleIsHeldToTheMeanOverTheSamplePositions) {
  harness::ExactHarness h;
  MakeHarness(h, 64, 4);
  // A checkerboard sky: 16 x 8 cells of 0.2 and 2.0, edges a pixel's footprint crosses.
  harness::HarnessEnvironment checker;
  checker.name = "checker";
  checker.image.width = 256;
  checker.image.height = 128;
  checker.image.rgb.resize(256 * 128 * 3);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 256; ++x) {
      const float v = ((x / 16 + y / 16) % 2) ? 2.0f : 0.2f;
      for (int c = 0; c < 3; ++c) checker.image.rgb[(std::size_t(y) * 256 + x) * 3 + c] = v;
    }
  }
  auto rows = h.Run(checker, {Find("metal r0.05"), Find("metal r0.10")});
  ASSERT_TRUE(rows) << rows.error().ToString();
  for (const auto& r : *rows) {
    std::printf("per sample exact: %s / %s: %d points, mean %.4f, MAD %.2f/255\n", r.environment.c_str(), r.material.c_str(), r.exactPoints, r.fast.meanRatio, r.fast.madCompat);
    EXPECT_EQ(r.exactPoints, 4);
    ExpectWithin(r, 0.005, r.material == "metal r0.05" ? 3.0 : 1.5);
  }
}

// The exact-integral evaluator (render/gl/exactIntegral.h) checked against closed forms and
// converged integrals, and the energy-exact environment resampling (environmentCube.h): the
// ground truth of the IBL accuracy tests has to be right before it judges anything.
#include "exactIntegral.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "environmentCube.h"
#include "ibl.h"

using namespace hdgltf;
using namespace hdgltf::gl;

namespace {

constexpr double kPi = 3.14159265358979323846;

glm::dvec3 ViewAt(double NdotV) { return {std::sqrt(1.0 - NdotV * NdotV), 0.0, NdotV}; }

double EquirectEnergy(const exact::EquirectImage& img, int channel) {
  double e = 0.0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) e += img.rgb[(std::size_t(y) * img.width + x) * 3 + channel] * exact::TexelSolidAngle(y, img.width, img.height);
  }
  return e;
}

// The energy a bilinear lookup of the level integrates to: radiance x coverage.
double CubeEnergy(const CubeLevels& c, int level, int channel) {
  double e = 0.0;
  for (std::size_t f = 0; f < 6; ++f) {
    const auto& texels = c.levels[std::size_t(level)][f];
    for (std::size_t k = 0; k < texels.size(); ++k) e += double(texels[k][channel]) * c.coverage[std::size_t(level)][f][k];
  }
  return e;
}

}  // namespace

TEST(ExactIntegral, TexelSolidAnglesCoverTheSphere) {
  double sum = 0.0;
  for (int y = 0; y < 64; ++y) sum += 128 * exact::TexelSolidAngle(y, 128, 64);
  EXPECT_NEAR(sum, 4.0 * kPi, 1e-9);
  double cube = 0.0;
  for (int j = 0; j < 16; ++j) {
    for (int i = 0; i < 16; ++i) cube += 6 * CubeTexelSolidAngle(i, j, 16);
  }
  EXPECT_NEAR(cube, 4.0 * kPi, 1e-9);
}

TEST(ExactIntegral, UniformFurnaceGivesTheDirectionalAlbedo) {
  // Under unit radiance the outgoing radiance is the BRDF's directional albedo: 1 for a white
  // Lambert surface, A + B of the converged split-sum integral for a white metal (F = 1).
  const exact::ExactIntegrator furnace(exact::MakeUniformEnvironment(512, 256, glm::vec3(1.0f)), exact::WorldToImage(-90.0));
  const glm::dvec3 n(0.0, 0.0, 1.0);
  exact::Material lambert;
  lambert.specularWeight = 0.0;
  EXPECT_NEAR(furnace.Radiance(lambert, n, ViewAt(0.6)).x, 1.0, 2e-4);
  for (double r : {0.05, 0.3, 1.0}) {
    for (double mu : {0.3, 0.7, 1.0}) {
      exact::Material metal;
      metal.metallic = 1.0;
      metal.roughness = r;
      const glm::dvec2 ab = IntegrateBrdfLut(mu, r, 1 << 16);
      EXPECT_NEAR(furnace.Radiance(metal, n, ViewAt(mu)).x, ab.x + ab.y, 3e-3 * (ab.x + ab.y)) << "roughness " << r << ", N.V " << mu;
    }
  }
}

TEST(ExactIntegral, MirrorReflectsTheRadianceInTheReflectionDirection) {
  const exact::EquirectImage g = exact::MakeGradientEnvironment(256, 128, glm::vec3(2.0f), glm::vec3(0.0f));
  const exact::ExactIntegrator exact(g, exact::WorldToImage(-90.0));
  exact::Material mirror;
  mirror.metallic = 1.0;
  mirror.roughness = 0.0;
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.0, 1.0, 1.0)), v(0.0, 0.0, 1.0);
  const glm::dvec3 r = 2.0 * glm::dot(n, v) * n - v;  // straight up: the gradient's top, 2
  EXPECT_NEAR(exact.Radiance(mirror, n, v).x, exact.Lookup(r).x, 1e-12);
  EXPECT_NEAR(exact.Lookup(r).x, 2.0, 0.02);
}

namespace {
// Material `m` integrated alone against the same material as element `at` of `beside`, for
// views of the glint of a sun at u 0.75, 45 degrees from the zenith (normals offset from its
// half vector by `offsets`): each pair within `relative` of the larger plus `absolute`, and at
// least three of the views brighter than `seen` alone.
void ExpectAloneAsBeside(const exact::ExactIntegrator& sun, const exact::Material& m, const std::vector<exact::Material>& beside,
                         std::size_t at, std::initializer_list<double> offsets, double relative, double absolute, double seen) {
  const glm::dvec3 d(0.0, std::sqrt(0.5), std::sqrt(0.5)), v(0.0, 0.0, 1.0);
  int compared = 0;
  for (double off : offsets) {
    const glm::dvec3 n = glm::normalize(d + v + glm::dvec3(off, 0.5 * off, 0.0));
    const double alone = sun.Radiance(std::vector<exact::Material>{m}, n, v, glm::dvec3(1.0, 0.0, 0.0))[0].x;
    const double next = sun.Radiance(beside, n, v, glm::dvec3(1.0, 0.0, 0.0))[at].x;
    EXPECT_NEAR(alone, next, relative * std::max(alone, next) + absolute) << "offset " << off;
    compared += alone > seen;
  }
  EXPECT_GE(compared, 3);  // the views do see the glint
}
}  // namespace

// Texels wide against the narrowest lobe are integrated over sub-grids; a clear coat's lobe
// counts among them. Until session 30 only the base's roughness did, so a glossy coat over a
// rough base was integrated at the texels' centres unless another, narrower material shared
// the call: the coat alone under warehouse read 1.0152 of "exact" as rendered, 1.0118 beside
// the coated metal (whose base is r0.10).
TEST(ExactIntegral, AGlossyCoatsLobeIsIntegratedAsFinelyAsAnyOther) {
  const exact::ExactIntegrator sun(exact::MakeSunEnvironment(512, 256, glm::vec3(0.0f), 45.0, 0.75, 2, glm::vec3(100.0f)),
                                   exact::WorldToImage(-90.0));
  exact::Material coat;
  coat.baseColor = {0.0, 0.0, 0.0};
  coat.specularWeight = 0.0;
  coat.clearcoat = 1.0;
  coat.clearcoatRoughness = 0.1;
  exact::Material narrow;
  narrow.metallic = 1.0;
  narrow.roughness = 0.1;
  ExpectAloneAsBeside(sun, coat, {coat, narrow}, 0, {0.0, 0.004, 0.008, 0.012, 0.02}, 1e-3, 1e-9, 1e-3);
}

// Each material's texels are subdivided for its own lobe: its answer does not depend on the
// materials integrated beside it. Until session 32 the narrowest lobe of the call decided for
// all; a 1024 x 512 image's texels are 0.3 of metal r0.10's lobe wide, too few to subdivide
// alone, so its exact answer under royal_esplanade read 0.37 % lower alone than beside r0.05.
TEST(ExactIntegral, AMaterialsAnswerDoesNotDependOnTheOthersBesideIt) {
  const exact::ExactIntegrator sun(exact::MakeSunEnvironment(1024, 512, glm::vec3(0.2f), 45.0, 0.75, 3, glm::vec3(200.0f)),
                                   exact::WorldToImage(-90.0));
  exact::Material glossy, narrow;
  glossy.metallic = narrow.metallic = 1.0;
  glossy.roughness = 0.1;
  narrow.roughness = 0.05;
  ExpectAloneAsBeside(sun, glossy, {narrow, glossy}, 1, {0.0, 0.006, 0.012, 0.02, 0.04}, 1e-9, 0.0, 0.5);
}

TEST(ExactIntegral, WorldToImageMatchesTheRendererOrientation) {
  // The renderer's EnvironmentRotation turns world directions about +Y by (degrees + 90):
  // -90 reads the image unrotated, 0 takes world +X to the image's -Z.
  const glm::dmat3 id = exact::WorldToImage(-90.0);
  EXPECT_NEAR(glm::length(id * glm::dvec3(1, 2, 3) - glm::dvec3(1, 2, 3)), 0.0, 1e-12);
  const glm::dvec3 e = exact::WorldToImage(0.0) * glm::dvec3(1.0, 0.0, 0.0);
  EXPECT_NEAR(e.x, 0.0, 1e-12);
  EXPECT_NEAR(e.z, -1.0, 1e-12);
}

TEST(EnvironmentCube, ResamplingKeepsEnergyAndUniformity) {
  // A uniform image gives a uniform cube; a one-texel sun keeps its energy at every level
  // wherever it falls (a point-sampled resampling hits it in 0, 1 or several texels).
  const exact::EquirectImage u = exact::MakeUniformEnvironment(256, 128, glm::vec3(0.5f));
  const CubeLevels uc = ResampleEquirectToCube(u.rgb.data(), u.width, u.height, 32);
  for (const auto& level : uc.levels) {
    for (const auto& face : level) {
      for (const glm::vec4& t : face) ASSERT_NEAR(t.r, 0.5f, 1e-5f);
    }
  }
  // Coverage is a solid angle: all of it is the sphere, each texel's close to its own (11 %
  // more at the face corners, where the bilinear footprint folds back into the face).
  double sphere = 0.0;
  for (std::size_t f = 0; f < 6; ++f) {
    for (int j = 0; j < 32; ++j) {
      for (int i = 0; i < 32; ++i) {
        const double c = uc.coverage[0][f][std::size_t(j) * 32 + i];
        sphere += c;
        ASSERT_NEAR(c / CubeTexelSolidAngle(i, j, 32), 1.0, 0.15) << "face " << f << " texel " << i << ", " << j;
      }
    }
  }
  EXPECT_NEAR(sphere, 4.0 * kPi, 1e-3);
  for (double theta : {3.0, 23.0, 45.0, 88.0, 170.0}) {
    for (double x : {0.13, 0.5, 0.77}) {
      const exact::EquirectImage sun = exact::MakeSunEnvironment(512, 256, glm::vec3(0.0f), theta, x, 1, glm::vec3(1000.0f));
      const double e = EquirectEnergy(sun, 0);
      const CubeLevels c = ResampleEquirectToCube(sun.rgb.data(), sun.width, sun.height, 64);
      for (int level : {0, 3, 6}) {
        EXPECT_NEAR(CubeEnergy(c, level, 0) / e, 1.0, 1e-4) << "sun at " << theta << " degrees, u " << x << ", level " << level;
      }
    }
  }
}

TEST(EnvironmentCube, LightsAndWhatRemainsAreTheWholeImage) {
  exact::EquirectImage img = exact::MakeSunEnvironment(1024, 512, glm::vec3(0.3f, 0.4f, 0.5f), 23.0, 0.3, 6, glm::vec3(40000.0f, 30000.0f, 20000.0f));
  const double total = EquirectEnergy(img, 0);
  std::vector<EnvironmentLight> lights = ExtractEnvironmentLights(img.rgb, img.width, img.height, 16);
  ASSERT_FALSE(lights.empty());
  double lightEnergy = 0.0;
  for (const EnvironmentLight& l : lights) {
    lightEnergy += l.energy.r;
    // Every light sits on the sun (23 degrees from +Y) and is narrow.
    EXPECT_NEAR(std::acos(double(l.direction.y)) * 180.0 / kPi, 23.0, 1.5);
    EXPECT_GT(l.spreadAlpha, 0.0f);
    EXPECT_LT(l.spreadAlpha, 0.02f);
  }
  EXPECT_NEAR((lightEnergy + EquirectEnergy(img, 0)) / total, 1.0, 1e-5);
  // The whole sun went into lights: nothing brighter than the sky remains.
  float brightest = 0.0f;
  for (std::size_t p = 0; p < img.rgb.size(); p += 3) brightest = std::max(brightest, img.rgb[p]);
  EXPECT_LE(brightest, 0.3f + 1e-6f);
  // A uniform sky has no light to take out.
  exact::EquirectImage flat = exact::MakeUniformEnvironment(256, 128, glm::vec3(1.0f));
  EXPECT_TRUE(ExtractEnvironmentLights(flat.rgb, flat.width, flat.height, 16).empty());
  EXPECT_TRUE(ExtractEnvironmentLights(flat.rgb, flat.width, flat.height, 16, 16.0, nullptr, nullptr, 64).empty());
}

TEST(EnvironmentCube, ALightTakesItsHaloOutToTwiceTheClusterRadius) {
  // A lamp of 3 x 3 texels with a glow along its row: 5 texels tall, 60 long (about 40 degrees
  // at 40 degrees from +Y), too dim to start a light (under `contrast` times the mean), over a
  // quarter of it. The glow joins the lamp's light out to kLightHaloDegrees from its first
  // block, ring by ring of touching blocks; the rest stays in the image, and so does a glow as
  // bright that touches no light.
  const int w = 512, h = 256;
  const glm::vec3 sky(0.3f), glow(12.0f);
  auto make = [&](int gap) {
    exact::EquirectImage img = exact::MakeSunEnvironment(w, h, sky, 40.0, 0.3, 3, glm::vec3(20000.0f));
    const int cy = int(std::floor(40.0 / 180.0 * h)), cx = int(std::floor(0.3 * w));
    for (int y = cy - 2; y <= cy + 2; ++y) {
      for (int x = cx + 2 + gap; x < cx + 62 + gap; ++x) {
        for (int c = 0; c < 3; ++c) img.rgb[(std::size_t(y) * w + x) * 3 + c] = glow[c];
      }
    }
    return std::make_pair(img, cx);
  };
  auto [img, cx] = make(0);
  const int cy = int(std::floor(40.0 / 180.0 * h));
  const double total = EquirectEnergy(img, 0);
  const std::vector<EnvironmentLight> lights = ExtractEnvironmentLights(img.rgb, w, h, 16);
  ASSERT_EQ(lights.size(), 1u);
  EXPECT_NEAR((lights[0].energy.r + EquirectEnergy(img, 0)) / total, 1.0, 1e-5);
  // Texel x along the glow's middle row is this far from the lamp (same row, so only the
  // difference in longitude counts).
  auto degreesFromLamp = [&](int x) {
    const double theta = kPi * (cy + 0.5) / h, dphi = 2.0 * kPi * (x - cx) / w;
    const double c = std::cos(theta) * std::cos(theta) + std::sin(theta) * std::sin(theta) * std::cos(dphi);
    return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
  };
  int taken = 0, kept = 0;
  for (int x = cx + 2; x < cx + 62; ++x) {
    const float v = img.rgb[(std::size_t(cy) * w + x) * 3];
    const double d = degreesFromLamp(x);
    if (d < kLightHaloDegrees - 2.0) {
      EXPECT_EQ(v, 0.0f) << "glow texel " << d << " degrees from the lamp is in its light";
      ++taken;
    } else if (d > kLightHaloDegrees + 3.0) {
      EXPECT_EQ(v, glow.r) << "glow texel " << d << " degrees from the lamp stays";
      ++kept;
    }
  }
  EXPECT_GT(taken, 8);
  EXPECT_GT(kept, 20);
  // The glow moved the light's centroid by little: the lamp holds nearly all its energy.
  const double lampTheta = kPi * (cy + 0.5) / h, lampPhi = ((cx + 0.5) / w - 0.5) * 2.0 * kPi;
  const glm::dvec3 lampDir(std::sin(lampTheta) * std::cos(lampPhi), std::cos(lampTheta), std::sin(lampTheta) * std::sin(lampPhi));
  EXPECT_LT(std::acos(std::clamp(glm::dot(glm::dvec3(lights[0].direction), lampDir), -1.0, 1.0)) * 180.0 / kPi, 0.5);
  // Two blocks of sky between them: the glow touches no light and stays whole.
  auto [apart, cx2] = make(4);
  const double apartTotal = EquirectEnergy(apart, 0);
  const std::vector<EnvironmentLight> one = ExtractEnvironmentLights(apart.rgb, w, h, 16);
  ASSERT_EQ(one.size(), 1u);
  for (int x = cx2 + 6; x < cx2 + 66; ++x) EXPECT_EQ(apart.rgb[(std::size_t(cy) * w + x) * 3], glow.r);
  EXPECT_NEAR((one[0].energy.r + EquirectEnergy(apart, 0)) / apartTotal, 1.0, 1e-5);
}

TEST(EnvironmentCube, ExtendedLightsAreClusteredAndKeptInTheCubesAlpha) {
  // A panel about 8 degrees across (12 texels of 512 x 256: 36 blocks) becomes a few lights,
  // each of blocks within kLightClusterDegrees of its first; they are extended, and their
  // texels' luminance is the `extended` image, which the cube resamples into A.
  exact::EquirectImage img = exact::MakeSunEnvironment(512, 256, glm::vec3(0.2f, 0.25f, 0.3f), 50.0, 0.4, 12, glm::vec3(300.0f, 200.0f, 100.0f));
  const double total = EquirectEnergy(img, 1);
  std::vector<float> extended;
  const std::vector<EnvironmentLight> lights = ExtractEnvironmentLights(img.rgb, img.width, img.height, 16, 16.0, &extended);
  ASSERT_EQ(extended.size(), std::size_t(img.width) * img.height);
  ASSERT_FALSE(lights.empty());
  EXPECT_LE(lights.size(), 8u) << "36 blocks in a few lights, not one light a block";
  double lightEnergy = 0.0, extendedEnergy = 0.0, extendedLuminance = 0.0;
  for (const EnvironmentLight& l : lights) {
    lightEnergy += l.energy.g;
    EXPECT_NEAR(std::acos(double(l.direction.y)) * 180.0 / kPi, 50.0, 6.0);
    EXPECT_EQ(l.extended, l.spreadAlpha > kExtendedLightSpread);
    if (!l.extended) continue;
    extendedEnergy += l.energy.g;
    extendedLuminance += 0.2126 * l.energy.r + 0.7152 * l.energy.g + 0.0722 * l.energy.b;
  }
  EXPECT_NEAR((lightEnergy + EquirectEnergy(img, 1)) / total, 1.0, 1e-5);
  EXPECT_GT(extendedEnergy, 0.75 * lightEnergy) << "most of the panel is in extended lights";
  double imageLuminance = 0.0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) imageLuminance += extended[std::size_t(y) * img.width + x] * exact::TexelSolidAngle(y, img.width, img.height);
  }
  EXPECT_NEAR(imageLuminance / extendedLuminance, 1.0, 1e-5);
  // A is resampled as energy-exactly as RGB, at every level; RGB is as without it.
  const CubeLevels with = ResampleEquirectToCube(img.rgb.data(), img.width, img.height, 64, extended.data());
  const CubeLevels without = ResampleEquirectToCube(img.rgb.data(), img.width, img.height, 64);
  for (int level : {0, 3, 6}) {
    EXPECT_NEAR(CubeEnergy(with, level, 3) / imageLuminance, 1.0, 1e-4) << "level " << level;
    EXPECT_NEAR(CubeEnergy(with, level, 1), CubeEnergy(without, level, 1), 1e-6 * total) << "level " << level;
  }
  // A sun of one texel is a compact light: no A.
  exact::EquirectImage sun = exact::MakeSunEnvironment(512, 256, glm::vec3(0.2f), 30.0, 0.7, 1, glm::vec3(50000.0f));
  const std::vector<EnvironmentLight> one = ExtractEnvironmentLights(sun.rgb, sun.width, sun.height, 16, 16.0, &extended);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_FALSE(one[0].extended);
  EXPECT_TRUE(std::all_of(extended.begin(), extended.end(), [](float v) { return v == 0.0f; }));
}

TEST(EnvironmentCube, ExtendedLightsAreCutIntoPartsOfSmallSpread) {
  // A panel about 8 degrees across and a one-texel sun: with parts asked for, the lights are
  // as without, and after them come the extended lights' parts, cut along their longest axis
  // to a spread of at most kLightPartSpread, each `extended` and `part`, together the extended
  // lights' energy and luminance centroid. The sun, compact, has none; the image keeps what
  // it keeps without parts.
  exact::EquirectImage img = exact::MakeSunEnvironment(512, 256, glm::vec3(0.2f, 0.25f, 0.3f), 50.0, 0.4, 12, glm::vec3(300.0f, 200.0f, 100.0f));
  const exact::EquirectImage sun = exact::MakeSunEnvironment(512, 256, glm::vec3(0.0f), 120.0, 0.8, 1, glm::vec3(50000.0f));
  for (std::size_t p = 0; p < img.rgb.size(); ++p) img.rgb[p] += sun.rgb[p];
  std::vector<float> rgbWhole = img.rgb, rgbParts = img.rgb, extendedWhole, extendedParts;
  const std::vector<EnvironmentLight> whole = ExtractEnvironmentLights(rgbWhole, img.width, img.height, 16, 16.0, &extendedWhole);
  const std::vector<EnvironmentLight> all = ExtractEnvironmentLights(rgbParts, img.width, img.height, 16, 16.0, &extendedParts, nullptr, 48);
  EXPECT_EQ(rgbParts, rgbWhole);
  EXPECT_EQ(extendedParts, extendedWhole);
  ASSERT_GT(all.size(), whole.size());
  glm::dvec3 wholeEnergy(0.0), partsEnergy(0.0), wholeCentroid(0.0), partsCentroid(0.0);
  bool sunFound = false;
  for (std::size_t i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(all[i].energy, whole[i].energy);
    EXPECT_EQ(all[i].direction, whole[i].direction);
    EXPECT_FALSE(all[i].part);
    if (!whole[i].extended) {
      if (std::abs(std::acos(double(whole[i].direction.y)) * 180.0 / kPi - 120.0) < 0.5) sunFound = true;
      continue;
    }
    wholeEnergy += glm::dvec3(whole[i].energy);
    wholeCentroid += double(whole[i].energy.g) * glm::dvec3(whole[i].direction);
  }
  EXPECT_TRUE(sunFound);
  const std::size_t parts = all.size() - whole.size();
  EXPECT_GT(parts, 16u) << "the panel in parts";
  EXPECT_LE(parts, 48u);
  int wide = 0;
  for (std::size_t i = whole.size(); i < all.size(); ++i) {
    EXPECT_TRUE(all[i].part && all[i].extended);
    partsEnergy += glm::dvec3(all[i].energy);
    partsCentroid += double(all[i].energy.g) * glm::dvec3(all[i].direction);
    if (all[i].spreadAlpha > kLightPartSpread) ++wide;
  }
  EXPECT_EQ(wide, 0) << "every part within kLightPartSpread (the parts did not run out)";
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(partsEnergy[k] / wholeEnergy[k], 1.0, 1e-5);
  // Each part's direction is its own centroid, so their energy-weighted sum (the panel's
  // first moment) is nearly the lights' it was cut from (unit directions: up to the parts'
  // curvature, a spread squared).
  EXPECT_LT(glm::length(partsCentroid - wholeCentroid) / glm::length(wholeCentroid), 1e-3);
  // Parts run out: the lights, then maxParts parts.
  std::vector<float> few = img.rgb;
  EXPECT_EQ(ExtractEnvironmentLights(few, img.width, img.height, 16, 16.0, nullptr, nullptr, 12).size(), whole.size() + 12);
}

TEST(EnvironmentCube, PatchesKeepEnergyAtTheirCentroids) {
  const exact::EquirectImage sun = exact::MakeSunEnvironment(512, 256, glm::vec3(0.0f), 40.0, 0.6, 2, glm::vec3(500.0f));
  const std::vector<EnvironmentPatch> p = EnvironmentPatches(sun.rgb.data(), sun.width, sun.height, 64, 32);
  double e = 0.0, omega = 0.0;
  glm::dvec3 dir(0.0);
  for (const EnvironmentPatch& q : p) {
    e += q.energy.r;
    omega += q.energy.a;
    if (q.energy.r > 0.0f) dir = glm::dvec3(q.direction);
  }
  EXPECT_NEAR(e / EquirectEnergy(sun, 0), 1.0, 1e-5);
  EXPECT_NEAR(omega, 4.0 * kPi, 1e-4);
  EXPECT_NEAR(std::acos(dir.y) * 180.0 / kPi, 40.0, 0.5);  // the centroid, not the cell centre
}

// Lighting, image-based lighting, the reference mode, MSAA and cameras, checked on scenes
// generated here, by measuring the rendered pixels (no baselines: each test states what the
// physics or the contract requires).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>

#include <OpenImageIO/imageio.h>

#include "../support/renderHelpers.h"
#include "gltfWriter.h"
#include "host.h"
#include "renderMetrics.h"

using namespace hdgltf;
using test::BuildRegistry;
using test::FromWriter;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct Rendered {
  cli::Frame frame;
  const std::vector<float>& Aov(const std::string& name) const {
    for (const auto& a : frame.aovs) {
      if (a.name == name) return a.pixels;
    }
    static const std::vector<float> none;
    ADD_FAILURE() << "no AOV " << name;
    return none;
  }
  // Linear color at pixel (x, y), top row 0.
  glm::vec3 Color(int x, int y) const {
    const auto& c = Aov("color");
    const std::size_t i = (std::size_t(y) * frame.width + x) * 4;
    return {c[i], c[i + 1], c[i + 2]};
  }
  float Id(int x, int y) const { return Aov("primId")[std::size_t(y) * frame.width + x]; }
};

Rendered RenderScene(const SceneSource& source, cli::RenderOptions o) {
  cli::Host host(BuildRegistry());
  Rendered r;
  auto ok = host.Open(source, {});
  EXPECT_TRUE(ok) << (ok ? "" : ok.error().ToString());
  if (!ok || !host.CreateRenderer()) return r;
  if (o.aovs == std::vector<std::string>{"color"}) o.aovs = {"color", "primId"};
  auto frame = host.Render(o);
  EXPECT_TRUE(frame) << (frame ? "" : frame.error().ToString());
  if (frame) r.frame = std::move(*frame);
  return r;
}
Rendered RenderScene(const scenegen::GltfWriter& w, cli::RenderOptions o) { return RenderScene(FromWriter(w, "scene"), std::move(o)); }

cli::RenderOptions Options(int w, int h) {
  cli::RenderOptions o;
  o.width = w;
  o.height = h;
  o.displayColor = true;
  return o;
}

// An equirect environment file: `texel(u, v)` gives linear RGB (v = 0 the top row).
template <class F>
std::string WriteEnvironment(const std::string& name, int w, int h, F texel) {
  const fs::path dir = fs::temp_directory_path() / "hdgltf-lighting-test";
  fs::create_directories(dir);
  const std::string path = (dir / (name + ".exr")).string();
  std::vector<float> px(std::size_t(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::vec3 c = texel((x + 0.5) / w, (y + 0.5) / h);
      for (int k = 0; k < 3; ++k) px[(std::size_t(y) * w + x) * 3 + k] = c[k];
    }
  }
  auto out = OIIO::ImageOutput::create(path);
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::FLOAT);
  EXPECT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()) && out->close());
  return path;
}

// A sphere (radius 1 at the origin) with `material`, seen by an orbit camera from +Z.
scenegen::GltfWriter SphereScene(const json& material) {
  scenegen::GltfWriter w;
  json node;
  node["name"] = "sphere";
  node["mesh"] = w.AddMesh(w.AddGeometry(scenegen::MakeUvSphere(64, 32, 1.0f)), w.AddMaterial(material));
  w.AddRootNode(node);
  return w;
}

json Pbr(glm::vec3 base, double metallic, double roughness) {
  json pbr;
  pbr["baseColorFactor"] = {base.r, base.g, base.b, 1.0};
  pbr["metallicFactor"] = metallic;
  pbr["roughnessFactor"] = roughness;
  json m;
  m["pbrMetallicRoughness"] = pbr;
  return m;
}

cli::RenderOptions FrontView(int size) {
  cli::RenderOptions o = Options(size, size);
  o.orbit = glm::dvec3(0.0, 90.0, 4.0);
  o.target = glm::dvec3(0.0);
  o.yfovDegrees = 40.0;
  return o;
}

// A ground plane (y = 0, 8 x 8) seen from straight above, lit by one light node.
scenegen::GltfWriter GroundWithLight(const json& light, const json& lightNode) {
  scenegen::GltfWriter w = SphereScene(Pbr({0.8f, 0.8f, 0.8f}, 0.0, 1.0));
  w.Json()["nodes"][0]["mesh"] = w.AddMesh(w.AddGeometry(scenegen::MakePlane(8.0f, 1.0f)), 0);
  json n = lightNode;
  n["extensions"]["KHR_lights_punctual"]["light"] = w.AddLight(light);
  w.AddRootNode(n);
  return w;
}

cli::RenderOptions TopView() {
  cli::RenderOptions o = Options(64, 64);
  o.orbit = glm::dvec3(0.0, 0.001, 6.0);  // straight down (phi ~ 0)
  o.target = glm::dvec3(0.0);
  o.yfovDegrees = 60.0;
  o.environmentIntensity = 0.0f;  // the light alone
  o.msaa = 1;
  return o;
}

float Luma(glm::vec3 c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

}  // namespace

TEST(Lighting, DirectionalLightLightsTheWholePlaneEvenly) {
  json light = {{"type", "directional"}, {"intensity", 2.0}};
  json node = {{"rotation", {-0.7071068, 0.0, 0.0, 0.7071068}}};  // -Z to -Y: straight down
  const Rendered r = RenderScene(GroundWithLight(light, node), TopView());
  const float center = Luma(r.Color(32, 32)), corner = Luma(r.Color(4, 4));
  EXPECT_GT(center, 0.3f);
  EXPECT_NEAR(corner / center, 1.0f, 0.05f) << "a directional light has no falloff";
}

TEST(Lighting, PointLightFallsOffAndStopsAtItsRange) {
  json light = {{"type", "point"}, {"intensity", 8.0}, {"range", 2.5}};
  json node = {{"translation", {0.0, 1.0, 0.0}}};
  const Rendered r = RenderScene(GroundWithLight(light, node), TopView());
  const float center = Luma(r.Color(32, 32)), near = Luma(r.Color(32, 40)), corner = Luma(r.Color(3, 3));
  EXPECT_GT(center, 0.5f);
  EXPECT_LT(near, center) << "inverse-square falloff";
  EXPECT_EQ(corner, 0.0f) << "beyond the range the light contributes nothing (KHR_lights_punctual window)";
  EXPECT_EQ(r.Id(3, 3), 0.0f) << "the corner is still the lit plane";
}

TEST(Lighting, SpotLightLightsOnlyInsideItsCone) {
  json light = {{"type", "spot"}, {"intensity", 30.0}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.4}}}};
  json node = {{"translation", {0.0, 3.0, 0.0}}, {"rotation", {-0.7071068, 0.0, 0.0, 0.7071068}}};
  const Rendered r = RenderScene(GroundWithLight(light, node), TopView());
  // The outer cone meets the ground at 3 tan(0.4) = 1.27 units; the view is 6.9 units wide.
  EXPECT_GT(Luma(r.Color(32, 32)), 0.5f);
  EXPECT_EQ(Luma(r.Color(32, 32 + 20)), 0.0f) << "2.2 units out: outside the outer cone";
  EXPECT_GT(Luma(r.Color(32, 32 + 8)), 0.0f) << "0.86 units out: inside the cone";
}

TEST(Lighting, WhiteFurnaceSphereUnderAUniformEnvironment) {
  const std::string env = WriteEnvironment("uniform", 64, 32, [](double, double) { return glm::vec3(1.0f); });
  cli::RenderOptions o = FrontView(64);
  o.environmentMap = env;
  const Rendered r = RenderScene(SphereScene(Pbr(glm::vec3(1.0f), 0.0, 1.0)), o);
  // A white rough dielectric in a unit-radiance furnace returns ~1 (a few % lost to single
  // scattering); the environment is the only light (no default key light with --env).
  const glm::vec3 c = r.Color(32, 32);
  EXPECT_NEAR(c.r, 0.97f, 0.04f);
  EXPECT_NEAR(c.g, c.r, 1e-4f);
  // Intensity scales the radiance exactly.
  o.environmentIntensity = 2.0f;
  const Rendered twice = RenderScene(SphereScene(Pbr(glm::vec3(1.0f), 0.0, 1.0)), o);
  EXPECT_NEAR(twice.Color(32, 32).r, 2.0f * c.r, 1e-3f);
  // IBL off: intensity 0 leaves black (no lights in the scene).
  o.environmentIntensity = 0.0f;
  EXPECT_EQ(RenderScene(SphereScene(Pbr(glm::vec3(1.0f), 0.0, 1.0)), o).Color(32, 32), glm::vec3(0.0f));
}

// A passive surface in a unit furnace reflects at most unit radiance, also a mirror-smooth
// metal seen at grazing angles, where the reference's sample weights are the most extreme.
TEST(Lighting, ReferenceModeReflectsNoMoreThanTheFurnaceRadiance) {
  const std::string env = WriteEnvironment("uniform", 64, 32, [](double, double) { return glm::vec3(1.0f); });
  cli::RenderOptions o = Options(64, 64);
  o.environmentMap = env;
  o.referenceSamples = 64;
  // A mirror-smooth white metal plane seen at grazing angles (1 to 6 degrees).
  scenegen::GltfWriter w = SphereScene(Pbr(glm::vec3(1.0f), 1.0, 0.0));
  w.Json()["nodes"][0]["mesh"] = w.AddMesh(w.AddGeometry(scenegen::MakePlane(60.0f, 1.0f)), 0);
  o.orbit = glm::dvec3(0.0, 87.0, 4.0);
  o.target = glm::dvec3(0.0);
  o.yfovDegrees = 20.0;
  const Rendered r = RenderScene(w, o);
  const std::vector<float>& c = r.Aov("color");
  float brightest = 0.0f;
  for (std::size_t i = 0; i < c.size(); i += 4) brightest = std::max({brightest, c[i], c[i + 1], c[i + 2]});
  EXPECT_GT(brightest, 0.5f);
  EXPECT_LT(brightest, 1.25f) << "Monte Carlo noise allows a little over 1, never a firefly";
  EXPECT_LT(r.frame.referenceNoise, 0.05);
}

// The same bound on DamagedHelmet (normal-mapped, partly mirror-smooth metal). Without the
// BRDF's chi+(H.V) (microfacets facing away from the view reflect nothing, and the visible-
// normal sampling never draws them, so no density balanced their weight) this render had
// pixels of ~1e6 in a unit furnace. Emission adds at most 1.
TEST(Lighting, ReferenceModeHasNoFirefliesOnDamagedHelmet) {
  const std::filesystem::path helmet = std::filesystem::path(HDGLTF_CORPUS_DIR) / "gltf-transform/DamagedHelmet.glb";
  if (!std::filesystem::exists(helmet)) GTEST_SKIP() << "corpus absent: " << helmet;
  cli::RenderOptions o = Options(256, 256);
  o.camera.clear();
  o.environmentMap = WriteEnvironment("uniform_helmet", 64, 32, [](double, double) { return glm::vec3(1.0f); });
  o.referenceSamples = 512;
  SceneSource src;
  src.path = helmet.string();
  const Rendered r = RenderScene(src, o);
  const std::vector<float>& c = r.Aov("color");
  float brightest = 0.0f;
  for (std::size_t i = 0; i < c.size(); i += 4) brightest = std::max({brightest, c[i], c[i + 1], c[i + 2]});
  EXPECT_GT(brightest, 0.5f);
  EXPECT_LT(brightest, 2.5f);
}

TEST(Lighting, EnvironmentRotationTurnsTheEnvironment) {
  // Bright in the image's left half (u < 0.5), dark in the right half.
  const std::string env = WriteEnvironment("halves", 64, 32, [](double u, double) { return glm::vec3(u < 0.5 ? 2.0f : 0.1f); });
  cli::RenderOptions o = FrontView(64);
  o.environmentMap = env;
  auto sides = [&](float rotation) {
    o.environmentRotation = rotation;
    const Rendered r = RenderScene(SphereScene(Pbr(glm::vec3(0.8f), 0.0, 1.0)), o);
    return std::make_pair(Luma(r.Color(16, 32)), Luma(r.Color(47, 32)));
  };
  const auto a = sides(0.0f), b = sides(180.0f);
  EXPECT_GT(std::abs(a.first - a.second), 0.3f) << "the halves light the sphere's sides differently";
  EXPECT_NEAR(a.first, b.second, 0.02f) << "180 degrees swaps them";
  EXPECT_NEAR(a.second, b.first, 0.02f);
}

TEST(Lighting, OcclusionDarkensIndirectLightOnly) {
  scenegen::Rgba8Image black;
  black.width = black.height = 4;
  black.pixels.assign(4 * 4 * 4, 0);
  for (std::size_t i = 3; i < black.pixels.size(); i += 4) black.pixels[i] = 255;
  auto scene = [&](bool occluded) {
    scenegen::GltfWriter w = SphereScene(Pbr(glm::vec3(0.8f), 0.0, 0.5));
    if (occluded) w.Json()["materials"][0]["occlusionTexture"] = {{"index", w.AddTexture(w.AddImage(black, "ao"))}};
    const int light = w.AddLight({{"type", "directional"}, {"intensity", 2.0}});
    w.AddRootNode({{"name", "sun"}, {"extensions", {{"KHR_lights_punctual", {{"light", light}}}}}});  // toward -Z
    return w;
  };
  const std::string env = WriteEnvironment("uniform_occ", 64, 32, [](double, double) { return glm::vec3(1.0f); });
  cli::RenderOptions o = FrontView(64);
  o.environmentMap = env;
  o.environmentIntensity = 0.0f;
  const glm::vec3 directOpen = RenderScene(scene(false), o).Color(32, 32);
  const glm::vec3 directOccluded = RenderScene(scene(true), o).Color(32, 32);
  EXPECT_GT(directOpen.r, 0.1f);
  EXPECT_NEAR(directOccluded.r, directOpen.r, 1e-5f) << "occlusion leaves direct light alone";
  o.environmentIntensity = 1.0f;
  const glm::vec3 bothOccluded = RenderScene(scene(true), o).Color(32, 32);
  EXPECT_NEAR(bothOccluded.r, directOpen.r, 1e-5f) << "occlusion 0 removes all indirect light";
  EXPECT_GT(RenderScene(scene(false), o).Color(32, 32).r, directOpen.r + 0.1f);
}

TEST(Lighting, FastPathMatchesTheReferenceMode) {
  // A sky-to-ground gradient with a bright band, on the metal/rough sphere grid.
  const std::string env = WriteEnvironment("gradient", 128, 64, [](double u, double v) {
    const float sky = float(1.0 - v);
    return glm::vec3(0.1f + 0.4f * sky, 0.12f + 0.5f * sky, 0.15f + 0.6f * sky) * (std::abs(u - 0.3) < 0.05 ? 4.0f : 1.0f);
  });
  cli::RenderOptions o = Options(160, 160);
  o.environmentMap = env;
  o.aovs = {"color", "primId"};
  const Rendered fast = RenderScene(scenegen::BuildSphereGridScene(), o);
  o.referenceSamples = 256;
  const Rendered ref = RenderScene(scenegen::BuildSphereGridScene(), o);
  EXPECT_GE(ref.frame.referenceSamples, 64);
  EXPECT_GT(ref.frame.referenceNoise, 0.0);
  const cli::FrameError e = cli::CompareFrames(fast.Aov("color"), fast.Aov("displayColor"), ref.Aov("color"),
                                               ref.Aov("displayColor"), ref.Aov("primId"), 160);
  EXPECT_GT(e.interior, 3000u);
  // Within -30 dB away from the silhouettes, where 4x MSAA meets the reference's box filter
  // over 64+ jittered frames; -28 dB with them (docs/benchmarks.md).
  EXPECT_LE(e.yiqDbInterior, -30.0) << "mean |diff| " << e.meanAbs8 << "/255, RMSE " << e.rmseLinear;
  EXPECT_LE(e.yiqDb, -28.0);
  // Shading once per pixel under MSAA loses at grazing rims: a measurably larger error.
  o.referenceSamples = 0;
  o.sampleShading = false;
  const Rendered perPixel = RenderScene(scenegen::BuildSphereGridScene(), o);
  const cli::FrameError ep = cli::CompareFrames(perPixel.Aov("color"), perPixel.Aov("displayColor"), ref.Aov("color"),
                                                ref.Aov("displayColor"), ref.Aov("primId"), 160);
  EXPECT_GT(ep.yiqDbInterior, e.yiqDbInterior + 1.0);
}

TEST(Lighting, ReferenceModeIsDeterministicAndItsNoiseFallsWithSamples) {
  cli::RenderOptions o = Options(48, 48);
  o.referenceSamples = 16;
  const Rendered a = RenderScene(scenegen::BuildSphereGridScene(), o);
  const Rendered b = RenderScene(scenegen::BuildSphereGridScene(), o);
  EXPECT_EQ(a.Aov("color"), b.Aov("color")) << "the same seeds every run";
  o.referenceSamples = 256;
  const Rendered c = RenderScene(scenegen::BuildSphereGridScene(), o);
  ASSERT_GT(c.frame.referenceNoise, 0.0);
  // 16 samples in 16 frames against 256 in 64 frames of 4: the Monte Carlo part of the
  // standard error falls by 4 (16x the samples), the pixel-jitter part (silhouettes) by at
  // most 2 (4x the frames); measured: 1.5.
  const double ratio = a.frame.referenceNoise / c.frame.referenceNoise;
  EXPECT_GT(ratio, 1.3);
  EXPECT_LT(ratio, 4.5);
}

TEST(Lighting, ReferenceModeStopsOnceItsNoiseTargetIsMet) {
  cli::RenderOptions o = Options(32, 32);
  o.referenceSamples = 4096;  // the most it may take
  o.referenceNoiseTarget = 0.08f;
  const Rendered loose = RenderScene(scenegen::BuildSphereGridScene(), o);
  EXPECT_GT(loose.frame.referenceSamples, 0);
  EXPECT_LT(loose.frame.referenceSamples, 4096) << "the target stops it early";
  EXPECT_LE(loose.frame.referenceRelativeNoise, 0.08);
  o.referenceNoiseTarget = 0.04f;
  const Rendered tight = RenderScene(scenegen::BuildSphereGridScene(), o);
  EXPECT_GT(tight.frame.referenceSamples, loose.frame.referenceSamples);
  EXPECT_LE(tight.frame.referenceRelativeNoise, 0.04);
  EXPECT_LT(tight.frame.referenceRelativeNoise, loose.frame.referenceRelativeNoise);
  // Where it stops is deterministic too.
  const Rendered again = RenderScene(scenegen::BuildSphereGridScene(), o);
  EXPECT_EQ(again.frame.referenceSamples, tight.frame.referenceSamples);
  EXPECT_EQ(again.Aov("color"), tight.Aov("color"));
  std::printf("noise target 0.08: %d samples (relative noise %.4f); 0.04: %d samples (%.4f)\n", loose.frame.referenceSamples,
              loose.frame.referenceRelativeNoise, tight.frame.referenceSamples, tight.frame.referenceRelativeNoise);
}

namespace {
// An unlit white sphere on black at 48 x 48 with `msaa` samples a pixel: how many pixels'
// linear red `counts`.
template <class Pred>
int CountSilhouettePixels(int msaa, Pred counts) {
  json m = Pbr(glm::vec3(1.0f), 0.0, 1.0);
  m["extensions"]["KHR_materials_unlit"] = json::object();
  cli::RenderOptions o = FrontView(48);
  o.environmentIntensity = 0.0f;
  o.msaa = msaa;
  const Rendered r = RenderScene(SphereScene(m), o);
  int n = 0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 48; ++x) n += counts(r.Color(x, y).r) ? 1 : 0;
  }
  return n;
}
}  // namespace

TEST(Render, MsaaResolvesPartiallyCoveredPixels) {
  // Without MSAA every pixel is 0 or 1; with 4 samples the silhouette has coverage fractions
  // in between.
  auto between = [](float v) { return v > 0.01f && v < 0.99f; };
  EXPECT_EQ(CountSilhouettePixels(1, between), 0);
  EXPECT_GT(CountSilhouettePixels(4, between), 40);
}

TEST(Render, ShadedPerSampleTakesAsManySamplesAsAskedFor) {
  // Shaded per sample, the samples are frames, not the driver's multisampled targets: 16
  // samples give coverage fractions of sixteenths on the silhouette, which 4 (llvmpipe's
  // multisampling limit, which 16 used to be clamped to) cannot.
  auto offQuarters = [](float v) { return std::abs(v * 4.0f - std::round(v * 4.0f)) > 0.1f; };
  EXPECT_EQ(CountSilhouettePixels(4, offQuarters), 0);
  EXPECT_GT(CountSilhouettePixels(16, offQuarters), 20);
}

TEST(Render, FarFromTheOriginRendersLikeAtTheOrigin) {
  // The same sphere at the origin and 1e5 units away, the orbit target following it: camera-
  // relative rendering keeps the silhouette within half a pixel.
  auto silhouette = [&](double offset) {
    scenegen::GltfWriter w = SphereScene(Pbr(glm::vec3(0.8f), 0.0, 0.5));
    w.Json()["nodes"][0]["translation"] = {offset, offset * 0.5, -offset};
    cli::RenderOptions o = FrontView(128);
    o.target = glm::dvec3(offset, offset * 0.5, -offset);
    o.msaa = 1;
    const Rendered r = RenderScene(w, o);
    double sx = 0, sy = 0, n = 0;
    std::vector<bool> mask(128 * 128);
    for (int y = 0; y < 128; ++y) {
      for (int x = 0; x < 128; ++x) {
        if (r.Id(x, y) < 0.0f) continue;
        mask[std::size_t(y) * 128 + x] = true;
        sx += x;
        sy += y;
        n += 1;
      }
    }
    return std::make_tuple(sx / n, sy / n, n, mask);
  };
  const auto [x0, y0, n0, m0] = silhouette(0.0);
  const auto [x1, y1, n1, m1] = silhouette(1e5);
  EXPECT_GT(n0, 1000.0);
  EXPECT_LT(std::hypot(x1 - x0, y1 - y0), 0.5) << "centroid shift in pixels";
  int differing = 0;
  for (std::size_t i = 0; i < m0.size(); ++i) differing += m0[i] != m1[i];
  EXPECT_LT(differing, int(0.01 * n0)) << "pixels whose coverage changed";
}

TEST(Render, GltfCameraByIndexAndByNameAgree) {
  scenegen::GltfWriter w = SphereScene(Pbr(glm::vec3(0.8f), 0.0, 0.5));
  const int a = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}});
  const int b = w.AddCamera({{"type", "orthographic"}, {"orthographic", {{"xmag", 1.5}, {"ymag", 1.5}, {"znear", 0.1}, {"zfar", 20.0}}}});
  w.AddRootNode({{"name", "near"}, {"camera", a}, {"translation", {0.0, 0.0, 3.0}}});
  w.AddRootNode({{"name", "side"}, {"camera", b}, {"translation", {0.0, 0.0, 5.0}}});
  w.Json()["cameras"][1]["name"] = "ortho";
  auto render = [&](const std::string& camera) {
    cli::RenderOptions o = Options(40, 30);
    o.camera = camera;
    return RenderScene(w, o);
  };
  const Rendered byIndex = render("1"), byName = render("ortho"), first = render("0"), automatic = render("");
  EXPECT_EQ(byIndex.Aov("color"), byName.Aov("color"));
  EXPECT_NE(byIndex.Aov("color"), first.Aov("color"));
  EXPECT_EQ(automatic.frame.cameraDescription, first.frame.cameraDescription) << "default: the first glTF camera";
}

TEST(Lighting, MultipleScatteringCompensationRestoresTheFurnaceEnergyOfRoughMetal) {
  // A white metal (F0 = 1) at roughness 1 in a unit furnace: single scattering (the glTF BRDF)
  // loses energy between microfacets; --ibl-multiscatter adds it back to exactly 1.
  const std::string env = WriteEnvironment("uniform_ms", 64, 32, [](double, double) { return glm::vec3(1.0f); });
  cli::RenderOptions o = FrontView(64);
  o.environmentMap = env;
  const scenegen::GltfWriter metal = SphereScene(Pbr(glm::vec3(1.0f), 1.0, 1.0));
  const float single = RenderScene(metal, o).Color(32, 32).r;
  o.iblMultiScatter = true;
  const float multi = RenderScene(metal, o).Color(32, 32).r;
  EXPECT_LT(single, 0.9f);
  EXPECT_NEAR(multi, 1.0f, 0.03f);
}

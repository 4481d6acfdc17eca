// Color management on the GL path: OCIO display/view transforms on the GPU against OCIO's
// CPU processor, the acescg working space against lin_rec709, and data maps never decoded
// as sRGB.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "colorConfig.h"
#include "glRenderDelegate.h"
#include "gltfWriter.h"
#include "hdgltf/schema/tokens.h"
#include "host.h"
#include "../support/renderHelpers.h"

using namespace hdgltf;
using test::BuildRegistry;
using test::FromWriter;
using json = nlohmann::json;

namespace {

std::vector<float> DisplayPixels(const scenegen::GltfWriter& w, cli::RenderOptions o) {
  cli::Host host(BuildRegistry());
  EXPECT_TRUE(host.Open(FromWriter(w, "scene"), {}));
  EXPECT_TRUE(host.CreateRenderer());
  auto f = host.Render(o);
  EXPECT_TRUE(f) << (f ? "" : f.error().ToString());
  if (!f) return {};
  for (const auto& a : f->aovs) {
    if (a.name == "displayColor") return a.pixels;
  }
  return {};
}

struct Diff {
  double mean = 0, max = 0;
};
Diff Compare(const std::vector<float>& a, const std::vector<float>& b) {
  Diff d;
  if (a.size() != b.size() || a.empty()) return {1e9, 1e9};
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i % 4 == 3) continue;  // alpha
    const double e = std::abs(double(a[i]) - double(b[i]));
    d.mean += e;
    d.max = std::max(d.max, e);
  }
  d.mean /= double(a.size()) * 0.75;
  return d;
}

cli::RenderOptions Options(int size = 96) {
  cli::RenderOptions o;
  o.width = o.height = size;
  o.msaa = 1;
  o.orbit = glm::dvec3(20.0, 70.0, 3.0);
  o.target = glm::dvec3(0.0);
  return o;
}

// A sphere whose material is `material` (textures at image indices from `images`).
scenegen::GltfWriter Sphere(const json& material, const std::vector<scenegen::Rgba8Image>& images = {}) {
  scenegen::GltfWriter w;
  for (std::size_t i = 0; i < images.size(); ++i) w.AddTexture(w.AddImage(images[i], "img" + std::to_string(i)));
  const int mat = w.AddMaterial(material);
  w.AddRootNode({{"mesh", w.AddMesh(w.AddGeometry(scenegen::MakeUvSphere(48, 24, 1.0f)), mat)}});
  return w;
}

scenegen::Rgba8Image Solid(glm::u8vec4 c) { return scenegen::MakeChecker(8, 1, c, c); }

}  // namespace

TEST(ColorGpu, DisplayTransformOnTheGpuMatchesOcioCpuForEachView) {
  gl::GlRenderDelegate renderer;
  ASSERT_TRUE(renderer.Initialize());
  auto cfg = color::ColorConfig::Load("");
  ASSERT_TRUE(cfg);
  // A gray ramp (0..1 and an HDR tail to 16) and a 16^3 color cube over 0..1.
  std::vector<float> px;
  for (int i = 0; i < 1024; ++i) {
    const float v = i < 768 ? float(i) / 767.0f : 1.0f + float(i - 768) * 15.0f / 255.0f;
    px.insert(px.end(), {v, v, v, 1.0f});
  }
  for (int r = 0; r < 16; ++r)
    for (int g = 0; g < 16; ++g)
      for (int b = 0; b < 16; ++b) px.insert(px.end(), {r / 15.0f, g / 15.0f, b / 15.0f, 1.0f});
  const int width = 64, height = int(px.size() / 4 / width);
  ASSERT_EQ(std::size_t(width) * height * 4, px.size());
  for (const std::string& view : cfg->GetViews("sRGB")) {
    renderer.SetRenderSetting(RenderSettingsTokens().ocioView, view);
    auto gpu = renderer.ApplyDisplayTransformOnGpu(px, width, height);
    ASSERT_TRUE(gpu) << view << ": " << gpu.error().ToString();
    auto cpu = cfg->GetDisplayTransformCpu("lin_rec709", "sRGB", view);
    ASSERT_TRUE(cpu);
    std::vector<float> ref = px;
    cpu->Apply(ref.data(), ref.size() / 4, 4);
    double worst = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, double(std::abs((*gpu)[i] - ref[i])));
    EXPECT_LE(worst, 1.0 / 1023.0) << view;
    std::printf("view %-22s GPU vs CPU max error %.2e\n", view.c_str(), worst);
  }
  // One program per processor: asking again compiles nothing.
  const int programs = ValueGetOr(renderer.GetRenderStats().at("displayPrograms"), 0);
  ASSERT_TRUE(renderer.ApplyDisplayTransformOnGpu(px, width, height));
  EXPECT_EQ(ValueGetOr(renderer.GetRenderStats().at("displayPrograms"), 0), programs);
  EXPECT_EQ(programs, int(cfg->GetViews("sRGB").size()));
}

TEST(ColorGpu, AcescgWorkingSpaceMatchesRec709OnAnSrgbTexturedAsset) {
  cli::RenderOptions o = Options(128);
  o.orbit.reset();
  const auto rec709 = DisplayPixels(scenegen::BuildTexturedQuadScene(), o);
  o.workingSpace = "acescg";
  const auto acescg = DisplayPixels(scenegen::BuildTexturedQuadScene(), o);
  const Diff d = Compare(rec709, acescg);
  std::printf("acescg vs lin_rec709 (textured quad): mean %.3f/255, max %.3f/255\n", d.mean * 255, d.max * 255);
  // Lit colors are products of colors, which a change of primaries does not preserve exactly:
  // the mean stays within 1/255, single highlight pixels differ by a few levels.
  EXPECT_LE(d.mean, 1.0 / 255.0);
  EXPECT_LE(d.max, 6.0 / 255.0);
}

TEST(ColorGpu, MetallicRoughnessMapIsNeverSrgbDecoded) {
  // G = B = 128: roughness = metallic = 128/255 when read raw (0.216 if sRGB-decoded).
  const json textured = {{"pbrMetallicRoughness",
                          {{"baseColorFactor", {0.8, 0.3, 0.2, 1.0}}, {"metallicRoughnessTexture", {{"index", 0}}}}}};
  const json factors = {{"pbrMetallicRoughness",
                         {{"baseColorFactor", {0.8, 0.3, 0.2, 1.0}}, {"metallicFactor", 128.0 / 255.0}, {"roughnessFactor", 128.0 / 255.0}}}};
  const json srgbLike = {{"pbrMetallicRoughness",
                          {{"baseColorFactor", {0.8, 0.3, 0.2, 1.0}}, {"metallicFactor", 0.2158605}, {"roughnessFactor", 0.2158605}}}};
  const auto a = DisplayPixels(Sphere(textured, {Solid({0, 128, 128, 255})}), Options());
  const auto b = DisplayPixels(Sphere(factors), Options());
  const auto wrong = DisplayPixels(Sphere(srgbLike), Options());
  const Diff same = Compare(a, b), differ = Compare(a, wrong);
  EXPECT_LE(same.mean, 0.5 / 255.0) << "max " << same.max * 255;
  EXPECT_GT(differ.mean, 4.0 * same.mean + 1.0 / 255.0);  // the test can tell the two apart
}

TEST(ColorGpu, NormalMapIsNeverSrgbDecoded) {
  // A flat normal map (128, 128, 255) read raw is the surface normal; sRGB-decoded it tilts.
  const json mapped = {{"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.4}}},
                       {"normalTexture", {{"index", 0}}}};
  const json plain = {{"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.4}}}};
  const float s = 0.2158605f;  // what sRGB decoding would make of 128
  const auto a = DisplayPixels(Sphere(mapped, {Solid({128, 128, 255, 255})}), Options());
  const auto b = DisplayPixels(Sphere(plain), Options());
  const std::uint8_t tilted = std::uint8_t(std::lround(s * 255.0f));
  const auto wrong = DisplayPixels(Sphere(mapped, {Solid({tilted, tilted, 255, 255})}), Options());
  const Diff same = Compare(a, b), differ = Compare(a, wrong);
  EXPECT_LE(same.mean, 1.0 / 255.0) << "max " << same.max * 255;
  EXPECT_GT(differ.mean, 4.0 * same.mean + 1.0 / 255.0);
}

TEST(ColorGpu, ViewsChangeTheImageAndBadViewsFail) {
  cli::RenderOptions o = Options(48);
  const auto standard = DisplayPixels(scenegen::BuildDemoScene(), o);
  o.view = "ACES 1.0 - SDR Video";
  const auto aces = DisplayPixels(scenegen::BuildDemoScene(), o);
  EXPECT_GT(Compare(standard, aces).mean, 2.0 / 255.0);
  cli::Host host(BuildRegistry());
  ASSERT_TRUE(host.Open(FromWriter(scenegen::BuildDemoScene(), "demo"), {}));
  ASSERT_TRUE(host.CreateRenderer());
  o.view = "No Such View";
  auto f = host.Render(o);
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().message.find("No Such View"), std::string::npos);
}

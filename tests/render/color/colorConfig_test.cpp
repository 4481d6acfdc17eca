#include "colorConfig.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "pbrNeutral.h"

using namespace hdgltf;
using namespace hdgltf::color;

namespace {
ColorConfig Shipped() {
  auto c = ColorConfig::Load(ColorConfig::ShippedConfigPath());
  EXPECT_TRUE(c) << (c ? "" : c.error().ToString());
  return *c;
}
}  // namespace

TEST(ColorConfig, ShippedConfigPassesOcioValidation) {
  ColorConfig c = Shipped();
  EXPECT_TRUE(c.Validate());
  for (const char* cs : {"lin_rec709", "srgb_texture", "acescg", "aces2065-1", "raw"}) EXPECT_TRUE(c.HasColorSpace(cs)) << cs;
  EXPECT_EQ(c.ResolveColorSpace("scene_linear"), "lin_rec709");
  EXPECT_EQ(c.ResolveColorSpace("data"), "raw");
  EXPECT_EQ(c.GetDefaultDisplay(), "sRGB");
  EXPECT_EQ(c.GetDefaultView("sRGB"), "Standard");
  const auto views = c.GetViews("sRGB");
  for (const char* v : {"Standard", "Khronos PBR Neutral", "ACES 1.0 - SDR Video", "Khronos SR Compat"}) {
    EXPECT_NE(std::find(views.begin(), views.end(), v), views.end()) << v;
  }
}

TEST(ColorConfig, SrgbKnownValuesRoundTrip) {
  ColorConfig c = Shipped();
  auto toLinear = c.GetConversionCpu("srgb_texture", "lin_rec709");
  auto toSrgb = c.GetConversionCpu("lin_rec709", "srgb_texture");
  ASSERT_TRUE(toLinear && toSrgb);
  const glm::vec3 lin = toLinear->Apply(glm::vec3(0.5f));
  EXPECT_NEAR(lin.x, 0.21404f, 2e-5f);  // IEC 61966-2-1
  EXPECT_NEAR(toSrgb->Apply(glm::vec3(0.21404f)).y, 0.5f, 2e-5f);
  EXPECT_NEAR(toLinear->Apply(glm::vec3(0.04045f)).z, 0.04045f / 12.92f, 1e-6f);  // the linear toe
}

TEST(ColorConfig, StandardViewIsTheSrgbEncoding) {
  ColorConfig c = Shipped();
  auto view = c.GetDisplayTransformCpu("lin_rec709", "sRGB", "Standard");
  ASSERT_TRUE(view);
  EXPECT_NEAR(view->Apply(glm::vec3(0.21404f)).x, 0.5f, 1e-4f);
  EXPECT_NEAR(view->Apply(glm::vec3(1.0f)).y, 1.0f, 1e-4f);
}

TEST(ColorConfig, PbrNeutralViewFollowsTheFormula) {
  ColorConfig c = Shipped();
  auto compat = c.GetDisplayTransformCpu("lin_rec709", "sRGB", "Khronos SR Compat");
  ASSERT_TRUE(compat);
  for (double x : {0.02, 0.18, 0.5, 1.0, 4.0}) {
    const auto ref = PbrNeutral({x, x * 0.5, x * 0.25});
    const glm::vec3 got = compat->Apply(glm::vec3(float(x), float(x * 0.5), float(x * 0.25)));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], std::pow(ref[k], 1.0 / 2.2), 3.0 / 255.0) << x;  // LUT accuracy
  }
}

TEST(ColorConfig, WorkingSpaceMatrixMapsWhiteToWhite) {
  auto s = ResolveColorSettings(ColorConfig::ShippedConfigPath(), "acescg", "", "");
  ASSERT_TRUE(s) << s.error().ToString();
  const glm::vec3 w = s->toWorking * glm::vec3(1.0f);
  EXPECT_NEAR(w.x, 1.0f, 1e-4f);
  EXPECT_NEAR(w.y, 1.0f, 1e-4f);
  EXPECT_NEAR(w.z, 1.0f, 1e-4f);
  EXPECT_NEAR(s->toWorking[0][0], 0.6131f, 1e-3f);  // Rec.709 red in AP1 (Bradford)
  EXPECT_EQ(s->display, "sRGB");
  EXPECT_EQ(s->view, "Standard");
}

TEST(ColorConfig, BadSettingsAreClearErrors) {
  auto missing = ColorConfig::Load("/nonexistent/config.ocio");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().file, "/nonexistent/config.ocio");
  const auto broken = std::filesystem::temp_directory_path() / "hdgltf_broken.ocio";
  std::ofstream(broken) << "ocio_profile_version: 2.1\nroles: {scene_linear: nothing}\ncolorspaces: [\n";
  auto b = ColorConfig::Load(broken.string());
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("broken OCIO config"), std::string::npos);
  EXPECT_EQ(b.error().message.find('\n'), std::string::npos);
  EXPECT_FALSE(ResolveColorSettings("", "no_such_space", "", ""));
  EXPECT_FALSE(ResolveColorSettings("", "lin_rec709", "sRGB", "No Such View"));
  EXPECT_FALSE(ResolveColorSettings("", "srgb_texture", "", ""));  // not a linear working space
}

TEST(ColorConfig, OcioEnvironmentVariableSelectsTheConfig) {
  ::setenv("OCIO", "/nonexistent/from_env.ocio", 1);
  auto c = ColorConfig::Load("");
  ::unsetenv("OCIO");
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().file, "/nonexistent/from_env.ocio");
}

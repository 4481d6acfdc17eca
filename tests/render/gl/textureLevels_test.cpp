// Mip chains built on the CPU and the finest level a view can sample (render/gl/textureLevels.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "textureLevels.h"

using namespace hdgltf::gl;

namespace {

MipChain Chain8(std::vector<std::uint8_t>& px, int w, int h, int c, bool srgb) {
  return BuildMipChain(nullptr, px.data(), w, h, MipChain::Format::UInt8, c, srgb);
}

}  // namespace

TEST(TextureLevels, LevelCountAndSizesFollowGl) {
  EXPECT_EQ(MipLevelCount(1, 1), 1);
  EXPECT_EQ(MipLevelCount(2048, 2048), 12);
  EXPECT_EQ(MipLevelCount(5, 3), 3);
  std::vector<std::uint8_t> px(5 * 3 * 4, 7);
  const MipChain c = Chain8(px, 5, 3, 4, false);
  ASSERT_EQ(c.levels.size(), 3u);
  EXPECT_EQ(c.levels[1].width, 2);
  EXPECT_EQ(c.levels[1].height, 1);
  EXPECT_EQ(c.levels[2].width, 1);
  EXPECT_EQ(c.levels[2].height, 1);
  EXPECT_EQ(c.levels[0].data, px.data());  // level 0 is not copied
  EXPECT_EQ(c.levels[2].data[0], 7);       // a constant stays constant
}

TEST(TextureLevels, SrgbLevelsAverageInLinearLight) {
  // Black and white columns, opaque: the linear mean 0.5 encodes to sRGB code 188; raw data
  // averages its codes (128). Alpha is linear in both.
  std::vector<std::uint8_t> px = {0, 0, 0, 255, 255, 255, 255, 0};
  const MipChain srgb = Chain8(px, 2, 1, 4, true);
  const MipChain raw = Chain8(px, 2, 1, 4, false);
  ASSERT_EQ(srgb.levels.size(), 2u);
  EXPECT_EQ(srgb.levels[1].data[0], 188);
  EXPECT_EQ(srgb.levels[1].data[3], 128);
  EXPECT_EQ(raw.levels[1].data[0], 128);
  EXPECT_EQ(raw.levels[1].data[3], 128);
  // Three channels (RGB kept as RGB): same rule.
  std::vector<std::uint8_t> rgb = {0, 0, 0, 255, 255, 255};
  EXPECT_EQ(Chain8(rgb, 2, 1, 3, true).levels[1].data[1], 188);
}

TEST(TextureLevels, FloatLevelsAreBoxAverages) {
  std::vector<float> px(4 * 4 * 4);
  for (int i = 0; i < 16; ++i) {
    for (int k = 0; k < 4; ++k) px[i * 4 + k] = float(i);
  }
  const MipChain c = BuildMipChain(nullptr, reinterpret_cast<const std::uint8_t*>(px.data()), 4, 4, MipChain::Format::Float32, 4, false);
  ASSERT_EQ(c.levels.size(), 3u);
  const float* l1 = reinterpret_cast<const float*>(c.levels[1].data);
  EXPECT_FLOAT_EQ(l1[0], (0 + 1 + 4 + 5) / 4.0f);
  const float* l2 = reinterpret_cast<const float*>(c.levels[2].data);
  EXPECT_FLOAT_EQ(l2[0], 7.5f);
}

namespace {

// A unit quad in the z = 0 plane (st 0..1), seen head-on so that it fills a `pixels` square.
struct Quad {
  std::vector<glm::vec3> points = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  std::vector<glm::vec2> st = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::vector<std::uint32_t> indices = {0, 1, 2, 0, 2, 3};
};

double QuadLod(const glm::dmat4& mvp, int pixels, int tex, const Quad& q = {}) {
  return MinLevelOfDetail(q.points.data(), q.st.data(), q.points.size(), q.indices.data(), q.indices.size(), mvp, pixels, pixels,
                          {tex, tex, 1.0, 1.0});
}

}  // namespace

TEST(TextureLevels, HeadOnQuadNeedsLog2OfTexelsPerPixel) {
  // Orthographic, the quad exactly fills the viewport: 1024 texels over 256 pixels is lod 2.
  const glm::dmat4 ortho = glm::ortho(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
  EXPECT_NEAR(QuadLod(ortho, 256, 1024), 2.0, 1e-9);
  EXPECT_EQ(FinestSampledLevel(QuadLod(ortho, 256, 1024), MipLevelCount(1024, 1024)), 1);  // one quarter-level margin
  EXPECT_EQ(FinestSampledLevel(QuadLod(ortho, 256, 256), MipLevelCount(256, 256)), 0);
  EXPECT_EQ(FinestSampledLevel(QuadLod(ortho, 16, 1024), MipLevelCount(1024, 1024)), 5);
  // A texture transform scaling coordinates by 4 reads 4x finer.
  Quad q;
  const double scaled = MinLevelOfDetail(q.points.data(), q.st.data(), 4, q.indices.data(), 6, ortho, 256, 256, {1024, 1024, 16.0, 4.0});
  EXPECT_NEAR(scaled, 4.0, 1e-9);
}

TEST(TextureLevels, OutOfViewAndBehindTheEye) {
  const glm::dmat4 proj = glm::perspective(glm::radians(60.0), 1.0, 0.1, 100.0);
  // Entirely to the right of the view: nothing is sampled, the coarsest level suffices.
  const glm::dmat4 aside = proj * glm::translate(glm::dmat4(1.0), glm::dvec3(50, 0, -5));
  EXPECT_TRUE(std::isinf(QuadLod(aside, 256, 1024)) && QuadLod(aside, 256, 1024) > 0);
  EXPECT_EQ(FinestSampledLevel(QuadLod(aside, 256, 1024), 11), 10);
  // Crossing the eye plane: it may be magnified without bound, every level stays.
  const glm::dmat4 through = proj * glm::rotate(glm::dmat4(1.0), glm::radians(90.0), glm::dvec3(1, 0, 0));
  EXPECT_EQ(FinestSampledLevel(QuadLod(through, 256, 1024), 11), 0);
}

TEST(TextureLevels, CollapsedCoordinatesAreBoundedByTheirStep) {
  // Two coincident texture coordinates: no area, but the third still steps across texels.
  Quad q;
  q.st = {{0, 0}, {0, 0}, {1, 0}, {1, 0}};
  const glm::dmat4 ortho = glm::ortho(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
  EXPECT_NEAR(QuadLod(ortho, 256, 1024, q), 2.0, 1e-9);
  // All three coincident: magnified, level 0 is read.
  q.st.assign(4, glm::vec2(0.5f));
  EXPECT_EQ(FinestSampledLevel(QuadLod(ortho, 256, 1024, q), 11), 0);
}

// The bound against GL's rho measured by finite differences of the perspective-correct
// interpolation at points inside random triangles under a perspective camera.
TEST(TextureLevels, BoundHoldsUnderPerspectiveByBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), st(0.0, 1.0), depth(0.5, 20.0);
  const glm::dmat4 proj = glm::perspective(glm::radians(50.0), 1.0, 0.1, 100.0);
  const int W = 512, tex = 2048;
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    glm::vec3 p[3];
    glm::vec2 t[3];
    for (int k = 0; k < 3; ++k) {
      const double z = -depth(rng);
      p[k] = glm::vec3(float(u(rng) * -z * 0.4), float(u(rng) * -z * 0.4), float(z));
      t[k] = glm::vec2(float(st(rng)), float(st(rng)));
    }
    if (trial % 4 == 0) t[1] = t[0];  // collapsed coordinates too
    const std::uint32_t idx[3] = {0, 1, 2};
    const double bound = MinLevelOfDetail(p, t, 3, idx, 3, proj, W, W, {tex, tex, 1.0, 1.0});
    if (!std::isfinite(bound)) continue;
    // Screen positions and 1/w of the vertices.
    glm::dvec2 s[3];
    double invW[3];
    for (int k = 0; k < 3; ++k) {
      const glm::dvec4 c = proj * glm::dvec4(glm::dvec3(p[k]), 1.0);
      s[k] = glm::dvec2(c.x / c.w, c.y / c.w) * (0.5 * W);
      invW[k] = 1.0 / c.w;
    }
    const double area = (s[1] - s[0]).x * (s[2] - s[0]).y - (s[1] - s[0]).y * (s[2] - s[0]).x;
    if (std::abs(area) < 1.0) continue;
    auto stAt = [&](glm::dvec2 q) {
      const double b1 = ((q - s[0]).x * (s[2] - s[0]).y - (q - s[0]).y * (s[2] - s[0]).x) / area;
      const double b2 = ((s[1] - s[0]).x * (q - s[0]).y - (s[1] - s[0]).y * (q - s[0]).x) / area;
      const double b0 = 1.0 - b1 - b2;
      const double d = b0 * invW[0] + b1 * invW[1] + b2 * invW[2];
      return (glm::dvec2(t[0]) * b0 * invW[0] + glm::dvec2(t[1]) * b1 * invW[1] + glm::dvec2(t[2]) * b2 * invW[2]) / d;
    };
    for (int i = 0; i < 64; ++i) {
      double a = st(rng), b = st(rng);
      if (a + b > 1.0) {
        a = 1.0 - a;
        b = 1.0 - b;
      }
      const glm::dvec2 q = s[0] + (s[1] - s[0]) * a + (s[2] - s[0]) * b;
      const double h = 1e-3;
      const glm::dvec2 dx = (stAt(q + glm::dvec2(h, 0)) - stAt(q - glm::dvec2(h, 0))) / (2 * h) * double(tex);
      const glm::dvec2 dy = (stAt(q + glm::dvec2(0, h)) - stAt(q - glm::dvec2(0, h))) / (2 * h) * double(tex);
      const double lod = std::log2(std::max(glm::length(dx), glm::length(dy)));
      EXPECT_GE(lod, bound - 1e-6) << "trial " << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

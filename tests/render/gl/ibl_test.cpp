// The split-sum BRDF lookup table against analytic limits and the Khronos Sample
// Renderer's own table (../shared/corpus/khronos-luts/lut_ggx.png, skipped when absent).
#include "ibl.h"

#include <gtest/gtest.h>

#include <cstring>

#include <cmath>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "environment.h"

using namespace hdgltf;
namespace fs = std::filesystem;

TEST(BrdfLut, MatchesAnalyticLimits) {
  // A smooth surface seen head-on reflects F0 exactly: A -> 1, B -> 0.
  const glm::dvec2 smooth = gl::IntegrateBrdfLut(1.0, 0.0, 256);
  EXPECT_NEAR(smooth.x, 1.0, 1e-3);
  EXPECT_NEAR(smooth.y, 0.0, 1e-3);
  // Energy: A + B (the white-furnace albedo of the specular lobe with F = 1) never exceeds 1
  // and falls with roughness (single scattering loses energy).
  double previous = 1.0 + 1e-9;
  for (double r = 0.05; r <= 1.0; r += 0.1) {
    const glm::dvec2 ab = gl::IntegrateBrdfLut(0.5, r, 1024);
    EXPECT_LE(ab.x + ab.y, 1.0 + 1e-3) << "roughness " << r;
    EXPECT_LE(ab.x + ab.y, previous + 1e-3) << "roughness " << r;
    previous = ab.x + ab.y;
  }
}

// The GL delegate's tables: the default size's is made at build time (makeBrdfLut.cpp), the
// others at run time; both must be GenerateBrdfLut's, bit for bit.
TEST(BrdfLut, TheDelegatesTablesAreGenerateBrdfLutsBitForBit) {
  for (int size : {64, 16}) {
    const std::vector<glm::vec3> used = gl::BrdfLut(size);
    const std::vector<glm::vec3> generated = gl::GenerateBrdfLut(size, gl::kBrdfLutSamples);
    ASSERT_EQ(used.size(), generated.size()) << "size " << size;
    std::size_t differing = 0;
    for (std::size_t i = 0; i < used.size(); ++i) differing += std::memcmp(&used[i], &generated[i], sizeof(glm::vec3)) != 0;
    EXPECT_EQ(differing, 0u) << "size " << size;
  }
}

TEST(BrdfLut, AgreesWithTheKhronosSampleRendererTable) {
  const fs::path png = fs::path(HDGLTF_CORPUS_DIR) / "khronos-luts" / "lut_ggx.png";
  if (!fs::exists(png)) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  auto in = OIIO::ImageInput::open(png.string());
  ASSERT_TRUE(in);
  const int w = in->spec().width, h = in->spec().height, c = in->spec().nchannels;
  std::vector<std::uint8_t> pixels(std::size_t(w) * std::size_t(h) * std::size_t(c));
  ASSERT_TRUE(in->read_image(0, 0, 0, c, OIIO::TypeDesc::UINT8, pixels.data()));
  // Their texel (x, y) holds N.V = (x + 0.5) / w, roughness = (y + 0.5) / h (row 0 smooth),
  // 8-bit: compare our integral at every 16th texel centre.
  double sum = 0.0, worst = 0.0;
  glm::dvec2 worstAt(0.0);
  int n = 0;
  for (int y = 8; y < h; y += 16) {
    for (int x = 8; x < w; x += 16) {
      const glm::dvec2 ours = gl::IntegrateBrdfLut((x + 0.5) / w, (y + 0.5) / h, 1024);
      const std::uint8_t* p = &pixels[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * std::size_t(c)];
      for (int k = 0; k < 2; ++k) {
        const double d = std::abs(ours[k] - p[k] / 255.0) * 255.0;
        sum += d;
        if (d > worst) {
          worst = d;
          worstAt = {(x + 0.5) / w, (y + 0.5) / h};
        }
        ++n;
      }
    }
  }
  const double mean = sum / n;
  std::cout << "BRDF LUT vs Khronos lut_ggx.png: mean |difference| " << mean << "/255, max " << worst << "/255 (at N.V " << worstAt.x
            << ", roughness " << worstAt.y << ") over " << n << " values\n";
  EXPECT_LT(mean, 1.0);   // within 8-bit quantization on average
  EXPECT_LT(worst, 6.0);  // largest near grazing N.V (see docs/benchmarks.md)
}

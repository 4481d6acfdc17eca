// KHR_materials_sheen's albedo table (render/gl/sheen.h) against the double-precision lobe
// (brdfReference.h) and against the Khronos Sample Renderer's lut_sheen_E.png
// (../shared/corpus/khronos-luts, skipped when absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "brdfReference.h"
#include "sheen.h"

using namespace hdgltf;
namespace fs = std::filesystem;

TEST(SheenTable, EntriesEqualTheConvergedIntegral) {
  const int size = 16;
  const std::vector<glm::vec2> t = gl::GenerateSheenAlbedoTable(size);
  ASSERT_EQ(t.size(), std::size_t(size * size));
  double worst = 0.0;
  for (int y = 0; y < size; y += 3) {
    for (int x = 1; x < size; x += 2) {
      const double mu = double(x) / (size - 1), r = double(y) / (size - 1);
      const double converged = gl::reference::SheenAlbedo(mu, r, 1024, 256);
      worst = std::max(worst, std::abs(t[std::size_t(y * size + x)].x - converged));
      EXPECT_NEAR(t[std::size_t(y * size + x)].x, converged, 2e-3) << "N.V " << mu << ", roughness " << r;
    }
  }
  std::cout << "sheen table vs a 1024 x 256 quadrature: max |difference| " << worst << "\n";
  // The G channel is the cosine-weighted mean of max(E(N.V), E(N.L)): at least E(N.V), at
  // most max E, and exactly the mean of E where E(N.V) is the row's smallest value (N.V = 1).
  for (int y = 0; y < size; ++y) {
    float rowMax = 0.0f;
    for (int x = 0; x < size; ++x) rowMax = std::max(rowMax, t[std::size_t(y * size + x)].x);
    for (int x = 0; x < size; ++x) {
      const glm::vec2 e = t[std::size_t(y * size + x)];
      EXPECT_GE(e.y, e.x * 0.999f - 1e-6f);
      EXPECT_LE(e.y, rowMax + 1e-6f);
    }
  }
}

TEST(SheenTable, LobeConservesEnergyWhereTheVisibilityIsNotBounded) {
  // Away from grazing views the albedo of the sheen lobe stays below 1, and it grows with
  // roughness at normal incidence (a wider fibre distribution reflects more toward the view).
  double previous = -1.0;
  for (double r : {0.1, 0.3, 0.5, 0.7, 1.0}) {
    for (double mu : {0.3, 0.6, 1.0}) EXPECT_LT(gl::reference::SheenAlbedo(mu, r), 1.0) << r << " " << mu;
    const double e1 = gl::reference::SheenAlbedo(1.0, r);
    EXPECT_GT(e1, previous);
    previous = e1;
  }
}

TEST(SheenTable, AgreesWithTheKhronosSampleRendererTableAwayFromGrazingViews) {
  const fs::path png = fs::path(HDGLTF_CORPUS_DIR) / "khronos-luts" / "lut_sheen_E.png";
  if (!fs::exists(png)) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  auto in = OIIO::ImageInput::open(png.string());
  ASSERT_TRUE(in);
  const int w = in->spec().width, h = in->spec().height, c = in->spec().nchannels;
  std::vector<float> pixels(std::size_t(w) * std::size_t(h) * std::size_t(c));
  ASSERT_TRUE(in->read_image(0, 0, 0, c, OIIO::TypeDesc::FLOAT, pixels.data()));
  // Its texel (x, y) holds N.V = (x + 0.5) / w, sheen roughness (y + 0.5) / h (row 0 smooth),
  // sRGB-encoded (the file says so, and only decoded values match any integral of the lobe).
  auto decode = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
  double sum = 0.0, worst = 0.0, grazing = 0.0;
  int n = 0;
  for (int y = h / 2 + 16; y < h; y += 64) {
    for (int x = 16; x < w; x += 64) {
      const double mu = (x + 0.5) / w, r = (y + 0.5) / h;
      const double theirs = decode(pixels[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * std::size_t(c)]);
      const double d = std::abs(gl::reference::SheenAlbedo(mu, r, 256, 64) - theirs);
      if (mu < 0.25) {
        grazing = std::max(grazing, d);
        continue;
      }
      sum += d;
      worst = std::max(worst, d);
      ++n;
    }
  }
  std::cout << "sheen E vs Khronos lut_sheen_E.png (sheen roughness >= 0.5, N.V >= 0.25): mean |difference| " << sum / n
            << ", max " << worst << "; N.V < 0.25: max " << grazing << "\n";
  EXPECT_LT(sum / n, 0.002);
  EXPECT_LT(worst, 0.008);
}

// Build-time tool: writes the Khronos PBR Neutral 3D LUT (.spi3d) that the shipped OCIO
// config applies after its LogAffine shaper, and reports the LUT's worst error against the
// analytic curve, evaluated through OpenColorIO itself.
// Usage: hdgltf_make_luts OUT_DIR [EDGE]
#include <OpenColorIO/OpenColorIO.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "pbrNeutral.h"

namespace OCIO = OCIO_NAMESPACE;
using namespace hdgltf::color;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: hdgltf_make_luts OUT_DIR [EDGE]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const int n = argc > 2 ? std::stoi(argv[2]) : 65;
  const std::string path = dir + "/pbr_neutral.spi3d";
  {
    std::ofstream f(path);
    f << "SPILUT 1.0\n3 3\n" << n << " " << n << " " << n << "\n";
    char line[128];
    for (int r = 0; r < n; ++r)
      for (int g = 0; g < n; ++g)
        for (int b = 0; b < n; ++b) {
          auto out = PbrNeutral({ShaperInverse(double(r) / (n - 1)), ShaperInverse(double(g) / (n - 1)),
                                 ShaperInverse(double(b) / (n - 1))});
          std::snprintf(line, sizeof line, "%d %d %d %.7f %.7f %.7f\n", r, g, b, out[0], out[1], out[2]);
          f << line;
        }
    if (!f) {
      std::fprintf(stderr, "hdgltf_make_luts: %s: cannot write\n", path.c_str());
      return 1;
    }
  }
  // Check through OCIO: shaper + LUT against the formula, on random colors in [0, 16].
  try {
    auto config = OCIO::Config::CreateRaw()->createEditableCopy();
    config->setSearchPath(dir.c_str());
    auto group = OCIO::GroupTransform::Create();
    auto shaper = OCIO::LogAffineTransform::Create();
    const double base = 2.0, off[3] = {kShaperOffset, kShaperOffset, kShaperOffset},
                 slope[3] = {kShaperSlope, kShaperSlope, kShaperSlope}, bias[3] = {kShaperBias, kShaperBias, kShaperBias};
    shaper->setBase(base);
    shaper->setLinSideOffsetValue(off);
    shaper->setLogSideSlopeValue(slope);
    shaper->setLogSideOffsetValue(bias);
    group->appendTransform(shaper);
    auto file = OCIO::FileTransform::Create();
    file->setSrc("pbr_neutral.spi3d");
    file->setInterpolation(OCIO::INTERP_TETRAHEDRAL);
    group->appendTransform(file);
    auto cpu = config->getProcessor(group)->getDefaultCPUProcessor();
    std::mt19937 rng(1234);
    std::uniform_real_distribution<double> range(0.0, 1.0);
    double worst = 0.0, sum = 0.0, worstIn[3] = {0, 0, 0};
    long count = 0;
    for (int i = 0; i < 200000; ++i) {
      // Log-distributed magnitudes: most pixels are below 1.
      double in[3];
      for (double& v : in) v = std::exp2(range(rng) * 14.0 - 10.0) - 0.001;
      float px[3] = {float(in[0]), float(in[1]), float(in[2])};
      cpu->applyRGB(px);
      auto ref = PbrNeutral({in[0], in[1], in[2]});
      for (int c = 0; c < 3; ++c) {
        // Error after the display encoding that follows (sRGB), where it is visible.
        auto enc = [](double v) { v = std::clamp(v, 0.0, 1.0); return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055; };
        const double e = std::abs(enc(px[c]) - enc(ref[c]));
        sum += e;
        ++count;
        if (e > worst) {
          worst = e;
          for (int k = 0; k < 3; ++k) worstIn[k] = in[k];
        }
      }
    }
    std::printf("pbr_neutral.spi3d: %d^3, display-encoded error vs the formula: mean %.2f/255, worst %.2f/255 at (%.4g, %.4g, %.4g)\n",
                n, sum / double(count) * 255.0, worst * 255.0, worstIn[0], worstIn[1], worstIn[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hdgltf_make_luts: OpenColorIO: %s\n", e.what());
    return 1;
  }
  return 0;
}

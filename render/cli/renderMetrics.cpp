#include "renderMetrics.h"

#include <algorithm>
#include <cmath>

namespace hdgltf::cli {

double YiqDelta(const double a[3], const double b[3]) {
  const double dr = a[0] - b[0], dg = a[1] - b[1], db = a[2] - b[2];
  const double y = dr * 0.29889531 + dg * 0.58662247 + db * 0.11448223;
  const double i = dr * 0.59597799 - dg * 0.27417610 - db * 0.32180189;
  const double q = dr * 0.21147017 - dg * 0.52261711 + db * 0.31114694;
  return 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
}

FrameError CompareFrames(const std::vector<float>& linearA, const std::vector<float>& displayA,
                         const std::vector<float>& linearB, const std::vector<float>& displayB,
                         const std::vector<float>& referenceId, int width) {
  FrameError e;
  const std::size_t pixels = std::min(displayA.size(), displayB.size()) / 4;
  const bool useLinear = linearA.size() >= pixels * 4 && linearB.size() >= pixels * 4;
  double sumSq = 0.0, sumDelta2 = 0.0, sumAbs = 0.0, interiorDelta2 = 0.0;
  auto q8 = [](float v) { return std::round(std::clamp(double(v), 0.0, 1.0) * 255.0); };
  auto isCovered = [&](std::size_t p) {
    return referenceId.size() >= pixels ? referenceId[p] >= 0.0f : displayB[p * 4 + 3] > 0.0f;
  };
  const std::size_t w = width > 0 ? std::size_t(width) : 0, h = w ? pixels / w : 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    if (!isCovered(p)) continue;
    const std::size_t x = w ? p % w : 0, y = w ? p / w : 0;
    const bool inner = w && x > 0 && y > 0 && x + 1 < w && y + 1 < h && isCovered(p - 1) && isCovered(p + 1) &&
                       isCovered(p - w) && isCovered(p + w);
    ++e.covered;
    double a[3], b[3];
    for (int c = 0; c < 3; ++c) {
      a[c] = q8(displayA[p * 4 + c]);
      b[c] = q8(displayB[p * 4 + c]);
      const double d = std::abs(a[c] - b[c]);
      sumAbs += d;
      e.maxAbs8 = std::max(e.maxAbs8, d);
      if (useLinear) {
        const double l = double(linearA[p * 4 + c]) - double(linearB[p * 4 + c]);
        sumSq += l * l;
      }
    }
    const double delta = YiqDelta(a, b);
    sumDelta2 += delta * delta;
    if (inner) {
      interiorDelta2 += delta * delta;
      ++e.interior;
    }
  }
  if (e.covered == 0) return e;
  const double n = double(e.covered);
  e.rmseLinear = useLinear ? std::sqrt(sumSq / (3.0 * n)) : 0.0;
  e.meanAbs8 = sumAbs / (3.0 * n);
  // An exact match has no finite score: report -100 dB (a delta RMS below 1e-6).
  const double rms = std::sqrt(sumDelta2 / n);
  auto db = [](double r) { return r > 0.0 ? std::max(-100.0, 10.0 * std::log10(r / 35215.0)) : -100.0; };
  e.yiqDb = db(rms);
  e.yiqDbInterior = e.interior ? db(std::sqrt(interiorDelta2 / double(e.interior))) : 0.0;
  return e;
}

}  // namespace hdgltf::cli

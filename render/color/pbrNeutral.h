#pragma once
// The Khronos PBR Neutral tone mapper (KhronosGroup/ToneMapping, "PBR Neutral" spec), in
// linear Rec.709: input scene-linear RGB, output display-linear RGB in [0, 1].
#include <algorithm>
#include <array>
#include <cmath>

namespace hdgltf::color {

inline std::array<double, 3> PbrNeutral(std::array<double, 3> c) {
  constexpr double kStartCompression = 0.8 - 0.04;
  constexpr double kDesaturation = 0.15;
  const double x = std::min({c[0], c[1], c[2]});
  const double offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
  for (double& v : c) v -= offset;
  const double peak = std::max({c[0], c[1], c[2]});
  if (peak < kStartCompression) return c;
  const double d = 1.0 - kStartCompression;
  const double newPeak = 1.0 - d * d / (peak + d - kStartCompression);
  for (double& v : c) v *= newPeak / peak;
  const double g = 1.0 - 1.0 / (kDesaturation * (peak - newPeak) + 1.0);
  for (double& v : c) v = v * (1.0 - g) + newPeak * g;
  return c;
}

/// The shaper in front of the LUT (an OCIO LogAffineTransform in the config):
/// u = kShaperSlope * log2(x + kShaperOffset) + kShaperBias, u in [0, 1] for x in [0, ~110].
inline constexpr double kShaperOffset = 0.05;
inline constexpr double kShaperSlope = 0.09;
inline constexpr double kShaperBias = 0.3889735285;  // = -kShaperSlope * log2(kShaperOffset)
inline double ShaperInverse(double u) { return std::exp2((u - kShaperBias) / kShaperSlope) - kShaperOffset; }

}  // namespace hdgltf::color

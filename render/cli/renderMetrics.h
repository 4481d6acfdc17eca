#pragma once
// Image error metrics for render comparisons (the render benchmark, the fidelity tests).
#include <cstddef>
#include <vector>

namespace hdgltf::cli {

struct FrameError {
  double rmseLinear = 0.0;  ///< RMS over covered pixels and RGB of the scene-linear difference
  double yiqDb = 0.0;       ///< 10 log10(sqrt(mean(delta^2)) / 35215) over covered pixels
  double meanAbs8 = 0.0;    ///< mean |difference| of the 8-bit display values over covered RGB
  double maxAbs8 = 0.0;
  std::size_t covered = 0;  ///< pixels compared
  /// The same YIQ score over interior pixels only: covered pixels whose 4 neighbours are
  /// covered too, i.e. without the silhouette, where antialiasing differences dominate.
  double yiqDbInterior = 0.0;
  std::size_t interior = 0;
};

/// The YIQ color difference of glTF render-fidelity tooling between two 8-bit sRGB pixels
/// (0..255): delta = 0.5053 dY^2 + 0.299 dI^2 + 0.1957 dQ^2 (at most 35215).
double YiqDelta(const double a[3], const double b[3]);

/// Compares frame A with reference B. Images are RGBA floats, top row first, of equal size;
/// `linear*` scene-linear (may be empty: no RMSE), `display*` display-referred in [0, 1]
/// (quantized to 8 bits as a PNG would be). Covered pixels: `referenceId[p] >= 0` (a primId
/// AOV, one float per pixel), or, when it is empty, display alpha > 0 in B. `width` (the
/// image width) enables the interior score.
FrameError CompareFrames(const std::vector<float>& linearA, const std::vector<float>& displayA,
                         const std::vector<float>& linearB, const std::vector<float>& displayB,
                         const std::vector<float>& referenceId, int width = 0);

}  // namespace hdgltf::cli

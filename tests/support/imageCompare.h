#pragma once
// Baseline image comparison for render tests (OpenImageIO's ImageBufAlgo::compare).
// A missing baseline or an unreadable image is a failure, never a pass. A failed comparison
// writes <artifacts>/<name>.diff.png (absolute difference ×4). HDGLTF_UPDATE_BASELINES=1
// writes the rendered image as the new baseline and still fails, so updates are deliberate.
#include <string>

namespace hdgltf::test {

struct Thresholds {
  float failPerChannel = 8.0f / 255.0f;   ///< a pixel fails when any channel differs more
  double maxFailedFraction = 0.002;       ///< share of failing pixels allowed
  double maxMeanError = 1.0 / 255.0;      ///< mean absolute channel error allowed
};

struct CompareResult {
  bool pass = false;
  std::string message;
  double meanError = 0.0, maxError = 0.0;
  long failedPixels = 0;
};

/// Compares `renderedPng` with testenv/baselines/<name>.png.
CompareResult CompareWithBaseline(const std::string& name, const std::string& renderedPng, const Thresholds& t = {});
/// Directory for test outputs (rendered images, diffs): <build>/test-artifacts.
std::string ArtifactsDir();

}  // namespace hdgltf::test

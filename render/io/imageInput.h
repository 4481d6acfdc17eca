#pragma once
// Reading environment images through the image codec plugin (hdOiio: equirectangular .hdr /
// .exr, any format OpenImageIO reads). Errors are one line and name the file.
#include <string>
#include <vector>

#include "hdgltf/schema/result.h"

namespace hdgltf::io {

/// A scene-linear RGB image, rows top to bottom, 3 floats per pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<float> pixels;
};

/// Reads the first subimage of `path` as linear float RGB (a one-channel image is replicated,
/// alpha is dropped). Non-finite values become 0 and negative ones are clamped to 0, so a
/// broken texel cannot poison a whole prefiltered environment. Refuses images over
/// `maxPixels` before reading any pixel. No color conversion: .hdr and .exr hold scene-linear
/// Rec.709 by convention, which is what the renderer assumes for environments.
Expected<RgbImage> ReadRgbImage(const std::string& path, long long maxPixels = 64ll << 20);

}  // namespace hdgltf::io

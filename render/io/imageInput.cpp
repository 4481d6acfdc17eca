#include "imageInput.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "hdgltf/schema/pluginRegistry.h"

namespace hdgltf::io {

Expected<RgbImage> ReadRgbImage(const std::string& path, long long maxPixels) {
  auto codec = PluginRegistry::GetInstance().GetImageCodec();
  if (!codec) {
    Error e = codec.error();
    e.message = "cannot read environment image: " + e.message;
    e.file = path;
    return e;
  }
  auto read = (*codec)->ReadFile(path, maxPixels);
  if (!read) {
    Error e = read.error();
    e.message = "environment: " + e.message;
    return e;
  }
  const ImageData& all = *read;
  const int nc = all.channels;
  const std::size_t n = std::size_t(all.width) * all.height;
  if (nc <= 0 || all.format != ImageData::Format::Float32 || all.pixels.size() < n * nc * sizeof(float)) {
    return MakeError(ErrorCode::ImageIO, "environment: the image codec returned no float pixels", path);
  }
  RgbImage out;
  out.width = all.width;
  out.height = all.height;
  out.pixels.resize(n * 3);
  for (std::size_t p = 0; p < n; ++p) {
    for (int c = 0; c < 3; ++c) {
      float v;
      std::memcpy(&v, all.pixels.data() + (p * nc + std::min(c, nc - 1)) * sizeof(float), sizeof v);
      if (!std::isfinite(v) || v < 0.0f) v = 0.0f;
      out.pixels[p * 3 + c] = v;
    }
  }
  return out;
}

}  // namespace hdgltf::io

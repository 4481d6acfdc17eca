#include "imageInput.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include <OpenImageIO/imageio.h>

namespace hdgltf::io {

Expected<RgbImage> ReadRgbImage(const std::string& path, long long maxPixels) {
  auto fail = [&](const std::string& why) { return MakeError(ErrorCode::ImageIO, why, path); };
  try {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
      std::string why = OIIO::geterror();
      if (why.empty()) why = "cannot open";
      return fail("cannot read environment image: " + why.substr(0, why.find('\n')));
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || spec.nchannels <= 0) return fail("not a 2D image");
    if (static_cast<long long>(spec.width) * spec.height > maxPixels) {
      return fail("environment image of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                  " pixels is larger than the limit");
    }
    const int nc = spec.nchannels;
    std::vector<float> all(static_cast<std::size_t>(spec.width) * spec.height * nc);
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, all.data())) {
      std::string why = in->geterror();
      return fail("cannot read environment pixels: " + why.substr(0, why.find('\n')));
    }
    RgbImage out;
    out.width = spec.width;
    out.height = spec.height;
    out.pixels.resize(static_cast<std::size_t>(spec.width) * spec.height * 3);
    for (std::size_t p = 0, n = std::size_t(spec.width) * spec.height; p < n; ++p) {
      for (int c = 0; c < 3; ++c) {
        float v = all[p * nc + std::min(c, nc - 1)];
        if (!std::isfinite(v) || v < 0.0f) v = 0.0f;
        out.pixels[p * 3 + c] = v;
      }
    }
    return out;
  } catch (const std::exception& e) {
    return fail(std::string("cannot read environment image: ") + e.what());
  }
}

}  // namespace hdgltf::io

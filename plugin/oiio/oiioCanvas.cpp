// The plot canvas on OpenImageIO: an RGB float ImageBuf drawn on with ImageBufAlgo.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "oiioImageCodec.h"

namespace hdgltf::oiio {
namespace {

class OiioCanvas final : public ImageCanvas {
 public:
  OiioCanvas(int width, int height, std::string font)
      : _image(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT)), _font(std::move(font)) {
    const float white[3] = {1, 1, 1};
    OIIO::ImageBufAlgo::fill(_image, white);
  }
  void Line(int x0, int y0, int x1, int y1, const float* rgb) override {
    OIIO::ImageBufAlgo::render_line(_image, x0, y0, x1, y1, Color(rgb));
  }
  void Box(int x0, int y0, int x1, int y1, const float* rgb, bool filled) override {
    OIIO::ImageBufAlgo::render_box(_image, x0, y0, x1, y1, Color(rgb), filled);
  }
  void Text(int x, int y, const std::string& text, int size, const float* rgb) override {
    OIIO::ImageBufAlgo::render_text(_image, x, y, text, size, _font, Color(rgb));
  }
  Expected<void> Write(const std::string& path) override {
    if (!_image.write(path)) return MakeError(ErrorCode::ImageIO, "cannot write plot: " + _image.geterror(), path);
    return {};
  }

 private:
  static OIIO::cspan<float> Color(const float* rgb) { return OIIO::cspan<float>(rgb, 3); }
  OIIO::ImageBuf _image;
  std::string _font;
};

}  // namespace

std::unique_ptr<ImageCanvas> MakeOiioCanvas(int width, int height, const std::string& fontPath) {
  return std::make_unique<OiioCanvas>(width, height, fontPath);
}

}  // namespace hdgltf::oiio

#pragma once
// The benchmark plots' shared canvas: a white RGB image from the image codec plugin (hdOiio
// draws with OpenImageIO's ImageBufAlgo), the font and the grid and ink colors.
//   PlotCanvas canvas(960, 560);
//   auto& [font, img, gray, black] = canvas;
//   img.Line(x0, y0, x1, y1, gray);  img.Text(x, y, "label", 13, black);
//   if (auto ok = img.Write(path); !ok) ...
#include <memory>
#include <string>

#include "hdgltf/schema/pluginRegistry.h"

namespace hdgltf::cli {

inline constexpr float kPlotWhite[3] = {1, 1, 1}, kPlotGrid[3] = {0.84f, 0.84f, 0.84f}, kPlotInk[3] = {0, 0, 0};

/// Draws nothing when no codec could be loaded; Write then says why.
struct PlotImage {
  std::unique_ptr<ImageCanvas> canvas;
  Error error;
  void Line(int x0, int y0, int x1, int y1, const float* rgb) {
    if (canvas) canvas->Line(x0, y0, x1, y1, rgb);
  }
  void Box(int x0, int y0, int x1, int y1, const float* rgb, bool filled) {
    if (canvas) canvas->Box(x0, y0, x1, y1, rgb, filled);
  }
  void Text(int x, int y, const std::string& text, int size, const float* rgb) {
    if (canvas) canvas->Text(x, y, text, size, rgb);
  }
  Expected<void> Write(const std::string& path) {
    if (!canvas) return error;
    return canvas->Write(path);
  }
};

struct PlotCanvas {
  std::string font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  PlotImage image;
  const float* grid = kPlotGrid;
  const float* ink = kPlotInk;
  PlotCanvas(int width, int height) {
    auto codec = PluginRegistry::GetInstance().GetImageCodec();
    auto made = codec ? (*codec)->CreateCanvas(width, height, font) : Expected<std::unique_ptr<ImageCanvas>>(codec.error());
    if (made) image.canvas = std::move(*made);
    else image.error = made.error();
  }
};

}  // namespace hdgltf::cli

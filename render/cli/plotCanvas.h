#pragma once
// The benchmark plots' shared canvas: a white RGB float image, the font and the grid and
// ink colors (OpenImageIO ImageBufAlgo draws on it).
//   PlotCanvas canvas(960, 560);
//   auto& [font, img, gray, black] = canvas;
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

namespace hdgltf::cli {

inline constexpr float kPlotWhite[3] = {1, 1, 1}, kPlotGrid[3] = {0.84f, 0.84f, 0.84f}, kPlotInk[3] = {0, 0, 0};

struct PlotCanvas {
  std::string font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  OIIO::ImageBuf image;
  OIIO::cspan<float> grid{kPlotGrid, 3}, ink{kPlotInk, 3};
  PlotCanvas(int width, int height) : image(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT)) {
    OIIO::ImageBufAlgo::fill(image, kPlotWhite);
  }
};

}  // namespace hdgltf::cli

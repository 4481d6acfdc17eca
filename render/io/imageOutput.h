#pragma once
// Writing render results through the image codec plugin (hdOiio, OpenImageIO): display-referred
// pixels -> PNG, scene-linear AOVs -> EXR (every AOV a layer, metadata attached).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hdgltf/schema/result.h"
#include "hdgltf/schema/value.h"

namespace hdgltf::io {

/// One AOV's pixels, rows top to bottom, `channels` floats per pixel.
struct ImageLayer {
  std::string name;                       ///< "color", "depth", "normal", "primId"
  std::vector<std::string> channelNames;  ///< EXR channel names, e.g. {"R","G","B","A"}
  int channels = 4;
  std::vector<float> pixels;
};

/// Writes `layers` to `path` by extension: .png (the first layer, already display-referred,
/// quantized to RGBA 8-bit) or .exr (all layers, 32-bit float, `metadata` as string
/// attributes; `colorSpace` names the scene-linear space of the color channels).
/// Deterministic: the same pixels give byte-identical files.
Expected<void> WriteImage(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
                          const std::map<std::string, std::string>& metadata, const std::string& colorSpace);

/// Writes decoded image data as stored (no conversion; alpha straight, as glTF's) to `path`,
/// whatever format its extension names (.png for 8/16-bit, .exr for float).
Expected<void> WriteImageData(const std::string& path, const ImageData& image);

}  // namespace hdgltf::io

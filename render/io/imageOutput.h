#pragma once
// Writing render results: AOV pixels -> PNG (display-referred, through the display
// transform) or EXR (scene-linear float, every AOV a layer, metadata attached), with
// OpenImageIO. Color conversion uses OpenColorIO processors; OCIO/OIIO exceptions are
// caught here and returned as errors.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hdgltf/schema/result.h"

namespace hdgltf::io {

/// One AOV's pixels, rows top to bottom, `channels` floats per pixel.
struct ImageLayer {
  std::string name;                       ///< "color", "depth", "normal", "primId"
  std::vector<std::string> channelNames;  ///< EXR channel names, e.g. {"R","G","B","A"}
  int channels = 4;
  std::vector<float> pixels;
};

/// Linear Rec.709 -> sRGB display encoding (the "sRGB / Standard" view: piecewise sRGB
/// OETF, IEC 61966-2-1), built from OCIO's ExponentWithLinearTransform. Thread safe.
class DisplayTransform {
 public:
  static Expected<DisplayTransform> CreateSrgbStandard();
  /// Converts RGB in place (alpha untouched), `pixelCount` pixels of `channels` (3 or 4).
  void Apply(float* pixels, std::size_t pixelCount, int channels) const;
  std::string Describe() const { return _description; }

 private:
  std::shared_ptr<const void> _processor;  // OCIO::ConstCPUProcessorRcPtr, type-erased
  std::string _description;
};

/// Writes `layers` to `path` by extension: .png (first layer, RGBA 8-bit, display
/// transform applied) or .exr (all layers, 32-bit float, `metadata` as string attributes).
/// Deterministic: the same pixels give byte-identical files.
Expected<void> WriteImage(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
                          const std::map<std::string, std::string>& metadata, const DisplayTransform* display);

}  // namespace hdgltf::io

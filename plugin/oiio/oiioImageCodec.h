#pragma once
// OiioImageCodec: hdgltf's ImageCodec (imageCodec.h) on OpenImageIO.
#include "hdgltf/schema/imageCodec.h"

namespace hdgltf::oiio {

class OiioImageCodec final : public ImageCodec {
 public:
  Expected<std::shared_ptr<const ImageData>> Decode(const std::uint8_t* bytes, std::size_t size, const ImageDecodeOptions& options) override;
  Expected<ImageData> ReadFile(const std::string& path, long long maxPixels) override;
  Expected<void> WriteFile(const std::string& path, const ImageWriteSpec& spec, const void* pixels) override;
  Expected<std::unique_ptr<ImageCanvas>> CreateCanvas(int width, int height, const std::string& fontPath) override;
};

/// A canvas on an OpenImageIO ImageBuf, drawn with ImageBufAlgo (oiioCanvas.cpp).
std::unique_ptr<ImageCanvas> MakeOiioCanvas(int width, int height, const std::string& fontPath);

}  // namespace hdgltf::oiio

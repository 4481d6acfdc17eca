#include "imageOutput.h"

#include "atomicFile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "hdgltf/schema/pluginRegistry.h"

namespace hdgltf::io {
namespace {
constexpr int kPngCompressionLevel = 1;
}  // namespace

namespace {
Expected<void> WriteImageTo(const std::string& path, const std::string& ext, int width, int height, const std::vector<ImageLayer>& layers,
                            const std::map<std::string, std::string>& metadata, const std::string& colorSpace);
}  // namespace

Expected<void> WriteImage(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
                          const std::map<std::string, std::string>& metadata, const std::string& colorSpace) {
  if (layers.empty()) return MakeError(ErrorCode::InvalidValue, "nothing to write", path);
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".png" && ext != ".exr") return MakeError(ErrorCode::Unsupported, "output must be .png or .exr", path);
  // Written whole under a temporary name, then renamed (atomicFile.h).
  const std::string temporary = TemporaryPathFor(path);
  auto ok = WriteImageTo(temporary, ext, width, height, layers, metadata, colorSpace);
  if (!ok) {
    std::remove(temporary.c_str());
    Error e = ok.error();
    e.file = path;
    return e;
  }
  return CommitTemporary(temporary, path);
}

namespace {
Expected<void> WriteImageTo(const std::string& path, const std::string& ext, int width, int height, const std::vector<ImageLayer>& layers,
                            const std::map<std::string, std::string>& metadata, const std::string& colorSpace) {
  auto codec = PluginRegistry::GetInstance().GetImageCodec();
  if (!codec) return codec.error();
  const std::size_t pixels = std::size_t(width) * height;
  ImageWriteSpec spec;
  spec.width = width;
  spec.height = height;
  // Render results hold associated (premultiplied) alpha; the writer stores what each format
  // expects.
  spec.straightAlpha = false;
  if (ext == ".png") {
    const ImageLayer& color = layers.front();
    // Quantized straight from the layer (missing channels read 1).
    std::vector<std::uint8_t> bytes(pixels * 4, 255);
    const int channels = std::min(color.channels, 4);
    for (std::size_t p = 0; p < pixels; ++p) {
      for (int c = 0; c < channels; ++c) {
        bytes[p * 4 + c] = std::uint8_t(std::lround(std::clamp(color.pixels[p * color.channels + c], 0.0f, 1.0f) * 255.0f));
      }
    }
    spec.channels = 4;
    spec.format = ImageData::Format::UInt8;
    spec.attributes = {{"oiio:ColorSpace", "sRGB"}, {"Software", "hdgltf"}};
    // zlib level 1: test images favour write speed (a quarter of level 6's time at 512x512,
    // files about a fifth larger; docs/benchmarks.md). The pixels are the same either way.
    spec.intAttributes = {{"png:compressionLevel", kPngCompressionLevel}};
    return (*codec)->WriteFile(path, spec, bytes.data());
  }
  // .exr: all layers interleaved into one multi-channel float image: R,G,B,A,Z,N.X,...
  int total = 0;
  for (const auto& l : layers) {
    total += l.channels;
    for (int c = 0; c < l.channels; ++c) {
      spec.channelNames.push_back(c < int(l.channelNames.size()) ? l.channelNames[c] : l.name + "." + std::to_string(c));
    }
  }
  std::vector<float> data(pixels * total);
  for (std::size_t p = 0; p < pixels; ++p) {
    int off = 0;
    for (const auto& l : layers) {
      for (int c = 0; c < l.channels; ++c) data[p * total + off + c] = l.pixels[p * l.channels + c];
      off += l.channels;
    }
  }
  spec.channels = total;
  spec.format = ImageData::Format::Float32;
  spec.attributes = {{"compression", "zip"}, {"oiio:ColorSpace", colorSpace}, {"hdgltf:colorSpace", colorSpace}, {"Software", "hdgltf"}};
  for (const auto& kv : metadata) spec.attributes.push_back(kv);
  // (The codec writes a fixed timestamp, so files stay byte-identical run after run.)
  return (*codec)->WriteFile(path, spec, data.data());
}
}  // namespace

Expected<void> WriteImageData(const std::string& path, const ImageData& image) {
  auto codec = PluginRegistry::GetInstance().GetImageCodec();
  if (!codec) return codec.error();
  ImageWriteSpec spec;
  spec.width = image.width;
  spec.height = image.height;
  spec.channels = image.channels;
  spec.format = image.format;
  spec.straightAlpha = true;  // glTF alpha is straight
  const std::size_t bytesPerChannel = image.format == ImageData::Format::UInt8 ? 1 : image.format == ImageData::Format::UInt16 ? 2 : 4;
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() < std::size_t(image.width) * image.height * image.channels * bytesPerChannel) {
    return MakeError(ErrorCode::InvalidValue, "image data is smaller than its size says", path);
  }
  return (*codec)->WriteFile(path, spec, image.pixels.data());
}

}  // namespace hdgltf::io

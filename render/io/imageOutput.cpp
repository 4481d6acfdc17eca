#include "imageOutput.h"

#include "atomicFile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <OpenImageIO/imageio.h>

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
  try {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return MakeError(ErrorCode::ImageIO, "cannot create image writer: " + OIIO::geterror(), path);
    const std::size_t pixels = std::size_t(width) * height;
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
      OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::UINT8);
      spec.attribute("oiio:ColorSpace", "sRGB");
      spec.attribute("Software", "hdgltf");
      // zlib level 1: test images favour write speed (a quarter of level 6's time at 512x512,
      // files about a fifth larger; docs/benchmarks.md). The pixels are the same either way.
      spec.attribute("png:compressionLevel", kPngCompressionLevel);
      if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, bytes.data()) || !out->close()) {
        return MakeError(ErrorCode::ImageIO, "cannot write PNG: " + out->geterror(), path);
      }
      return {};
    }
    if (ext == ".exr") {
      // All layers interleaved into one multi-channel float image: R,G,B,A,Z,N.X,...
      int total = 0;
      std::vector<std::string> names;
      for (const auto& l : layers) {
        total += l.channels;
        for (int c = 0; c < l.channels; ++c) {
          names.push_back(c < int(l.channelNames.size()) ? l.channelNames[c] : l.name + "." + std::to_string(c));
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
      OIIO::ImageSpec spec(width, height, total, OIIO::TypeDesc::FLOAT);
      spec.channelnames = names;
      spec.alpha_channel = -1;
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] == "A") spec.alpha_channel = int(i);
        if (names[i] == "Z") spec.z_channel = int(i);
      }
      spec.attribute("compression", "zip");
      spec.attribute("oiio:ColorSpace", colorSpace);
      spec.attribute("hdgltf:colorSpace", colorSpace);
      spec.attribute("Software", "hdgltf");
      for (const auto& [k, v] : metadata) spec.attribute(k, v);
      // A fixed timestamp keeps files byte-identical run after run (OIIO would stamp "now").
      spec.attribute("DateTime", "1970:01:01 00:00:00");
      if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, data.data()) || !out->close()) {
        return MakeError(ErrorCode::ImageIO, "cannot write EXR: " + out->geterror(), path);
      }
      return {};
    }
    return MakeError(ErrorCode::Unsupported, "output must be .png or .exr", path);
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::ImageIO, e.what(), path);
  }
}
}  // namespace

}  // namespace hdgltf::io

#pragma once
// ImageCodec: reading, decoding and writing images, the role Hio's image plugins play in USD.
// hdgltf's codec is the hdOiio plugin (OpenImageIO). OpenImageIO links some 250 libraries
// (OpenCV, GDAL, FFmpeg, DCMTK, ...) whose loading takes ~0.35 s and 130 MiB, so no program
// or library links it: the plugin registry loads the codec the first time an image is
// decoded, read or written (PluginRegistry::GetImageCodec), and a command that touches no
// image (info or validate of a scene without textures) never loads it.
//   auto codec = hdgltf::PluginRegistry::GetInstance().GetImageCodec();
//   if (!codec) return codec.error();
//   ImageDecodeOptions o;  o.nameHint = "albedo.png";  o.mimeType = "image/png";
//   auto image = (*codec)->Decode(bytes, size, o);
// Implementations are thread-safe: every method may be called from many threads at once.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hdgltf/schema/api.h"
#include "hdgltf/schema/result.h"
#include "hdgltf/schema/value.h"

namespace hdgltf {

/// How to decode encoded image bytes.
struct ImageDecodeOptions {
  std::string nameHint;     ///< names the image in errors ("textures/albedo.png", "/images/3")
  std::string mimeType;     ///< "image/png", "image/jpeg", ...; the bytes' signature wins
  Token colorSpace;         ///< recorded on the result (a float image may declare itself linear)
  bool headerOnly = false;  ///< check the header only: the result has no pixels
  int maxDimension = 16384;                           ///< width and height limit
  std::size_t maxDecodedBytes = std::size_t(1) << 30;  ///< checked from the header, before allocating
};

/// Pixels to write: `channels` interleaved values of `format` per pixel, rows top to bottom.
struct ImageWriteSpec {
  int width = 0, height = 0, channels = 0;
  ImageData::Format format = ImageData::Format::UInt8;
  /// Channel names (EXR); empty: R, G, B, A. A channel named "A" is alpha, "Z" depth.
  std::vector<std::string> channelNames;
  bool straightAlpha = true;  ///< alpha is unassociated (glTF's): written as given
  /// File metadata in the order given (a later one of the same name replaces an earlier),
  /// e.g. {"Software","hdgltf"}, {"compression","zip"}, {"oiio:ColorSpace","sRGB"}.
  std::vector<std::pair<std::string, std::string>> attributes;
  std::vector<std::pair<std::string, int>> intAttributes;  ///< e.g. {"png:compressionLevel", 1}
};

/// A white RGB drawing surface for plots. Coordinates are pixels, colors 0..1 RGB.
class HDGLTF_API ImageCanvas {
 public:
  virtual ~ImageCanvas();
  virtual void Line(int x0, int y0, int x1, int y1, const float* rgb) = 0;
  virtual void Box(int x0, int y0, int x1, int y1, const float* rgb, bool filled) = 0;
  /// `text` with its baseline's left end at (x, y), `size` pixels high.
  virtual void Text(int x, int y, const std::string& text, int size, const float* rgb) = 0;
  /// Writes the canvas (format by extension, 8-bit for PNG).
  virtual Expected<void> Write(const std::string& path) = 0;
};

class HDGLTF_API ImageCodec {
 public:
  virtual ~ImageCodec();
  /// Decodes PNG, JPEG, WebP, EXR, Radiance HDR, ... bytes into 8-bit, 16-bit or float
  /// channels as stored (at most 4; no color conversion). Errors name `options.nameHint`.
  virtual Expected<std::shared_ptr<const ImageData>> Decode(const std::uint8_t* bytes, std::size_t size,
                                                            const ImageDecodeOptions& options) = 0;
  /// Reads the first subimage of a file as 32-bit float, every channel. Refuses an image of
  /// more than `maxPixels` pixels before reading any.
  virtual Expected<ImageData> ReadFile(const std::string& path, long long maxPixels) = 0;
  /// Writes `pixels` (laid out as `spec` says) to `path`, the format chosen by extension.
  /// The same pixels and attributes give the same bytes.
  virtual Expected<void> WriteFile(const std::string& path, const ImageWriteSpec& spec, const void* pixels) = 0;
  /// A white canvas; `fontPath` is the TrueType font Text draws with.
  virtual Expected<std::unique_ptr<ImageCanvas>> CreateCanvas(int width, int height, const std::string& fontPath) = 0;
};

}  // namespace hdgltf

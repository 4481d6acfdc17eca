// hdgltf's image codec on OpenImageIO: decoding glTF images from memory, reading environment
// files, writing renders, AOVs and extracted textures. OIIO exceptions become errors here.
#include "oiioImageCodec.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "hdgltf/schema/tokens.h"

namespace hdgltf::oiio {
namespace {

// Decodes run in parallel (TBB, one per texture bprim), but their transient memory is
// bounded: each decode reserves its estimated footprint and waits while the decodes in
// flight hold more than kDecodeBudget, unless none is in flight. Scanline images (PNG,
// baseline JPEG) are read in bands of kBandRows rows straight into the output, so the
// footprint is the output plus a quarter (the readers' row buffers; OpenImageIO's
// whole-image read_image would add a full working copy). Tiled images are read whole
// (twice the output); a progressive JPEG reserves three times, for the whole-image
// coefficient buffers libjpeg allocates as it opens. Two 2048^2 RGB JPEGs fit the budget
// together (docs/benchmarks.md).
constexpr std::size_t kDecodeBudget = std::size_t(32) << 20;
constexpr int kBandRows = 64;
struct DecodeBudget {
  std::mutex mutex;
  std::condition_variable freed;
  std::size_t inFlight = 0;
};
DecodeBudget& Budget() {
  static DecodeBudget b;
  return b;
}
class Reservation {
 public:
  explicit Reservation(std::size_t bytes) : _bytes(bytes) {
    DecodeBudget& b = Budget();
    std::unique_lock lock(b.mutex);
    b.freed.wait(lock, [&] { return b.inFlight == 0 || b.inFlight + _bytes <= kDecodeBudget; });
    b.inFlight += _bytes;
  }
  ~Reservation() {
    DecodeBudget& b = Budget();
    {
      std::lock_guard lock(b.mutex);
      b.inFlight -= _bytes;
    }
    b.freed.notify_all();
  }
  Reservation(const Reservation&) = delete;
  Reservation& operator=(const Reservation&) = delete;

 private:
  std::size_t _bytes;
};

// Size of a JPEG's frame when it is progressive (SOF2, or arithmetic SOF6/10/14): libjpeg then
// allocates whole-image coefficient buffers when decoding starts, inside ImageInput::open.
struct ProgressiveJpeg {
  bool progressive = false;
  std::size_t width = 0, height = 0, components = 0;
};
ProgressiveJpeg ProbeProgressiveJpeg(const std::uint8_t* b, std::size_t n) {
  ProgressiveJpeg p;
  if (n < 4 || b[0] != 0xFF || b[1] != 0xD8) return p;
  std::size_t i = 2;
  while (i + 4 <= n) {
    if (b[i] != 0xFF) return p;
    const std::uint8_t marker = b[i + 1];
    const std::size_t length = (std::size_t(b[i + 2]) << 8) | b[i + 3];
    if (marker == 0xC2 || marker == 0xC6 || marker == 0xCA || marker == 0xCE) {
      if (i + 10 > n) return p;
      p.progressive = true;
      p.height = (std::size_t(b[i + 5]) << 8) | b[i + 6];
      p.width = (std::size_t(b[i + 7]) << 8) | b[i + 8];
      p.components = b[i + 9];
      return p;
    }
    if (marker == 0xC0 || marker == 0xC1 || marker == 0xC3 || marker == 0xDA) return p;
    i += 2 + length;
  }
  return p;
}

}  // namespace

Expected<std::shared_ptr<const ImageData>> OiioImageCodec::Decode(const std::uint8_t* bytes, std::size_t size,
                                                                  const ImageDecodeOptions& options) {
  const std::string& nameHint = options.nameHint;
  const std::string& mimeType = options.mimeType;
  const Token& colorSpace = options.colorSpace;
  const std::size_t maxBytes = options.maxDecodedBytes;
  const int maxDim = options.maxDimension;
  if (!bytes || size == 0) return MakeError(ErrorCode::ImageIO, "image has no data", nameHint);
  // OpenImageIO picks the reader by file name; glTF images are PNG or JPEG by mime type.
  std::string ext = ".png";
  if (mimeType == "image/jpeg" || (size > 2 && bytes[0] == 0xFF && bytes[1] == 0xD8)) ext = ".jpg";
  else if (mimeType == "image/webp") ext = ".webp";
  else if (size > 4 && bytes[0] == 0x76 && bytes[1] == 0x2F && bytes[2] == 0x31 && bytes[3] == 0x01) ext = ".exr";
  else if (size > 2 && bytes[0] == '#' && bytes[1] == '?') ext = ".hdr";
  // A progressive JPEG's coefficient buffers (2 bytes per sample) and output are reserved
  // before opening it, since libjpeg allocates them as decoding starts.
  const ProgressiveJpeg pj = ProbeProgressiveJpeg(bytes, size);
  std::optional<Reservation> early;
  if (pj.progressive && pj.width * pj.height * pj.components <= maxBytes) {
    early.emplace(pj.width * pj.height * pj.components * 3);
  }
  OIIO::Filesystem::IOMemReader reader(const_cast<std::uint8_t*>(bytes), size);
  // glTF images carry straight (unassociated) alpha; OpenImageIO would premultiply PNGs.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  void* proxy = &reader;  // with a config, OIIO takes the proxy from it
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  auto in = OIIO::ImageInput::open("memory" + ext, &config, &reader);
  if (!in) return MakeError(ErrorCode::ImageIO, "cannot decode image: " + OIIO::geterror(), nameHint);
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.width > maxDim || spec.height > maxDim || spec.nchannels <= 0) {
    return MakeError(ErrorCode::ImageIO, "image size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                             " is outside 1.." + std::to_string(maxDim), nameHint);
  }
  auto img = std::make_shared<ImageData>();
  img->width = spec.width;
  img->height = spec.height;
  img->channels = std::min(spec.nchannels, 4);
  img->colorSpace = colorSpace;
  // Honor a file's explicit color space only where glTF leaves room for it: float images
  // (EXR/HDR) of a color role that declare themselves scene-linear Rec.709. 8-bit and
  // 16-bit PNG/JPEG color textures are sRGB by the glTF rules, whatever their metadata says.
  const bool floatImage = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF;
  if (floatImage && colorSpace != ColorSpaceTokens().raw) {
    const std::string declared = spec.get_string_attribute("oiio:ColorSpace");
    if (declared == "Linear" || declared == "linear" || declared == "lin_rec709" || declared == "lin_srgb" ||
        declared == "scene_linear") {
      img->colorSpace = ColorSpaceTokens().lin_rec709;
    }
  }
  OIIO::TypeDesc type = OIIO::TypeDesc::UINT8;
  std::size_t bytesPerChannel = 1;
  if (spec.format == OIIO::TypeDesc::UINT16) {
    type = OIIO::TypeDesc::UINT16;
    img->format = ImageData::Format::UInt16;
    bytesPerChannel = 2;
  } else if (spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF) {
    type = OIIO::TypeDesc::FLOAT;
    img->format = ImageData::Format::Float32;
    bytesPerChannel = 4;
  }
  // The header is checked before allocating: a small file cannot claim gigabytes.
  const std::size_t decodedBytes = std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(img->channels) * bytesPerChannel;
  if (decodedBytes > maxBytes) {
    return MakeError(ErrorCode::ImageIO, "image " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + " would decode to " +
                                             std::to_string(decodedBytes >> 20) + " MiB (limit " + std::to_string(maxBytes >> 20) + " MiB)",
                     nameHint);
  }
  if (options.headerOnly) return std::shared_ptr<const ImageData>(std::move(img));
  const bool tiled = spec.tile_width > 0;
  std::optional<Reservation> reservation;
  if (!early) reservation.emplace(tiled ? decodedBytes * 2 : decodedBytes + decodedBytes / 4);
  img->pixels.resize(decodedBytes);
  bool ok = true;
  if (tiled) {
    ok = in->read_image(0, 0, 0, img->channels, type, img->pixels.data());
  } else {
    const std::size_t rowBytes = decodedBytes / std::size_t(spec.height);
    for (int y = 0; ok && y < spec.height; y += kBandRows) {
      const int end = std::min(spec.height, y + kBandRows);
      ok = in->read_scanlines(0, 0, spec.y + y, spec.y + end, 0, 0, img->channels, type, img->pixels.data() + rowBytes * std::size_t(y));
    }
  }
  if (!ok) return MakeError(ErrorCode::ImageIO, "cannot decode image: " + in->geterror(), nameHint);
  in->close();
  return std::shared_ptr<const ImageData>(std::move(img));
}

Expected<ImageData> OiioImageCodec::ReadFile(const std::string& path, long long maxPixels) {
  auto fail = [&](const std::string& why) { return MakeError(ErrorCode::ImageIO, why, path); };
  try {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
      std::string why = OIIO::geterror();
      if (why.empty()) why = "cannot open";
      return fail("cannot read image: " + why.substr(0, why.find('\n')));
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || spec.nchannels <= 0) return fail("not a 2D image");
    if (static_cast<long long>(spec.width) * spec.height > maxPixels) {
      return fail("image of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + " pixels is larger than the limit");
    }
    ImageData image;
    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.nchannels;
    image.format = ImageData::Format::Float32;
    image.pixels.resize(std::size_t(spec.width) * spec.height * spec.nchannels * sizeof(float));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
      std::string why = in->geterror();
      return fail("cannot read pixels: " + why.substr(0, why.find('\n')));
    }
    return image;
  } catch (const std::exception& e) {
    return fail(std::string("cannot read image: ") + e.what());
  }
}

Expected<void> OiioImageCodec::WriteFile(const std::string& path, const ImageWriteSpec& spec, const void* pixels) {
  try {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) return MakeError(ErrorCode::ImageIO, "cannot create image writer: " + OIIO::geterror(), path);
    const OIIO::TypeDesc type = spec.format == ImageData::Format::UInt8    ? OIIO::TypeDesc::UINT8
                                : spec.format == ImageData::Format::UInt16 ? OIIO::TypeDesc::UINT16
                                                                           : OIIO::TypeDesc::FLOAT;
    OIIO::ImageSpec s(spec.width, spec.height, spec.channels, type);
    if (!spec.channelNames.empty()) {
      s.channelnames = spec.channelNames;
      s.alpha_channel = -1;
      for (std::size_t i = 0; i < spec.channelNames.size(); ++i) {
        if (spec.channelNames[i] == "A") s.alpha_channel = int(i);
        if (spec.channelNames[i] == "Z") s.z_channel = int(i);
      }
    }
    if (spec.straightAlpha) s.attribute("oiio:UnassociatedAlpha", 1);
    // A fixed timestamp unless the caller gives one: OpenImageIO would stamp the time of the
    // write (EXR capDate), and the same pixels and attributes must give the same bytes
    // whenever they are written.
    s.attribute("DateTime", "1970:01:01 00:00:00");
    for (const auto& [k, v] : spec.attributes) s.attribute(k, v);
    for (const auto& [k, v] : spec.intAttributes) s.attribute(k, v);
    if (!out->open(path, s) || !out->write_image(type, pixels) || !out->close()) {
      return MakeError(ErrorCode::ImageIO, std::string("cannot write ") + out->format_name() + " image: " + out->geterror(), path);
    }
    return {};
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::ImageIO, e.what(), path);
  }
}

Expected<std::unique_ptr<ImageCanvas>> OiioImageCodec::CreateCanvas(int width, int height, const std::string& fontPath) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    return MakeError(ErrorCode::InvalidValue, "canvas size " + std::to_string(width) + "x" + std::to_string(height) + " is outside 1..16384");
  }
  return MakeOiioCanvas(width, height, fontPath);
}

}  // namespace hdgltf::oiio

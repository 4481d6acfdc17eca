// The validation pass: images, from their encoded bytes (headers only; nothing is decoded).
#include <algorithm>
#include <cstring>

#include "validator.h"

namespace hdgltf::gltf {
namespace {

struct Probe {
  std::string mime;         // recognized format ("" when not recognized)
  std::string invalid;      // why the header is invalid ("" when not)
  bool truncated = false;   // the stream ends inside the header
  std::uint32_t width = 0, height = 0;
};

std::uint32_t Be32(const std::uint8_t* p) { return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3]; }
std::uint32_t Le32(const std::uint8_t* p) { return std::uint32_t(p[3]) << 24 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[1]) << 8 | p[0]; }

// PNG: the signature, then IHDR first (13 bytes of data: width, height, depth, color type, ...).
void ProbePng(const std::uint8_t* d, std::size_t n, Probe& p) {
  if (n < 33) return void(p.truncated = true);
  if (Be32(d + 8) != 13 || std::memcmp(d + 12, "IHDR", 4) != 0) return void(p.invalid = "the first chunk is not a 13-byte IHDR");
  p.width = Be32(d + 16);
  p.height = Be32(d + 20);
  if (!p.width || !p.height) p.invalid = "zero width or height";
}

// JPEG: markers from SOI to the first start-of-frame (SOF0..SOF15 but DHT, JPG, DAC).
void ProbeJpeg(const std::uint8_t* d, std::size_t n, Probe& p) {
  std::size_t at = 2;
  while (true) {
    if (at + 4 > n) return void(p.truncated = true);
    if (d[at] != 0xFF) return void(p.invalid = "a marker was expected at byte " + std::to_string(at));
    const std::uint8_t m = d[at + 1];
    if (m == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if ((m >= 0xD0 && m <= 0xD7) || m == 0x01) {  // standalone markers: no length
      at += 2;
      continue;
    }
    const std::size_t length = std::size_t(d[at + 2]) << 8 | d[at + 3];
    if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
      if (at + 9 > n) return void(p.truncated = true);
      p.height = std::uint32_t(d[at + 5]) << 8 | d[at + 6];
      p.width = std::uint32_t(d[at + 7]) << 8 | d[at + 8];
      if (!p.width || !p.height) p.invalid = "zero width or height";
      return;
    }
    if (m == 0xD9 || m == 0xDA) return void(p.invalid = "no frame header before the scan");
    if (length < 2) return void(p.invalid = "a segment length below 2 at byte " + std::to_string(at));
    at += 2 + length;
  }
}

// WebP: RIFF, its size, WEBP, then a VP8/VP8L/VP8X chunk.
void ProbeWebp(const std::uint8_t* d, std::size_t n, Probe& p) {
  if (n < 30) return void(p.truncated = true);
  if (std::memcmp(d + 12, "VP8", 3) != 0) return void(p.invalid = "no VP8, VP8L or VP8X chunk");
  if (Le32(d + 4) + 8 > n) p.truncated = true;
  if (d[15] == 'X') {
    p.width = 1 + (std::uint32_t(d[24]) | std::uint32_t(d[25]) << 8 | std::uint32_t(d[26]) << 16);
    p.height = 1 + (std::uint32_t(d[27]) | std::uint32_t(d[28]) << 8 | std::uint32_t(d[29]) << 16);
  } else if (d[15] == 'L') {
    const std::uint32_t bits = Le32(d + 21);
    p.width = 1 + (bits & 0x3FFF);
    p.height = 1 + ((bits >> 14) & 0x3FFF);
  } else if (d[15] == ' ') {
    p.width = (std::uint32_t(d[26]) | std::uint32_t(d[27]) << 8) & 0x3FFF;
    p.height = (std::uint32_t(d[28]) | std::uint32_t(d[29]) << 8) & 0x3FFF;
  } else {
    p.invalid = "no VP8, VP8L or VP8X chunk";
  }
}

Probe ProbeImage(const std::uint8_t* d, std::size_t n) {
  static const std::uint8_t png[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  static const std::uint8_t ktx2[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
  Probe p;
  if (n >= 8 && std::memcmp(d, png, 8) == 0) {
    p.mime = "image/png";
    ProbePng(d, n, p);
  } else if (n >= 3 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF) {
    p.mime = "image/jpeg";
    ProbeJpeg(d, n, p);
  } else if (n >= 12 && std::memcmp(d, "RIFF", 4) == 0 && std::memcmp(d + 8, "WEBP", 4) == 0) {
    p.mime = "image/webp";
    ProbeWebp(d, n, p);
  } else if (n >= 12 && std::memcmp(d, ktx2, 12) == 0) {
    p.mime = "image/ktx2";
    if (n < 28) p.truncated = true;
    else p.width = Le32(d + 20), p.height = std::max<std::uint32_t>(1, Le32(d + 24));
  } else if (n < 12) {
    p.truncated = n > 0 && (d[0] == 0x89 || d[0] == 0xFF || d[0] == 'R' || d[0] == 0xAB);
  }
  return p;
}

bool Uses(const nlohmann::json& gltf, const char* extension) {
  const auto used = gltf.find("extensionsUsed");
  return used != gltf.end() && used->is_array() && std::find(used->begin(), used->end(), extension) != used->end();
}

}  // namespace

void ValidateImages(const nlohmann::json& gltf, const std::vector<ImageBytes>& images, const std::string& file, std::vector<Diagnostic>& out) {
  const auto list = gltf.find("images");
  if (list == gltf.end() || !list->is_array()) return;
  for (std::size_t i = 0; i < list->size() && i < images.size(); ++i) {
    const nlohmann::json& img = (*list)[i];
    const ImageBytes& bytes = images[i];
    if (!img.is_object() || !bytes.data) continue;
    const std::string ptr = "/images/" + std::to_string(i);
    auto add = [&](Severity s, const char* code, const std::string& message) { out.push_back({s, message, file, ptr, code}); };
    const Probe p = ProbeImage(bytes.data, bytes.size);
    // The declared type: mimeType, else a data URI's media type.
    std::string declared = img.value("mimeType", std::string());
    const std::string uri = img.value("uri", std::string());
    if (declared.empty() && uri.rfind("data:", 0) == 0) declared = uri.substr(5, uri.find_first_of(";,") - 5);
    if (p.mime.empty()) {
      if (p.truncated) add(Severity::Error, "IMAGE_UNEXPECTED_EOS", "unexpected end of image stream (" + std::to_string(bytes.size) + " bytes)");
      else add(Severity::Warning, "IMAGE_UNRECOGNIZED_FORMAT", "image format not recognized");
      continue;
    }
    if (!declared.empty() && declared != p.mime) {
      add(Severity::Error, "IMAGE_MIME_TYPE_INVALID", "recognized image format '" + p.mime + "' does not match declared image format '" + declared + "'");
    }
    if ((p.mime == "image/webp" && !Uses(gltf, "EXT_texture_webp")) || (p.mime == "image/ktx2" && !Uses(gltf, "KHR_texture_basisu"))) {
      add(Severity::Error, "IMAGE_NON_ENABLED_MIME_TYPE", "'" + p.mime + "' MIME type requires an extension");
    }
    if (p.truncated) add(Severity::Error, "IMAGE_UNEXPECTED_EOS", "unexpected end of image stream (" + std::to_string(bytes.size) + " bytes)");
    else if (!p.invalid.empty()) add(Severity::Error, "IMAGE_DATA_INVALID", "image data is invalid: " + p.invalid);
    else if (p.width && p.height && ((p.width & (p.width - 1)) || (p.height & (p.height - 1)))) {
      add(Severity::Info, "IMAGE_NPOT_DIMENSIONS", "image has non-power-of-two dimensions: " + std::to_string(p.width) + "x" + std::to_string(p.height));
    }
  }
}

}  // namespace hdgltf::gltf

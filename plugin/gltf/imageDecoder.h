#pragma once
// Decodes encoded image bytes (PNG, JPEG, ... whatever the image codec reads: the hdOiio plugin,
// OpenImageIO) into ImageData.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hdgltf/schema/result.h"
#include "hdgltf/schema/value.h"

namespace hdgltf::gltf {

/// Largest decoded image accepted (checked from the header, before any allocation).
inline constexpr std::size_t kMaxDecodedImageBytes = std::size_t(1) << 30;
/// Largest width or height accepted.
inline constexpr int kMaxImageDimension = 16384;

/// `nameHint` names the image in errors and picks the format by extension when the bytes
/// do not (".png", ".jpg"). The color space is recorded, never guessed from bit depth.
/// Pixel dimensions above 16384 or images over 1 GiB are rejected.
Expected<std::shared_ptr<const ImageData>> DecodeImage(const std::uint8_t* bytes, std::size_t size, const std::string& nameHint,
                                                       const std::string& mimeType, const Token& colorSpace);

/// The ImageCache key of a decode: a 128-bit fingerprint of the encoded bytes with their size,
/// MIME type and color space (everything DecodeImage's result depends on but the name).
std::string ImageCacheKey(const std::uint8_t* bytes, std::size_t size, const std::string& mimeType, const Token& colorSpace);

/// Checks that the bytes open as an image within the same limits, reading only the header.
Expected<void> ProbeImage(const std::uint8_t* bytes, std::size_t size, const std::string& nameHint, const std::string& mimeType);

}  // namespace hdgltf::gltf

#include "imageDecoder.h"

#include <cstdio>

#include <openssl/evp.h>

#include "hdgltf/schema/pluginRegistry.h"

namespace hdgltf::gltf {
namespace {

// Decoding goes through the process's image codec (the hdOiio plugin), which the registry
// loads on the first image: a scene without images never loads OpenImageIO.
Expected<std::shared_ptr<const ImageData>> Decode(const std::uint8_t* bytes, std::size_t size, const std::string& nameHint,
                                                  const std::string& mimeType, const Token& colorSpace, bool headerOnly) {
  if (!bytes || size == 0) return MakeError(ErrorCode::ImageIO, "image has no data", nameHint);
  auto codec = PluginRegistry::GetInstance().GetImageCodec();
  if (!codec) {
    Error e = codec.error();
    e.message = "cannot decode image: " + e.message;
    e.file = nameHint;
    return e;
  }
  ImageDecodeOptions options;
  options.nameHint = nameHint;
  options.mimeType = mimeType;
  options.colorSpace = colorSpace;
  options.headerOnly = headerOnly;
  options.maxDimension = kMaxImageDimension;
  options.maxDecodedBytes = kMaxDecodedImageBytes;
  return (*codec)->Decode(bytes, size, options);
}

}  // namespace

Expected<std::shared_ptr<const ImageData>> DecodeImage(const std::uint8_t* bytes, std::size_t size, const std::string& nameHint,
                                                       const std::string& mimeType, const Token& colorSpace) {
  return Decode(bytes, size, nameHint, mimeType, colorSpace, false);
}

std::string ImageCacheKey(const std::uint8_t* bytes, std::size_t size, const std::string& mimeType, const Token& colorSpace) {
  // SHA-256 (OpenSSL) of the encoded bytes, the first 128 bits kept.
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (!EVP_Digest(bytes, size, digest, &length, EVP_sha256(), nullptr) || length < 16) return {};  // no key: not cached
  char text[64];
  for (int i = 0; i < 16; ++i) std::snprintf(text + 2 * i, 3, "%02x", digest[i]);
  return std::string(text) + ":" + std::to_string(size) + ":" + mimeType + ":" + colorSpace.GetString();
}

Expected<void> ProbeImage(const std::uint8_t* bytes, std::size_t size, const std::string& nameHint, const std::string& mimeType) {
  auto header = Decode(bytes, size, nameHint, mimeType, Token(), true);
  if (!header) return header.error();
  return {};
}

}  // namespace hdgltf::gltf

#pragma once
// The validation pass (`hdgltf validate`): the glTF 2.0 specification's rules over the JSON
// document, separate from loading. Each message carries a code in the official
// glTF-Validator's public vocabulary, a severity and the JSON pointer of what it is about.
// The JSON rules need only the document; the data rules (accessor bounds against the data,
// finite floats, animation inputs, quaternions) also read the buffers' bytes.
//   auto messages = gltf::ValidateDocument(json, "a.gltf");
//   gltf::ValidateData(json, buffers, "a.gltf", messages);
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hdgltf/schema/result.h"

namespace hdgltf::gltf {

/// Schema and semantic rules of the document (types, required properties, enums, ranges,
/// patterns, references, extensions, hierarchy, meshes, accessors, buffer views, cameras,
/// images, materials, skins, animations). Messages have file, code, severity and pointer.
std::vector<Diagnostic> ValidateDocument(const nlohmann::json& gltf, const std::string& file);

/// Data rules over buffers[i]'s bytes (null or short: that buffer is skipped): min/max
/// against the values, NaN and infinity, animation inputs (non-negative, increasing) and
/// rotation outputs (unit quaternions). Appends to `out`.
void ValidateData(const nlohmann::json& gltf, const std::vector<const std::vector<unsigned char>*>& buffers,
                  const std::string& file, std::vector<Diagnostic>& out);

/// One image's encoded bytes (null: not read).
struct ImageBytes {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// Image rules over images[i]'s encoded bytes: the format recognized from the content
/// (PNG, JPEG, WebP, KTX2) against the declared MIME type, a format that needs an
/// extension, headers cut short or invalid, and non-power-of-two sizes. Appends to `out`.
void ValidateImages(const nlohmann::json& gltf, const std::vector<ImageBytes>& images, const std::string& file,
                    std::vector<Diagnostic>& out);

/// Reads `size` bytes at `offset` of a file into `out` (false past its end).
using ByteReader = std::function<bool(std::uint64_t offset, std::size_t size, std::uint8_t* out)>;

/// The GLB container (§4.4) of a file of `fileSize` bytes: header (magic, version, length),
/// chunk headers, lengths and alignment, chunk order, types and duplicates, bytes after
/// the declared length; then, with its JSON chunk parsed (`gltf`, may be discarded), buffer
/// 0 against the BIN chunk and URIs inside a GLB. Reads only headers and the JSON chunk.
std::vector<Diagnostic> ValidateGlb(std::uint64_t fileSize, const ByteReader& read, const std::string& file);

}  // namespace hdgltf::gltf

#pragma once
// Geometry decompression before parsing: KHR_draco_mesh_compression (libdraco) and
// EXT_meshopt_compression / KHR_meshopt_compression (libmeshoptimizer).
// The Debian tinygltf is built without Draco and knows nothing of meshopt, so the asset's
// JSON is rewritten into plain glTF: every compressed bufferView / primitive is decoded
// into one new binary buffer, accessors point at the decoded data, the compression
// extensions are removed and unreferenced (fallback) buffers are dropped. The result is the
// JSON plus its new buffer 0, which the loader hands to tinygltf like a GLB's BIN chunk;
// external buffers and images keep their relative URIs. Decoded sizes are bounded before
// anything is allocated.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hdgltf/schema/result.h"

namespace hdgltf::gltf {

/// Reads the bytes of an external buffer by (already checked) relative URI.
using BufferFileReader = std::function<Expected<std::vector<std::uint8_t>>(const std::string& uri, const std::string& pointer)>;

/// True when the asset uses a compression extension this pass expands.
bool UsesGeometryCompression(const nlohmann::json& gltf);

/// The rewritten asset: JSON whose buffer 0 (no uri) is `bin`.
struct ExpandedAsset {
  nlohmann::json json;
  std::vector<std::uint8_t> bin;
};

/// Expands compressed geometry of `gltf` (the parsed JSON; `glbBin` is the GLB BIN chunk or
/// null). Returns the rewritten asset, or an error naming file and pointer.
Expected<ExpandedAsset> ExpandGeometryCompression(nlohmann::json gltf, const std::vector<std::uint8_t>* glbBin,
                                                  const std::string& file, const BufferFileReader& readFile);

/// Decoded-size limit of one compressed view, from its compressed size (see compression.cpp).
std::uint64_t MaxDecodedBytes(std::uint64_t compressedBytes);

}  // namespace hdgltf::gltf

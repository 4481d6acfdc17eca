#pragma once
// What the loader checks on the raw asset before tinygltf parses it: the GLB container
// (header and chunk lengths, §4.4), buffer/image URIs (security: data: or relative inside the
// asset's directory), and, when tinygltf fails, the JSON pointer its message refers to.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hdgltf/schema/result.h"

namespace hdgltf::gltf {

/// The asset's JSON (and, for GLB, its BIN chunk), parsed once before tinygltf sees it.
struct Prepass {
  nlohmann::json json = nlohmann::json::value_t::discarded;  // discarded: does not parse
  std::vector<std::uint8_t> glbBin;                          // the GLB BIN chunk
  bool hasBin = false;
  std::vector<std::string> warnings;  // allowed departures (bytes after a GLB's length)
};

/// Splits and checks a GLB (`binary`) or parses a .gltf; GLB structure errors are fatal.
Expected<Prepass> ParseForPrepass(const std::vector<std::uint8_t>& bytes, bool binary, const std::string& file);

/// The same for a GLB file on disk, reading only its JSON chunk and its BIN chunk (straight
/// into Prepass::glbBin: the file is never held twice).
Expected<Prepass> ReadGlbFile(const std::string& path, std::uint64_t fileSize, const std::string& file);

/// Refuses buffer/image URIs that leave the asset's directory (absolute, "..", schemes).
std::optional<Error> CheckUris(const nlohmann::json& gltf, const std::string& file);

std::string PercentDecode(const std::string& s);

/// glTF's JSON schema types its indices, counts, offsets and enums "integer", and JSON
/// Schema counts a number with a zero fraction (3.0, 1e2) as an integer; tinygltf does not.
/// Rewrites such numbers in `json` (text) as plain integers where the schema asks for an
/// integer (outside `extras`), in place; returns how many it rewrote.
std::size_t NormalizeIntegerFloats(std::string& json);

/// The JSON pointer a tinygltf error message is about ("accessor[3] ..." -> /accessors/3,
/// a missing file -> the buffer or image whose uri names it); "" when it cannot tell.
std::string PointerForTinygltfError(const std::string& message, const nlohmann::json& gltf);

}  // namespace hdgltf::gltf

#pragma once
// SHA-256 (OpenSSL's libcrypto) as lowercase hex: the output hashes of batch reports, so
// that `sha256sum FILE` gives the same string.
#include <string>
#include <string_view>

#include "hdgltf/schema/result.h"

namespace hdgltf::cli {

std::string Sha256Hex(std::string_view bytes);
/// The file's digest, read in blocks; an error names the file.
Expected<std::string> Sha256OfFile(const std::string& path);

}  // namespace hdgltf::cli

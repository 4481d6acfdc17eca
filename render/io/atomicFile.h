#pragma once
// Outputs appear whole or not at all: each is written to a temporary file beside it (same
// directory, so the rename is atomic on POSIX file systems) and renamed over the final name.
// A process killed mid-write leaves at most the temporary ".NAME.hdgltf-tmp-PID.EXT", never a
// truncated NAME.
#include <string>
#include <string_view>

#include "hdgltf/schema/result.h"

namespace hdgltf::io {

/// The temporary name this process writes `path` under: the same directory and extension
/// (writers that pick a format by extension still do), hidden, tagged with the process id.
std::string TemporaryPathFor(const std::string& path);
/// Renames `temporary` to `path` (replacing it); on failure removes `temporary`.
Expected<void> CommitTemporary(const std::string& temporary, const std::string& path);
/// Writes `bytes` to `path` through a temporary file.
Expected<void> WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace hdgltf::io

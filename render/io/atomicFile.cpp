#include "atomicFile.h"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace hdgltf::io {
namespace fs = std::filesystem;

std::string TemporaryPathFor(const std::string& path) {
  const fs::path p(path);
  const std::string name = "." + p.filename().string() + ".hdgltf-tmp-" + std::to_string(::getpid()) + p.extension().string();
  return (p.parent_path() / name).string();
}

Expected<void> CommitTemporary(const std::string& temporary, const std::string& path) {
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temporary.c_str());
    return MakeError(ErrorCode::ImageIO, "cannot rename the finished output into place: " + why, path);
  }
  return {};
}

Expected<void> WriteFileAtomically(const std::string& path, std::string_view bytes) {
  const std::string temporary = TemporaryPathFor(path);
  {
    std::ofstream f(temporary, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.flush();
    if (!f) {
      f.close();
      std::remove(temporary.c_str());
      return MakeError(ErrorCode::ImageIO, "cannot write the output file", path);
    }
  }
  return CommitTemporary(temporary, path);
}

}  // namespace hdgltf::io

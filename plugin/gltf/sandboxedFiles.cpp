#include "sandboxedFiles.h"

#include <cstdint>
#include <filesystem>
#include <fstream>

#include <tiny_gltf.h>

namespace hdgltf::gltf {
namespace fs = std::filesystem;

namespace {
bool IsVirtual(const std::string& path, const std::string& name) {
  return path.size() >= name.size() && path.compare(path.size() - name.size(), name.size(), name) == 0 &&
         (path.size() == name.size() || path[path.size() - name.size() - 1] == '/');
}
bool IsGlbBin(const FsGuard& g, const std::string& path) { return g.glbBin && IsVirtual(path, kGlbBinName); }

}  // namespace

bool GuardedFileExists(const std::string& path, void* user) {
  auto* g = static_cast<FsGuard*>(user);
  if (IsGlbBin(*g, path) || IsVirtual(path, kEmptyBufferName)) return true;
  if (g->base.empty()) return false;
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string GuardedExpand(const std::string& path, void*) { return path; }

bool GuardedRead(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto* g = static_cast<FsGuard*>(user);
  if (IsGlbBin(*g, path)) {
    out->swap(*g->glbBin);
    g->glbBin = nullptr;  // read once
    return true;
  }
  if (IsVirtual(path, kEmptyBufferName)) {
    out->assign(1, 0);
    return true;
  }
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(path, ec);
  const std::string c = canon.string();
  if (g->base.empty() || ec || c.compare(0, g->base.size(), g->base) != 0) {
    if (err) *err += "refusing to read '" + path + "': outside the asset's directory";
    return false;
  }
  std::ifstream f(c, std::ios::binary | std::ios::ate);
  if (!f) {
    if (err) *err += "cannot read '" + path + "'";
    return false;
  }
  const std::streamoff size = f.tellg();
  if (size < 0 || size > (std::streamoff(1) << 32)) {
    if (err) *err += "'" + path + "' is too large";
    return false;
  }
  out->resize(std::size_t(size));
  f.seekg(0);
  f.read(reinterpret_cast<char*>(out->data()), size);
  return bool(f);
}

bool GuardedWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not allowed";
  return false;
}

// tinygltf image callback: keep the encoded bytes; decoding happens later, only if used.
// Images inside a buffer (GLB, bufferView) are kept as views of it, not copied.
bool StoreEncodedImage(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                       const unsigned char* bytes, int size, void* user) {
  auto* sink = static_cast<ImageSink*>(user);
  if (index < 0) return false;
  if (std::size_t(index) >= sink->images->size()) sink->images->resize(std::size_t(index) + 1);
  auto& e = (*sink->images)[std::size_t(index)];
  const std::size_t n = std::size_t(std::max(size, 0));
  e = {};
  // Bytes inside a loaded buffer are referenced (a buffer view's image); tinygltf does not
  // check that the view fits its buffer, so one that starts inside and runs past the end is
  // refused here. Anything else (a decoded data URI) is tinygltf's own copy.
  const auto at = reinterpret_cast<std::uintptr_t>(bytes);
  for (const tinygltf::Buffer& b : sink->model->buffers) {
    const auto begin = reinterpret_cast<std::uintptr_t>(b.data.data()), end = begin + b.data.size();
    if (b.data.empty() || at < begin || at >= end) continue;
    if (n > end - at) {
      if (err) *err += "image " + std::to_string(index) + ": its buffer view (" + std::to_string(n) + " bytes at byte " + std::to_string(at - begin) +
                       ") runs past the end of its buffer (" + std::to_string(b.data.size()) + " bytes)\n";
      return false;
    }
    e.data = bytes;
    e.size = n;
    break;
  }
  if (!e.data) {
    e.owned.assign(bytes, bytes + n);
    e.data = e.owned.data();
    e.size = n;
  }
  image->as_is = true;
  return true;
}

}  // namespace hdgltf::gltf

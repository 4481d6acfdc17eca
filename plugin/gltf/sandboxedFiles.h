#pragma once
// Sandboxed file access for tinygltf: an asset reads files only below its own directory,
// writes nothing, and a GLB's BIN chunk is handed over without a copy. Images are kept
// encoded (decoded later, only if a visible material samples them).
#include <cstdint>
#include <string>
#include <vector>

#include "gltfSceneDelegate.h"

namespace tinygltf {
class Model;
struct Image;
}

namespace hdgltf::gltf {

/// Reads files only below `base` (the asset's directory, with a trailing separator).
struct FsGuard {
  std::string base;
  std::vector<std::uint8_t>* glbBin = nullptr;  // the GLB's BIN chunk, read as kGlbBinName
};

/// The file name buffer 0 of a GLB is given, so that tinygltf takes the BIN chunk through
/// the file callbacks (swapped in, not copied).
inline constexpr const char* kGlbBinName = "hdgltf-glb-bin-chunk.bin";
/// The file name a .gltf buffer without uri (and without readers) is given: one zero byte.
inline constexpr const char* kEmptyBufferName = "hdgltf-empty-buffer.bin";

// tinygltf FsCallbacks; `user` is an FsGuard.
bool GuardedFileExists(const std::string& path, void* user);
std::string GuardedExpand(const std::string& path, void* user);
bool GuardedRead(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user);
bool GuardedWrite(std::string* err, const std::string& path, const std::vector<unsigned char>& data, void* user);

/// tinygltf image callback: keeps the encoded bytes (views of a parsed buffer when the image
/// lives in one). `user` is an ImageSink.
struct ImageSink {
  std::vector<GltfSceneDelegate::EncodedImage>* images;
  const tinygltf::Model* model;
};
bool StoreEncodedImage(tinygltf::Image* image, int index, std::string* err, std::string* warn, int reqWidth, int reqHeight,
                       const unsigned char* bytes, int size, void* user);

}  // namespace hdgltf::gltf

#pragma once
// Material translation behind a small interface (architecture convention 7), so another
// material model can be registered. The glTF metallic-roughness translator builds networks
// of gltf_pbr + gltf_* texture nodes + MaterialX math nodes (schema/nodedefs/*.json).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hdgltf/schema/materialNetwork.h"
#include "hdgltf/schema/result.h"

namespace tinygltf {
class Model;
}

namespace hdgltf::gltf {

/// Returns the texture bprim path for glTF texture `textureIndex` decoded in `colorSpace`,
/// or an empty path when the texture is invalid (a diagnostic is then recorded).
using TextureResolver = std::function<PrimPath(int textureIndex, const Token& colorSpace, const std::string& pointer)>;

class MaterialTranslator {
 public:
  virtual ~MaterialTranslator() = default;
  /// Network for glTF material `materialIndex` (-1: the spec's default material) at `path`.
  virtual MaterialNetwork Translate(const tinygltf::Model& model, int materialIndex, const PrimPath& path,
                                    const TextureResolver& textures, std::vector<Diagnostic>& diagnostics) = 0;
};

std::unique_ptr<MaterialTranslator> CreateMetallicRoughnessTranslator(const std::string& file);

}  // namespace hdgltf::gltf

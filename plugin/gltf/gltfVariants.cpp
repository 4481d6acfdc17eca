// KHR_materials_variants: the root lists named variants; a primitive maps some of them to
// other materials. The selected variant (SceneLoadOptions::materialVariant at load, or
// SetMaterialVariant later) picks each primitive's material; a variant a primitive does not
// map leaves it its own. Only the selected bindings are translated and inserted: another
// variant's materials and textures cost nothing until it is selected.
#include <string>

#include <tiny_gltf.h>

#include "gltfSceneDelegate.h"
#include "gltfSceneTypes.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::gltf {
namespace {

const std::string kVariants = "KHR_materials_variants";  // a literal key would build a string per lookup

}  // namespace

Expected<void> GltfSceneDelegate::ReadMaterialVariants(const std::string& selected) {
  _variantNames.clear();
  _variant = -1;
  const std::string ptr = "/extensions/" + kVariants + "/variants";
  if (auto it = _model->extensions.find(kVariants); it != _model->extensions.end()) {
    const tinygltf::Value& list = it->second.Get("variants");
    if (list.IsArray()) {
      for (std::size_t i = 0; i < list.ArrayLen(); ++i) {
        const tinygltf::Value& name = list.Get(int(i)).Get("name");
        if (!name.IsString()) Warn("material variant has no name; named variant" + std::to_string(i), ptr + "/" + std::to_string(i) + "/name");
        _variantNames.push_back(name.IsString() ? name.Get<std::string>() : "variant" + std::to_string(i));
      }
    } else {
      Warn("KHR_materials_variants has no variants array; ignored", "/extensions/" + kVariants);
    }
  }
  if (selected.empty()) return {};
  _variant = FindMaterialVariant(selected);
  if (_variant < 0) return UnknownVariant(selected, _variantNames.empty() ? std::string() : ptr);
  return {};
}

Error GltfSceneDelegate::UnknownVariant(const std::string& name, const std::string& pointer) const {
  std::string names;
  for (const std::string& n : _variantNames) names += (names.empty() ? "" : ", ") + n;
  return MakeError(ErrorCode::InvalidValue,
                   "no material variant named '" + name + "' (" + (names.empty() ? "the scene has none" : "variants: " + names) + ")", _file,
                   pointer);
}

int GltfSceneDelegate::FindMaterialVariant(const std::string& name) const {
  for (std::size_t i = 0; i < _variantNames.size(); ++i) {
    if (_variantNames[i] == name) return int(i);
  }
  return -1;
}

GltfSceneDelegate::VariantMappings GltfSceneDelegate::ReadVariantMappings(const tinygltf::Primitive& prim, int meshIndex, int primIndex) {
  VariantMappings out;
  auto it = prim.extensions.find(kVariants);
  if (it == prim.extensions.end()) return out;
  const std::string ptr = "/meshes/" + std::to_string(meshIndex) + "/primitives/" + std::to_string(primIndex) + "/extensions/" + kVariants + "/mappings";
  const tinygltf::Value& mappings = it->second.Get("mappings");
  if (!mappings.IsArray()) {
    Warn("KHR_materials_variants on a primitive has no mappings array; ignored", ptr);
    return out;
  }
  for (std::size_t k = 0; k < mappings.ArrayLen(); ++k) {
    const tinygltf::Value& m = mappings.Get(int(k));
    const std::string at = ptr + "/" + std::to_string(k);
    const tinygltf::Value& material = m.Get("material");
    if (!material.IsInt() || material.GetNumberAsInt() < 0 || std::size_t(material.GetNumberAsInt()) >= _model->materials.size()) {
      Warn("mapping names no existing material; ignored", at + "/material");
      continue;
    }
    const tinygltf::Value& variants = m.Get("variants");
    if (!variants.IsArray()) {
      Warn("mapping has no variants array; ignored", at + "/variants");
      continue;
    }
    for (std::size_t v = 0; v < variants.ArrayLen(); ++v) {
      const tinygltf::Value& index = variants.Get(int(v));
      const int variant = index.IsInt() ? index.GetNumberAsInt() : -1;
      if (variant < 0 || std::size_t(variant) >= _variantNames.size()) {
        Warn("mapping names no existing variant; ignored", at + "/variants/" + std::to_string(v));
        continue;
      }
      bool mapped = false;
      for (const auto& [existing, mat] : out) mapped = mapped || existing == variant;
      if (mapped) {
        Warn("variant " + std::to_string(variant) + " is mapped twice on this primitive; the first mapping is used",
             at + "/variants/" + std::to_string(v));
        continue;
      }
      out.push_back({variant, material.GetNumberAsInt()});
    }
  }
  return out;
}

int GltfSceneDelegate::MaterialIndexFor(int defaultMaterial, const VariantMappings& mappings, int variant) {
  for (const auto& [v, material] : mappings) {
    if (v == variant) return material;
  }
  return defaultMaterial;
}

void GltfSceneDelegate::BindMaterial(Mesh& mesh, int materialIndex) {
  mesh.materialId = MaterialPathFor(materialIndex);
  mesh.doubleSided = materialIndex >= 0 && _model->materials[std::size_t(materialIndex)].doubleSided;
}

std::string GltfSceneDelegate::GetMaterialVariant() const { return _variant >= 0 ? _variantNames[std::size_t(_variant)] : std::string(); }

Expected<void> GltfSceneDelegate::SetMaterialVariant(const std::string& name) {
  const int variant = name.empty() ? -1 : FindMaterialVariant(name);
  if (!name.empty() && variant < 0) return UnknownVariant(name, {});
  if (variant == _variant) return {};
  FinishPrefetch();  // edits never race the background decodes
  _variant = variant;
  for (const auto& [id, mappings] : _variantMeshes) {
    Mesh& mesh = *_meshes.at(id);
    const PrimPath before = mesh.materialId;
    const std::size_t materials = _materials.size();
    BindMaterial(mesh, MaterialIndexFor(mesh.defaultMaterial, mappings, variant));
    // A material no prim used before: translated now, and it enters the index.
    if (_index && _materials.size() != materials) _index->InsertSprim(PrimTypeTokens().material, this, mesh.materialId);
    if (_index && mesh.materialId != before) {
      _index->GetChangeTracker().MarkRprimDirty(id, RprimDirtyBits::DirtyMaterialId | RprimDirtyBits::DirtyDoubleSided);
    }
  }
  InsertVisibleTextures(true);  // the textures the newly bound materials read
  return {};
}

}  // namespace hdgltf::gltf

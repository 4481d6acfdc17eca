// The validation pass: where extension objects may appear (UNEXPECTED_EXTENSION_OBJECT).
// Each ratified extension's specification names the glTF objects it extends; an extension
// object anywhere else is an error. Extensions not listed here are not judged.
#include <regex>

#include "validator.h"
#include "validatorChecker.h"

namespace hdgltf::gltf::validation {
namespace {

// The kind of glTF object at `ptr` (a JSON pointer), "" when it is none this table knows.
std::string KindAt(const std::string& ptr) {
  static const std::pair<std::regex, const char*> kKinds[] = {
      {std::regex(""), "root"},
      {std::regex("/asset"), "asset"},
      {std::regex("/scenes/\\d+"), "scene"},
      {std::regex("/nodes/\\d+"), "node"},
      {std::regex("/meshes/\\d+"), "mesh"},
      {std::regex("/meshes/\\d+/primitives/\\d+"), "primitive"},
      {std::regex("/materials/\\d+"), "material"},
      {std::regex("/materials/\\d+/pbrMetallicRoughness"), "pbrMetallicRoughness"},
      {std::regex("/textures/\\d+"), "texture"},
      {std::regex("/images/\\d+"), "image"},
      {std::regex("/samplers/\\d+"), "sampler"},
      {std::regex("/accessors/\\d+"), "accessor"},
      {std::regex("/bufferViews/\\d+"), "bufferView"},
      {std::regex("/buffers/\\d+"), "buffer"},
      {std::regex("/cameras/\\d+"), "camera"},
      {std::regex("/skins/\\d+"), "skin"},
      {std::regex("/animations/\\d+"), "animation"},
      {std::regex("/animations/\\d+/channels/\\d+"), "channel"},
      {std::regex("/animations/\\d+/channels/\\d+/target"), "channelTarget"},
      {std::regex("/animations/\\d+/samplers/\\d+"), "animationSampler"},
      // Texture references: a material's own and those inside material extensions.
      {std::regex("/materials/\\d+(/pbrMetallicRoughness|/extensions/[^/]+)?/[A-Za-z]*Texture"), "textureInfo"},
  };
  for (const auto& [re, kind] : kKinds) {
    if (std::regex_match(ptr, re)) return kind;
  }
  return "";
}

// The objects each extension extends (its specification's "glTF Schema Updates").
const char* AllowedOn(const std::string& extension) {
  if (extension.rfind("KHR_materials_", 0) == 0) return extension == "KHR_materials_variants" ? "root primitive" : "material";
  static const std::pair<const char*, const char*> kAllowed[] = {
      {"KHR_texture_transform", "textureInfo"},
      {"KHR_texture_basisu", "texture"},
      {"EXT_texture_webp", "texture"},
      {"EXT_texture_avif", "texture"},
      {"MSFT_texture_dds", "texture"},
      {"KHR_lights_punctual", "root node"},
      {"EXT_lights_image_based", "root scene"},
      {"KHR_draco_mesh_compression", "primitive"},
      {"EXT_meshopt_compression", "buffer bufferView"},
      {"EXT_mesh_gpu_instancing", "node"},
      {"KHR_animation_pointer", "channelTarget"},
  };
  for (const auto& [name, kinds] : kAllowed) {
    if (extension == name) return kinds;
  }
  return nullptr;
}

}  // namespace

void Checker::ExtensionPlacement(const std::string& owner, const json& extensions) {
  const std::string kind = KindAt(owner);
  if (kind.empty()) return;
  for (auto e = extensions.begin(); e != extensions.end(); ++e) {
    const char* allowed = AllowedOn(e.key());
    if (!allowed) continue;
    if ((std::string(" ") + allowed + " ").find(" " + kind + " ") == std::string::npos) {
      Error("UNEXPECTED_EXTENSION_OBJECT", owner + "/extensions/" + Escape(e.key()),
            "unexpected location for this extension: " + e.key() + " extends " + allowed + ", not " + kind);
    }
  }
}

}  // namespace hdgltf::gltf::validation

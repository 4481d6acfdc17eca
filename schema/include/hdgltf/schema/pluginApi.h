#pragma once
// The entry point every hdgltf plugin library exports. The registry dlopens the library named
// in plugInfo.json and calls `HdGltfGetPluginApi` (kPluginEntryPointName); the returned table
// must stay valid for the life of the process and report kPluginInterfaceVersion.
//   extern "C" HDGLTF_PLUGIN_EXPORT const hdgltf::PluginApi* HdGltfGetPluginApi() {
//     static const hdgltf::PluginApi api{hdgltf::kPluginInterfaceVersion, "hdMyPlugin",
//                                         &CreateMySceneDelegate, nullptr};
//     return &api;
//   }
#include <cstdint>
#include <memory>

namespace hdgltf {

class SceneDelegate;
class RenderDelegate;
class ImageCodec;

/// Bump whenever SceneDelegate, RenderDelegate, prim or PluginApi layouts change.
inline constexpr std::uint32_t kPluginInterfaceVersion = 3;  // 2: ValueArray views, instancing, posing; 3: image codecs
inline constexpr const char* kPluginEntryPointName = "HdGltfGetPluginApi";

struct PluginApi {
  std::uint32_t interfaceVersion;
  const char* pluginName;
  /// Creates the scene delegate type named in the manifest; nullptr if not provided.
  std::unique_ptr<SceneDelegate> (*createSceneDelegate)(const char* typeName);
  /// Creates the render delegate type named in the manifest; nullptr if not provided.
  std::unique_ptr<RenderDelegate> (*createRenderDelegate)(const char* typeName);
  /// Creates the image codec type named in the manifest; nullptr if not provided.
  std::unique_ptr<ImageCodec> (*createImageCodec)(const char* typeName) = nullptr;
};

using PluginEntryPoint = const PluginApi* (*)();

}  // namespace hdgltf

#define HDGLTF_PLUGIN_EXPORT __attribute__((visibility("default")))

// Plugin entry point of the glTF scene delegate (hdGltf). See plugInfo.json.
#include <cstring>

#include "gltfSceneDelegate.h"
#include "hdgltf/schema/pluginApi.h"

namespace {
std::unique_ptr<hdgltf::SceneDelegate> CreateSceneDelegate(const char* typeName) {
  if (std::strcmp(typeName, "GltfSceneDelegate") == 0) return std::make_unique<hdgltf::gltf::GltfSceneDelegate>();
  return nullptr;
}
}  // namespace

extern "C" HDGLTF_PLUGIN_EXPORT const hdgltf::PluginApi* HdGltfGetPluginApi() {
  static const hdgltf::PluginApi api{hdgltf::kPluginInterfaceVersion, "hdGltf", &CreateSceneDelegate, nullptr};
  return &api;
}

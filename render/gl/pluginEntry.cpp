// Plugin entry point of the OpenGL render delegate (hdGl). See plugInfo.json.
#include <cstring>

#include "glRenderDelegate.h"
#include "hdgltf/schema/pluginApi.h"

namespace {
std::unique_ptr<hdgltf::RenderDelegate> CreateRenderDelegate(const char* typeName) {
  if (std::strcmp(typeName, "GlRenderDelegate") == 0) return std::make_unique<hdgltf::gl::GlRenderDelegate>();
  return nullptr;
}
}  // namespace

extern "C" HDGLTF_PLUGIN_EXPORT const hdgltf::PluginApi* HdGltfGetPluginApi() {
  static const hdgltf::PluginApi api{hdgltf::kPluginInterfaceVersion, "hdGl", nullptr, &CreateRenderDelegate};
  return &api;
}

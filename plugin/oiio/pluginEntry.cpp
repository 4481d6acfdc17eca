// Plugin entry point of the OpenImageIO image codec (hdOiio). See plugInfo.json.
#include <cstring>

#include "hdgltf/schema/pluginApi.h"
#include "oiioImageCodec.h"

namespace {
std::unique_ptr<hdgltf::ImageCodec> CreateImageCodec(const char* typeName) {
  if (std::strcmp(typeName, "OiioImageCodec") == 0) return std::make_unique<hdgltf::oiio::OiioImageCodec>();
  return nullptr;
}
}  // namespace

extern "C" HDGLTF_PLUGIN_EXPORT const hdgltf::PluginApi* HdGltfGetPluginApi() {
  static const hdgltf::PluginApi api{hdgltf::kPluginInterfaceVersion, "hdOiio", nullptr, nullptr, &CreateImageCodec};
  return &api;
}

// Plugin libraries for the registry tests, built three ways (see tests/CMakeLists.txt):
// HDGLTF_TEST_PLUGIN_GOOD exports a working entry point, HDGLTF_TEST_PLUGIN_BAD_VERSION one
// with a wrong interface version, and neither macro exports nothing at all.
#include <cstring>
#include <memory>

#include "hdgltf/schema/pluginApi.h"
#include "hdgltf/schema/sceneDelegate.h"

namespace {
class TestSceneDelegate : public hdgltf::SceneDelegate {
 public:
  hdgltf::Expected<void> Load(const hdgltf::SceneSource&, const hdgltf::SceneLoadOptions&) override { return {}; }
  void Populate(hdgltf::RenderIndex&) override {}
};

[[maybe_unused]] std::unique_ptr<hdgltf::SceneDelegate> Create(const char* typeName) {
  if (std::strcmp(typeName, "TestSceneDelegate") == 0) return std::make_unique<TestSceneDelegate>();
  return nullptr;
}
}  // namespace

#if defined(HDGLTF_TEST_PLUGIN_GOOD)
extern "C" HDGLTF_PLUGIN_EXPORT const hdgltf::PluginApi* HdGltfGetPluginApi() {
  static const hdgltf::PluginApi api{hdgltf::kPluginInterfaceVersion, "testGood", &Create, nullptr};
  return &api;
}
#elif defined(HDGLTF_TEST_PLUGIN_BAD_VERSION)
extern "C" HDGLTF_PLUGIN_EXPORT const hdgltf::PluginApi* HdGltfGetPluginApi() {
  static const hdgltf::PluginApi api{hdgltf::kPluginInterfaceVersion + 998, "testBadVersion", &Create, nullptr};
  return &api;
}
#else
extern "C" HDGLTF_PLUGIN_EXPORT int HdGltfSomethingElse() { return 1; }
#endif

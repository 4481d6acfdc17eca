#pragma once
// Shared by the render tests: the build tree's plugins, and generated scenes as sources.
#include <memory>
#include <string>

#include "gltfWriter.h"
#include "hdgltf/schema/pluginRegistry.h"

namespace hdgltf::test {

/// A registry over the build tree's plugins only (what the hdgltf host finds there).
inline PluginRegistry& BuildRegistry() {
  static PluginRegistry reg({HDGLTF_PLUGIN_BUILD_DIR});
  return reg;
}

/// A generated scene as an in-memory .glb source named `name`.glb.
inline SceneSource FromWriter(const scenegen::GltfWriter& w, const std::string& name) {
  SceneSource s;
  s.path = name + ".glb";
  s.bytes = std::make_shared<std::vector<std::uint8_t>>(w.ToGlb());
  return s;
}

}  // namespace hdgltf::test

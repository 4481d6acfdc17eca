#pragma once
// The programs a scene needs, without a GL context: every visible rprim's material network
// compiled on the CPU (shaderGen) with the rprim's features, collected by feature key. The GL
// delegate compiles one program per key at most; `hdgltf info` reports the count.
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/sceneDelegate.h"
#include "shaderGen.h"

namespace hdgltf::gl {

struct SceneProgramKeys {
  /// (structure hash, feature bits) -> readable description and how many rprims use it.
  std::map<std::pair<std::uint64_t, std::uint32_t>, std::pair<std::string, int>> keys;
  int invalidMaterials = 0;  ///< rprims whose network does not compile (they use the fallback)
};

/// Rprim features as the GL delegate sees them (primvar descriptors, double-sidedness, type).
PrimFeatures FeaturesFromScene(SceneDelegate& scene, const RenderIndex& index, const PrimPath& rprim);

/// Assumes every texture bprim in the index decodes (decoding is not done here).
SceneProgramKeys CollectProgramKeys(SceneDelegate& scene, const RenderIndex& index, const NodeRegistry& registry);

}  // namespace hdgltf::gl

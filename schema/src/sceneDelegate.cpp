#include "hdgltf/schema/sceneDelegate.h"

#include <glm/common.hpp>

namespace hdgltf {

void Range3d::Extend(const glm::dvec3& p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}

void Range3d::Extend(const Range3d& r) {
  if (r.IsEmpty()) return;
  Extend(r.min);
  Extend(r.max);
}

// Defaults: a delegate overrides what its prims have; the rest reads as "nothing here".
SceneDelegate::~SceneDelegate() = default;
MeshTopology SceneDelegate::GetMeshTopology(const PrimPath&) { return {}; }
SubdivTags SceneDelegate::GetSubdivTags(const PrimPath&) { return {}; }
BasisCurvesTopology SceneDelegate::GetBasisCurvesTopology(const PrimPath&) { return {}; }
Range3d SceneDelegate::GetExtent(const PrimPath&) { return {}; }
glm::dmat4 SceneDelegate::GetTransform(const PrimPath&) { return glm::dmat4(1.0); }
bool SceneDelegate::GetVisible(const PrimPath&) { return true; }
bool SceneDelegate::GetDoubleSided(const PrimPath&) { return false; }
CullStyle SceneDelegate::GetCullStyle(const PrimPath&) { return CullStyle::DontCare; }
DisplayStyle SceneDelegate::GetDisplayStyle(const PrimPath&) { return {}; }
Value SceneDelegate::Get(const PrimPath&, const Token&) { return {}; }
PrimvarDescriptorVector SceneDelegate::GetPrimvarDescriptors(const PrimPath&, Interpolation) { return {}; }
PrimPath SceneDelegate::GetMaterialId(const PrimPath&) { return {}; }
int SceneDelegate::GetPrimId(const PrimPath&) { return 0; }
MaterialNetwork SceneDelegate::GetMaterialResource(const PrimPath&) { return {}; }
Value SceneDelegate::GetCameraParamValue(const PrimPath&, const Token&) { return {}; }
Value SceneDelegate::GetLightParamValue(const PrimPath&, const Token&) { return {}; }
PrimPath SceneDelegate::GetInstancerId(const PrimPath&) { return {}; }
ValueArray<int> SceneDelegate::GetInstanceIndices(const PrimPath&, const PrimPath&) { return {}; }
glm::dmat4 SceneDelegate::GetInstancerTransform(const PrimPath&) { return glm::dmat4(1.0); }

Expected<void> SceneDelegate::SetMaterialParameter(const PrimPath&, const Token&, const Value&) {
  return MakeError(ErrorCode::Unsupported, "this scene delegate does not support edits");
}
Expected<void> SceneDelegate::SetMaterialNetwork(const PrimPath&, MaterialNetwork) {
  return MakeError(ErrorCode::Unsupported, "this scene delegate does not support edits");
}
Expected<void> SceneDelegate::SetNodeLocalTransform(const std::string&, const glm::dmat4&) {
  return MakeError(ErrorCode::Unsupported, "this scene delegate does not support edits");
}
Expected<void> SceneDelegate::SetNodeVisible(const std::string&, bool) {
  return MakeError(ErrorCode::Unsupported, "this scene delegate does not support edits");
}

}  // namespace hdgltf

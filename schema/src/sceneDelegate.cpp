#include "hdgltf/schema/sceneDelegate.h"

#include <algorithm>

#include <glm/common.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "hdgltf/schema/tokens.h"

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
Expected<void> SceneDelegate::SetImage(const std::string&, std::vector<std::uint8_t>) {
  return MakeError(ErrorCode::Unsupported, "this scene delegate does not support edits");
}
Expected<void> SceneDelegate::SetMaterialVariant(const std::string& name) {
  if (name.empty()) return {};
  return MakeError(ErrorCode::InvalidValue, "no material variant named '" + name + "': the scene has none");
}

std::vector<glm::dmat4> ComputeInstanceTransforms(SceneDelegate& delegate, const PrimPath& rprimId) {
  const PrimPath instancer = delegate.GetInstancerId(rprimId);
  if (instancer.IsEmpty()) return {};
  const auto& pv = PrimvarTokens();
  const auto t = ValueGetOr(delegate.Get(instancer, pv.instanceTranslations), ValueArray<glm::vec3>());
  const auto r = ValueGetOr(delegate.Get(instancer, pv.instanceRotations), ValueArray<glm::vec4>());
  const auto s = ValueGetOr(delegate.Get(instancer, pv.instanceScales), ValueArray<glm::vec3>());
  const std::size_t count = std::max({t.size(), r.size(), s.size()});
  ValueArray<int> indices = delegate.GetInstanceIndices(instancer, rprimId);
  std::vector<int> all;
  if (indices.empty()) {
    all.resize(count);
    for (std::size_t i = 0; i < count; ++i) all[i] = int(i);
    indices = ValueArray<int>(std::move(all));
  }
  const glm::dmat4 base = delegate.GetInstancerTransform(instancer);
  const glm::dmat4 proto = delegate.GetTransform(rprimId);
  std::vector<glm::dmat4> out;
  out.reserve(indices.size());
  for (int i : indices) {
    if (i < 0 || std::size_t(i) >= count) continue;
    glm::dmat4 m(1.0);
    if (std::size_t(i) < t.size()) m = glm::translate(m, glm::dvec3(t[std::size_t(i)]));
    if (std::size_t(i) < r.size()) {
      const glm::vec4 q = r[std::size_t(i)];
      m *= glm::mat4_cast(glm::normalize(glm::dquat(q.w, q.x, q.y, q.z)));
    }
    if (std::size_t(i) < s.size()) m = glm::scale(m, glm::dvec3(s[std::size_t(i)]));
    out.push_back(base * m * proto);
  }
  return out;
}

}  // namespace hdgltf

#include "hdgltf/schema/camera.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "hdgltf/schema/sceneDelegate.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf {

namespace {
double GetDouble(const Value& v, double fallback) {
  if (auto* d = ValueGet<double>(v)) return *d;
  if (auto* f = ValueGet<float>(v)) return *f;
  if (auto* i = ValueGet<int>(v)) return *i;
  return fallback;
}
}  // namespace

void Camera::Sync(SceneDelegate* delegate, RenderParam*, DirtyBits* dirtyBits) {
  const auto& t = CameraTokens();
  const PrimPath& id = GetId();
  if (*dirtyBits & CameraDirtyBits::DirtyTransform) transform = delegate->GetTransform(id);
  if (*dirtyBits & (CameraDirtyBits::DirtyParams | CameraDirtyBits::DirtyClipPlanes)) {
    const Value proj = delegate->GetCameraParamValue(id, t.projection);
    projection = ValueGetOr<Token>(proj, t.perspective) == t.orthographic ? Projection::Orthographic : Projection::Perspective;
    yfov = GetDouble(delegate->GetCameraParamValue(id, t.yfov), yfov);
    aspectRatio = GetDouble(delegate->GetCameraParamValue(id, t.aspectRatio), 0.0);
    xmag = GetDouble(delegate->GetCameraParamValue(id, t.xmag), xmag);
    ymag = GetDouble(delegate->GetCameraParamValue(id, t.ymag), ymag);
    znear = GetDouble(delegate->GetCameraParamValue(id, t.znear), znear);
    zfar = GetDouble(delegate->GetCameraParamValue(id, t.zfar), zfar);
  }
  *dirtyBits = CameraDirtyBits::Clean;
}

glm::dmat4 Camera::ComputeProjection(double imageAspect) const {
  const double aspect = imageAspect > 0.0 ? imageAspect : (aspectRatio > 0.0 ? aspectRatio : 1.0);
  if (projection == Projection::Orthographic) {
    // glTF 3.10.3: orthographic uses xmag/ymag half extents; keep pixels square via ymag.
    const double ym = ymag, xm = ymag * aspect;
    const double f = zfar > znear ? zfar : znear + 1000.0;
    return glm::ortho(-xm, xm, -ym, ym, znear, f);
  }
  if (zfar <= 0.0 || !std::isfinite(zfar)) return glm::infinitePerspective(yfov, aspect, znear);
  return glm::perspective(yfov, aspect, znear, zfar);
}

glm::dmat4 Camera::ComputeView() const { return glm::inverse(transform); }

void Light::Sync(SceneDelegate* delegate, RenderParam*, DirtyBits* dirtyBits) {
  const auto& t = LightTokens();
  const PrimPath& id = GetId();
  if (*dirtyBits & LightDirtyBits::DirtyTransform) transform = delegate->GetTransform(id);
  if (*dirtyBits & LightDirtyBits::DirtyParams) {
    const Token lt = ValueGetOr<Token>(delegate->GetLightParamValue(id, t.lightType), t.directional);
    type = lt == t.point ? Type::Point : lt == t.spot ? Type::Spot : Type::Directional;
    color = ValueGetOr<glm::vec3>(delegate->GetLightParamValue(id, t.color), glm::vec3(1.0f));
    intensity = static_cast<float>(GetDouble(delegate->GetLightParamValue(id, t.intensity), 1.0));
    range = static_cast<float>(GetDouble(delegate->GetLightParamValue(id, t.range), 0.0));
    innerConeAngle = static_cast<float>(GetDouble(delegate->GetLightParamValue(id, t.innerConeAngle), 0.0));
    outerConeAngle = static_cast<float>(GetDouble(delegate->GetLightParamValue(id, t.outerConeAngle), 0.7853982));
  }
  *dirtyBits = LightDirtyBits::Clean;
}

}  // namespace hdgltf

#pragma once
// Camera and Light sprims: plain data pulled from the scene delegate, shared by every render
// delegate (Hydra keeps HdCamera in hd/ for the same reason).
// Camera parameters (CameraTokens): projection ("perspective"|"orthographic"), yfov (radians,
// vertical), aspectRatio (0 = follow the image), xmag/ymag (half extents, orthographic),
// znear, zfar (0 = infinite, perspective only). The camera looks down its local -Z, +Y up.
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "hdgltf/schema/prim.h"
#include "hdgltf/schema/value.h"

namespace hdgltf {

class HDGLTF_API Camera : public Sprim {
 public:
  using Sprim::Sprim;
  enum class Projection { Perspective, Orthographic };
  DirtyBits GetInitialDirtyBitsMask() const override { return CameraDirtyBits::AllDirty; }
  void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) override;

  Projection projection = Projection::Perspective;
  double yfov = 0.7853981633974483;  ///< radians
  double aspectRatio = 0.0;
  double xmag = 1.0, ymag = 1.0;
  double znear = 0.01, zfar = 0.0;
  glm::dmat4 transform{1.0};  ///< camera to world

  /// Projection for an image of the given aspect (width / height); the glTF aspect ratio is
  /// overridden by the image aspect so pixels stay square. Infinite far plane when zfar == 0.
  glm::dmat4 ComputeProjection(double imageAspect) const;
  glm::dmat4 ComputeView() const;  ///< world to camera
};

/// Punctual light (KHR_lights_punctual model). Light parameters (LightTokens): lightType
/// ("directional"|"point"|"spot"), color (linear vec3), intensity (lux for directional,
/// candela otherwise), range (0 = infinite), innerConeAngle/outerConeAngle (radians).
/// Direction is the light's local -Z; position its local origin.
class HDGLTF_API Light : public Sprim {
 public:
  using Sprim::Sprim;
  enum class Type { Directional, Point, Spot };
  DirtyBits GetInitialDirtyBitsMask() const override { return LightDirtyBits::AllDirty; }
  void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) override;

  Type type = Type::Directional;
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  float range = 0.0f;
  float innerConeAngle = 0.0f;
  float outerConeAngle = 0.7853982f;
  glm::dmat4 transform{1.0};
};

}  // namespace hdgltf

#pragma once
// Incremental redraw: a frame that differs from the last one drawn by the same render pass
// only in the transforms of some prims redraws only the pixels those prims covered before
// or cover now (a scissor rectangle); every other pixel of the AOVs keeps its value, which
// is what a full redraw would give it (nothing this delegate draws reads other pixels:
// no shadows, no screen-space effects). Anything else changed (camera, size, AOVs,
// settings, lights, environment, membership, geometry, materials, textures) redraws all.
// Render setting incrementalRedraw (default on); stats redrawnPixels, incrementalFrames.
#include <cstdint>
#include <optional>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "hdgltf/schema/sceneDelegate.h"

namespace hdgltf::gl {

/// What every pixel of a frame depends on, besides the prims' transforms.
struct FrameKey {
  glm::dmat4 view{1.0}, projection{1.0};
  glm::dvec3 eye{0.0};
  int width = 0, height = 0, samples = 0;
  std::uint64_t drawVersion = 0, settingsVersion = 0;
  const void* environment = nullptr;
  std::vector<float> lights;  // every light uniform, in order
  bool operator==(const FrameKey& o) const;
  bool operator!=(const FrameKey& o) const { return !(*this == o); }
};

/// Pixel rectangle (x0, y0, x1, y1), half-open, GL window coordinates (origin bottom left).
using PixelRect = glm::ivec4;

/// The pixels `boxes` (world space) can cover in a `width`×`height` view, padded by `pad`
/// pixels and clamped to the view; an empty rectangle when none is in view. nullopt when a
/// box is empty (unknown extent) or reaches behind the camera plane: then the whole frame.
std::optional<PixelRect> DamageRect(const std::vector<Range3d>& boxes, const glm::dmat4& viewProjection, int width, int height,
                                    int pad = 2);

/// The view-projection of the sub-frustum `rect` sees (for culling against it).
glm::dmat4 SubFrustum(const glm::dmat4& viewProjection, const PixelRect& rect, int width, int height);

}  // namespace hdgltf::gl

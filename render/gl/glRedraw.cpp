#include "glRedraw.h"

#include <algorithm>
#include <cmath>

#include "glBatches.h"

namespace hdgltf::gl {

bool FrameKey::operator==(const FrameKey& o) const {
  return view == o.view && projection == o.projection && eye == o.eye && width == o.width && height == o.height && samples == o.samples &&
         drawVersion == o.drawVersion && settingsVersion == o.settingsVersion && environment == o.environment && lights == o.lights;
}

std::optional<PixelRect> DamageRect(const std::vector<Range3d>& boxes, const glm::dmat4& viewProjection, int width, int height, int pad) {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const Range3d& b : boxes) {
    if (b.IsEmpty()) return std::nullopt;
    if (OutsideFrustum(b, viewProjection)) continue;  // out of view: no pixels
    double bx0 = INFINITY, by0 = INFINITY, bx1 = -INFINITY, by1 = -INFINITY;
    bool behind = false;
    for (int i = 0; i < 8; ++i) {
      const glm::dvec3 p(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z);
      const glm::dvec4 c = viewProjection * glm::dvec4(p, 1.0);
      // In front of the camera plane, the box's projection is the hull of its corners'.
      if (!(c.w > 1e-12)) {
        behind = true;
        break;
      }
      bx0 = std::min(bx0, c.x / c.w);
      bx1 = std::max(bx1, c.x / c.w);
      by0 = std::min(by0, c.y / c.w);
      by1 = std::max(by1, c.y / c.w);
    }
    if (behind || !std::isfinite(bx0) || !std::isfinite(bx1) || !std::isfinite(by0) || !std::isfinite(by1)) return std::nullopt;
    x0 = std::min(x0, bx0);
    x1 = std::max(x1, bx1);
    y0 = std::min(y0, by0);
    y1 = std::max(y1, by1);
  }
  if (!(x0 <= x1) || !(y0 <= y1)) return PixelRect(0, 0, 0, 0);
  auto toPixels = [](double ndc, int size) { return (std::clamp(ndc, -2.0, 2.0) * 0.5 + 0.5) * size; };
  PixelRect r(int(std::floor(toPixels(x0, width))) - pad, int(std::floor(toPixels(y0, height))) - pad,
              int(std::ceil(toPixels(x1, width))) + pad, int(std::ceil(toPixels(y1, height))) + pad);
  r.x = std::clamp(r.x, 0, width);
  r.z = std::clamp(r.z, 0, width);
  r.y = std::clamp(r.y, 0, height);
  r.w = std::clamp(r.w, 0, height);
  if (r.z <= r.x || r.w <= r.y) return PixelRect(0, 0, 0, 0);
  return r;
}

glm::dmat4 SubFrustum(const glm::dmat4& viewProjection, const PixelRect& rect, int width, int height) {
  // NDC [a, b] of the rectangle onto [-1, 1], in clip space: x' = sx·x + tx·w.
  const double ax = 2.0 * rect.x / width - 1.0, bx = 2.0 * rect.z / width - 1.0;
  const double ay = 2.0 * rect.y / height - 1.0, by = 2.0 * rect.w / height - 1.0;
  glm::dmat4 s(1.0);
  s[0][0] = 2.0 / std::max(1e-12, bx - ax);
  s[3][0] = -(ax + bx) / std::max(1e-12, bx - ax);
  s[1][1] = 2.0 / std::max(1e-12, by - ay);
  s[3][1] = -(ay + by) / std::max(1e-12, by - ay);
  return s * viewProjection;
}

}  // namespace hdgltf::gl

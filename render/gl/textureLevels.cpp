#include "textureLevels.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace hdgltf::gl {
namespace {

// Kept below the bound: GL takes derivatives over 2x2 quads (helper pixels extend a
// triangle's mapping by up to a pixel) and llvmpipe's log2 is approximate.
constexpr double kLevelMargin = 0.25;
constexpr double kInf = std::numeric_limits<double>::infinity();

// sRGB transfer (IEC 61966-2-1): 8-bit code -> linear, and linear (16-bit steps) -> code.
struct SrgbTables {
  float toLinear[256];
  std::uint8_t toCode[65536];
  SrgbTables() {
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      toLinear[i] = float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    for (int i = 0; i < 65536; ++i) {
      const double v = i / 65535.0;
      const double c = v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
      toCode[i] = std::uint8_t(std::clamp(std::lround(c * 255.0), 0L, 255L));
    }
  }
};
const SrgbTables& Srgb() {
  static const SrgbTables t;
  return t;
}

void Downsample(const MipChain& chain, const MipChain::Level& src, MipChain::Level& dst, std::uint8_t* out) {
  const int c = chain.channels;
  const std::size_t srcRow = std::size_t(src.width) * chain.BytesPerTexel();
  const std::size_t dstRow = std::size_t(dst.width) * chain.BytesPerTexel();
  const int alpha = c == 4 ? 3 : -1;
  const SrgbTables* srgb = chain.srgb ? &Srgb() : nullptr;
  auto rows = [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y < r.end(); ++y) {
      const int y0 = std::min(2 * y, src.height - 1), y1 = std::min(2 * y + 1, src.height - 1);
      for (int x = 0; x < dst.width; ++x) {
        const int x0 = std::min(2 * x, src.width - 1), x1 = std::min(2 * x + 1, src.width - 1);
        if (chain.format == MipChain::Format::Float32) {
          const float* a = reinterpret_cast<const float*>(src.data + y0 * srcRow) + x0 * c;
          const float* b = reinterpret_cast<const float*>(src.data + y0 * srcRow) + x1 * c;
          const float* d = reinterpret_cast<const float*>(src.data + y1 * srcRow) + x0 * c;
          const float* e = reinterpret_cast<const float*>(src.data + y1 * srcRow) + x1 * c;
          float* o = reinterpret_cast<float*>(out + y * dstRow) + x * c;
          for (int k = 0; k < c; ++k) o[k] = 0.25f * ((a[k] + b[k]) + (d[k] + e[k]));
          continue;
        }
        const std::uint8_t* a = src.data + y0 * srcRow + std::size_t(x0) * c;
        const std::uint8_t* b = src.data + y0 * srcRow + std::size_t(x1) * c;
        const std::uint8_t* d = src.data + y1 * srcRow + std::size_t(x0) * c;
        const std::uint8_t* e = src.data + y1 * srcRow + std::size_t(x1) * c;
        std::uint8_t* o = out + y * dstRow + std::size_t(x) * c;
        for (int k = 0; k < c; ++k) {
          if (srgb && k != alpha) {
            const float* L = srgb->toLinear;
            const float v = 0.25f * ((L[a[k]] + L[b[k]]) + (L[d[k]] + L[e[k]]));
            o[k] = srgb->toCode[int(v * 65535.0f + 0.5f)];
          } else {
            o[k] = std::uint8_t((unsigned(a[k]) + b[k] + d[k] + e[k] + 2u) / 4u);
          }
        }
      }
    }
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, dst.height, 16), rows);
}

}  // namespace

int MipLevelCount(int width, int height) {
  int levels = 1;
  for (int s = std::max(width, height); s > 1; s /= 2) ++levels;
  return levels;
}

MipChain BuildMipChain(std::shared_ptr<const void> keepAlive, const std::uint8_t* base, int width, int height,
                       MipChain::Format format, int channels, bool srgb) {
  MipChain chain;
  chain.format = format;
  chain.channels = channels;
  chain.srgb = srgb && format == MipChain::Format::UInt8;
  chain.keepAlive = std::move(keepAlive);
  const int count = MipLevelCount(width, height);
  chain.levels.resize(std::size_t(count));
  chain.storage.resize(std::size_t(count - 1));
  chain.levels[0] = {width, height, base};
  for (int l = 1; l < count; ++l) {
    MipChain::Level& dst = chain.levels[std::size_t(l)];
    const MipChain::Level& src = chain.levels[std::size_t(l - 1)];
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    auto& bytes = chain.storage[std::size_t(l - 1)];
    bytes.resize(chain.LevelBytes(std::size_t(l)));
    Downsample(chain, src, dst, bytes.data());
    dst.data = bytes.data();
  }
  return chain;
}

double MinLevelOfDetail(const glm::vec3* points, const glm::vec2* uv, std::size_t vertexCount, const std::uint32_t* indices,
                        std::size_t indexCount, const glm::dmat4& mvp, int width, int height, const TextureFootprint& texture) {
  double best = std::numeric_limits<double>::infinity();
  const double hw = 0.5 * width, hh = 0.5 * height;
  const double texels = double(texture.width) * double(texture.height) * texture.areaScale;
  for (std::size_t t = 0; t + 2 < indexCount; t += 3) {
    glm::dvec4 c[3];
    glm::dvec2 st[3];
    bool valid = true;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = indices[t + k];
      if (i >= vertexCount) {
        valid = false;
        break;
      }
      c[k] = mvp * glm::dvec4(glm::dvec3(points[i]), 1.0);
      st[k] = glm::dvec2(uv[i]);
    }
    if (!valid) continue;
    // Wholly outside one clip plane: never rasterized.
    bool culled = false;
    for (int axis = 0; axis < 3 && !culled; ++axis) {
      culled = (c[0][axis] > c[0].w && c[1][axis] > c[1].w && c[2][axis] > c[2].w) ||
               (c[0][axis] < -c[0].w && c[1][axis] < -c[1].w && c[2][axis] < -c[2].w);
    }
    if (culled) continue;
    const double wMin = std::min({c[0].w, c[1].w, c[2].w}), wMax = std::max({c[0].w, c[1].w, c[2].w});
    if (!(wMin > 0.0)) return -std::numeric_limits<double>::infinity();
    glm::dvec2 p[3];
    for (int k = 0; k < 3; ++k) p[k] = glm::dvec2(c[k].x / c[k].w * hw, c[k].y / c[k].w * hh);
    const glm::dvec2 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double det = e1.x * e2.y - e1.y * e2.x;
    const double pixelArea = 0.5 * std::abs(det);
    if (!(pixelArea > 1e-12)) continue;  // edge-on: no fragments of its own
    const glm::dvec2 u1 = st[1] - st[0], u2 = st[2] - st[0];
    const double uvArea = 0.5 * std::abs(u1.x * u2.y - u1.y * u2.x);
    const double r = wMin / wMax;
    // Two lower bounds of log2(rho) on this triangle; the larger one holds.
    // (a) rho^2 >= texel area per pixel, which perspective lowers by at most r^3.
    const double areaLod = uvArea > 0.0 ? 0.5 * std::log2(uvArea * texels / pixelArea * r * r * r) : -kInf;
    // (b) rho = max(|d(st)/dx|, |d(st)/dy|) in texels, exact for the triangle's affine screen
    // mapping U * E^-1; perspective scales a derivative along a screen line by w^2, so the
    // bound takes r^3 to stay below it (checked by brute force in the unit tests).
    const double i00 = e2.y / det, i01 = -e2.x / det, i10 = -e1.y / det, i11 = e1.x / det;
    const glm::dvec2 dx = u1 * i00 + u2 * i10, dy = u1 * i01 + u2 * i11;
    const auto texelLength = [&](const glm::dvec2& d) { return std::hypot(d.x * texture.width, d.y * texture.height); };
    const double rho = std::max(texelLength(dx), texelLength(dy)) * texture.minScale * r * r * r;
    const double stepLod = rho > 0.0 ? std::log2(rho) : -kInf;
    const double lod = std::max(areaLod, stepLod);
    best = std::min(best, lod);
    if (best < kLevelMargin + 1.0) return best;  // level 0 is needed: no need to look further
  }
  return best;
}

int FinestSampledLevel(double minLevelOfDetail, int levelCount) {
  if (levelCount <= 1) return 0;
  if (std::isinf(minLevelOfDetail) && minLevelOfDetail > 0.0) return levelCount - 1;
  const double bound = minLevelOfDetail - kLevelMargin;
  if (!(bound >= 1.0)) return 0;
  return std::min(levelCount - 1, int(std::floor(bound)));
}

}  // namespace hdgltf::gl

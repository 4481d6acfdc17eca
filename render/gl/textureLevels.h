#pragma once
// Texture mip levels on the CPU: the chain the GL delegate uploads, and the finest level a
// view can sample, so that finer levels are never uploaded (docs/rendering.md#texture-levels).
// Pure CPU code: no GL calls (unit tests run it without a context).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace hdgltf::gl {

/// Number of levels down to 1x1 (GL sizes: max(1, floor(size / 2^level))).
int MipLevelCount(int width, int height);

/// One texture's mip chain in its upload form. Level 0 may alias the decoded image.
struct MipChain {
  enum class Format { UInt8, Float32 };
  Format format = Format::UInt8;
  int channels = 4;     ///< channels per texel as stored (UInt8: 1..4; Float32: 4)
  bool srgb = false;    ///< 8-bit sRGB-encoded values: levels are averaged in linear light
  struct Level {
    int width = 0, height = 0;
    const std::uint8_t* data = nullptr;
  };
  std::vector<Level> levels;
  std::shared_ptr<const void> keepAlive;              ///< owner of level 0 when aliased
  std::vector<std::vector<std::uint8_t>> storage;     ///< the levels this chain owns

  std::size_t BytesPerTexel() const { return std::size_t(channels) * (format == Format::UInt8 ? 1 : 4); }
  std::size_t LevelBytes(std::size_t level) const {
    return std::size_t(levels[level].width) * std::size_t(levels[level].height) * BytesPerTexel();
  }
};

/// Builds levels 1..n from level 0 (`base`, rows of width * channels values, not copied;
/// `keepAlive` owns it) with a 2x2 box filter (odd sizes drop the last row/column), in
/// linear light for sRGB-encoded 8-bit data (alpha stays linear). Rows run in parallel (TBB).
MipChain BuildMipChain(std::shared_ptr<const void> keepAlive, const std::uint8_t* base, int width, int height,
                       MipChain::Format format, int channels, bool srgb);

/// How a texture is mapped onto a draw's triangles: its size and its placement's scale.
struct TextureFootprint {
  int width = 1, height = 1;  ///< level 0 texels
  double areaScale = 1.0;     ///< |scale.x * scale.y| of a texture transform
  double minScale = 1.0;      ///< min(|scale.x|, |scale.y|)
};

/// Lower bound of GL's level of detail (log2 of texels per pixel) over the fragments of the
/// triangles of one draw. GL's rho is at least sqrt(texel area per pixel), and under
/// perspective the area ratio at a point of a triangle is at least its average times
/// (w_min / w_max)^3. A triangle whose texture coordinates have no area (two coincide) is
/// bounded by its longest texel step per pixel, scaled by (w_min / w_max)^2 for
/// perspective. Triangles wholly outside one clip plane are skipped (+infinity when none is
/// left); a triangle reaching behind the eye (w <= 0) gives -infinity.
double MinLevelOfDetail(const glm::vec3* points, const glm::vec2* uv, std::size_t vertexCount, const std::uint32_t* indices,
                        std::size_t indexCount, const glm::dmat4& modelViewProjection, int width, int height,
                        const TextureFootprint& texture);

/// The finest of `levelCount` levels a draw can sample, given MinLevelOfDetail's bound:
/// floor(bound - 0.25), the quarter level a margin for quad derivatives and the driver's
/// approximate log2 (trilinear filtering reads floor(lod) and the next level). 0 for a
/// bound under 1.25; the coarsest level when nothing is in view.
int FinestSampledLevel(double minLevelOfDetail, int levelCount);

}  // namespace hdgltf::gl

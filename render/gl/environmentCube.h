#pragma once
// Energy-exact resampling of an equirectangular environment on the CPU (no GL):
// - a cubemap built by splatting: each equirect texel is split into sub-cells no larger than
//   half a cube texel, each carrying its radiance x solid angle. A sun smaller than a cube texel
//   keeps its energy (a point-sampled resampling hits it in 0, 1 or several texels);
//   sub-cells go to the four nearest texel centres with bilinear (tent) weights and each
//   texel holds its weighted energy over its weighted coverage, so a uniform image stays
//   uniform;
// - the cube's mip chain, each texel the coverage-weighted mean of its four children.
// A texel's coverage is its tent-weighted solid angle, the integral of its bilinear
// footprint (within 11 % of its own solid angle, at the face corners): what the GPU's bilinear lookup of the
// cube integrates to, so radiance x coverage summed over any level is the image's energy;
// - a coarse list of environment "patches" for exact sums: each coarse equirect cell's
//   radiance x solid angle and its energy-weighted centroid direction.
// Directions are in the image frame (environment.h); faces in OpenGL's layout (+X, -X, +Y,
// -Y, +Z, -Z), texel (i, j) of a face at st = ((i + 0.5) / size, (j + 0.5) / size), row j
// first in memory, as glTexSubImage2D takes it.
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace hdgltf::gl {

/// Direction through st of a face (the same mapping as the GLSL hdCubeDir), not normalized.
glm::dvec3 CubeFaceDirection(int face, double s, double t);
/// Exact solid angle of texel (i, j) of a size x size face.
double CubeTexelSolidAngle(int i, int j, int size);

struct CubeLevels {
  int size = 0;  ///< level 0 edge
  /// levels[m][face] holds (size >> m)^2 RGBA texels, row-major; A is the second image's
  /// radiance where one was resampled with it (ResampleEquirectToCube's `extra`), else 1.
  std::vector<std::vector<std::vector<glm::vec4>>> levels;
  /// coverage[m][face]: each texel's coverage (steradians), same layout.
  std::vector<std::vector<std::vector<float>>> coverage;
};

/// The energy-exact cube of `rgb` (width x height equirect, image frame) with every mip level
/// down to 1 x 1. `extra` (optional, one channel, same layout) is resampled alike into A.
/// Work: O(texels x sub-cells); rows in parallel.
CubeLevels ResampleEquirectToCube(const float* rgb, int width, int height, int size, const float* extra = nullptr);

/// One coarse cell of the environment: radiance x solid angle (RGB) and the unit direction
/// of its luminance-weighted centroid (the cell centre where it is black).
struct EnvironmentPatch {
  glm::vec4 energy;     ///< rgb; a: the cell's solid angle
  glm::vec4 direction;  ///< xyz, w unused
};
/// cellsX x cellsY patches (row-major, top first); texel (x, y) falls in cell
/// (x cellsX / width, y cellsY / height).
std::vector<EnvironmentPatch> EnvironmentPatches(const float* rgb, int width, int height, int cellsX, int cellsY);

/// A bright region of the environment shaded per pixel with the exact BRDF instead of
/// through the prefiltered maps (a sun, a lamp, a window): image-frame unit direction of its
/// luminance centroid, radiance x solid angle, and the GGX alpha its angular spread adds to a
/// lobe (alpha' = sqrt(alpha^2 + spread^2): half its RMS angular radius, a texel at least).
/// An `extended` one (a panel, a window: spread over kExtendedLightSpread) is a poor point
/// for a lobe narrower than itself; such a lobe reads it from the source cube instead (its
/// texels' luminance, ExtractEnvironmentLights' `extended` image, in the cube's A).
struct EnvironmentLight {
  glm::vec3 direction{0.0f, 1.0f, 0.0f};
  glm::vec3 energy{0.0f};
  float spreadAlpha = 0.0f;
  bool extended = false;
  bool part = false;  ///< a part of an extended light (listed after the lights: kLightPartsFrom)
};
/// Blocks whose direction lies within this angle of a light's first (brightest) block join
/// that light.
inline constexpr double kLightClusterDegrees = 4.0;
/// A light's halo: the blocks over this fraction of the contrast that touch it join it, out
/// to this angle from its first block (ExtractEnvironmentLights).
inline constexpr double kLightHaloContrast = 0.25;
inline constexpr double kLightHaloDegrees = 2.0 * kLightClusterDegrees;
/// The lights' threshold: blocks brighter than this many times the image's mean luminance
/// start or join a light (ExtractEnvironmentLights' `contrast` in ComputeEnvironmentData;
/// 16 until session 26: what lay between 8 and 16 times the mean stayed in the source cube,
/// the samples' noise under royal_esplanade and studio).
inline constexpr double kLightContrast = 8.0;
/// A light whose spread alpha is over this is extended (a single block's is about 0.005).
inline constexpr float kExtendedLightSpread = 0.012f;
/// Of an extended light's specular, a sampled lobe of GGX alpha up to the first takes none
/// from the light (all from the source cube), from the second all, linear between.
inline constexpr float kExtendedLightShareFrom = 0.01f;
inline constexpr float kExtendedLightShareTo = 0.04f;
/// An extended light is also cut into parts (ExtractEnvironmentLights' maxParts): pieces cut
/// along their longest axis until each one's spread is at most this (or the parts run out).
/// A lobe of GGX alpha up to kLightPartsFrom takes its extended lights whole, from
/// kLightPartsTo in parts, linear between: a wide lobe sees a panel's shape, which one blob
/// widened by the whole panel's spread does not have; a narrow one would see the parts as
/// separate glints. From the source cube's texel, (pi / 2) / 128 (the lobes below it read
/// the extended lights from the images), to 0.03; until session 30 from 0.02 to 0.05, which
/// left a lobe of alpha 0.04 a third of each panel as one blob (4x as rendered, studio's
/// specular-glossiness gold r0.20 2.05/255 then, 1.70 now; warehouse's 0.988 of exact, 0.998).
inline constexpr float kLightPartSpread = 0.006f;
inline constexpr float kLightPartsFrom = 0.012f;
inline constexpr float kLightPartsTo = 0.03f;
/// That share for a lobe of GGX alpha `alpha` (the GLSL's hdEnvExtendedLightShare). The
/// prefiltered maps hold the rest: each glossy level and rough layer 1 - share of its alpha.
inline float ExtendedLightShare(float alpha) {
  const float t = (alpha - kExtendedLightShareFrom) / (kExtendedLightShareTo - kExtendedLightShareFrom);
  return t < 0.0f ? 0.0f : t > 1.0f ? 1.0f : t;
}

/// Takes the brightest regions out of `rgb` (width x height equirect): the image is cut into
/// blocks about 1.4 degrees across; the blocks whose mean radiance is over `contrast` times
/// the image's mean (luminance) are taken brightest first, each joining the light whose first
/// block is within kLightClusterDegrees of it, or starting a new one while there are fewer than
/// `maxLights`; then each light grows by its halo (kLightHaloContrast, kLightHaloDegrees), ring
/// by ring of touching blocks; the lights' texels are set to 0 in `rgb`, so that lights + what remains is the
/// whole image. `extended`, if given, is resized to width x height and receives the luminance
/// (Rec.709 weights) of the texels of the extended lights, 0 elsewhere; `compactSpread`, if
/// given, likewise receives the spread alpha of the compact (not extended) light of each of its
/// texels. With `maxParts` > 0, the extended lights' parts (kLightPartSpread) follow the lights
/// in the result, at most maxParts of them (but one for each extended light at least), each
/// `extended` and `part`, a light's parts together, the lights in their order.
std::vector<EnvironmentLight> ExtractEnvironmentLights(std::vector<float>& rgb, int width, int height, int maxLights,
                                                       double contrast = 16.0, std::vector<float>* extended = nullptr,
                                                       std::vector<float>* compactSpread = nullptr, int maxParts = 0);

}  // namespace hdgltf::gl

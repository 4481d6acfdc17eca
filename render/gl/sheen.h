#pragma once
// KHR_materials_sheen's tabulated directional albedo (the project's own table, from the C++
// double-precision lobe in brdfReference.h; docs/rendering.md#sheen compares it with the
// Khronos Sample Renderer's lut_sheen_E.png).
//   std::vector<glm::vec2> t = GenerateSheenAlbedoTable(64);
//   // t[y * 64 + x] at N.V = x / 63, sheen roughness y / 63
#include <vector>

#include <glm/vec2.hpp>

namespace hdgltf::gl {

/// size x size entries (size >= 2), row-major; column x is N.V = x / (size - 1), row y is the
/// sheen roughness y / (size - 1), read at texture coordinate (value (size - 1) + 0.5) / size
/// as the BRDF table is. Per entry:
///   .x  E(N.V) = integral of D V (n.l) dl (sheen color 1), reference::SheenAlbedo;
///   .y  2 * integral over mu in [0, 1] of max(E(N.V), E(mu)) mu: the cosine-weighted mean over
///       the hemisphere of the max in the base layer's albedo scaling
///       min(1 - m E(N.V), 1 - m E(N.L)), i.e. what a diffuse base keeps under a smooth
///       environment is 1 - m * .y.
/// Rows in parallel (TBB); about 0.1 s at size 64 on two cores.
std::vector<glm::vec2> GenerateSheenAlbedoTable(int size);

/// The same table, computed once per process and size (thread safe).
const std::vector<glm::vec2>& SharedSheenAlbedoTable(int size);

/// The table size the GL delegate uses.
constexpr int kSheenTableSize = 64;

}  // namespace hdgltf::gl

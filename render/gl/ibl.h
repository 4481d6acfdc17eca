#pragma once
// Image-based lighting precomputation on the CPU (the split-sum approximation).
// The BRDF lookup table: for N.V and perceptual roughness (alpha = roughness^2), the scale A
// and bias B with  integral of f_spec(l, v) (n.l) dl = F0 * A + B  for the glTF BRDF's
// specular lobe (Trowbridge-Reitz D, height-correlated Smith V, Schlick F), integrated by
// GGX importance sampling over a Hammersley sequence. Compared with the Khronos Sample
// Renderer's lut_ggx.png by tests/render/gl/ibl_test.cpp.
#include <vector>

#include <glm/vec2.hpp>

namespace hdgltf::gl {

/// (A, B) at one point, with `samples` importance samples (N.V and roughness in [0, 1]).
glm::dvec2 IntegrateBrdfLut(double NdotV, double roughness, int samples);

/// A size x size table, row-major; column x is N.V = (x + 0.5) / size, row y is roughness
/// (y + 0.5) / size (row 0 smooth, as the Khronos table's first row). Rows in parallel (TBB).
std::vector<glm::vec2> GenerateBrdfLut(int size, int samples);

}  // namespace hdgltf::gl

#pragma once
// Image-based lighting precomputation on the CPU (the split-sum approximation).
// The BRDF lookup table: for N.V and perceptual roughness (alpha = roughness^2), the scale A
// and bias B with  integral of f_spec(l, v) (n.l) dl = F0 * A + B  for the glTF BRDF's
// specular lobe (Trowbridge-Reitz D, height-correlated Smith V, Schlick F), integrated by
// GGX importance sampling over a Hammersley sequence. Compared with the Khronos Sample
// Renderer's lut_ggx.png by tests/render/gl/ibl_test.cpp.
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace hdgltf::gl {

/// Visible-normal samples per entry of the table the GL delegate uses: within 0.2 % of a
/// converged table (tests/render/gl/ibl_test.cpp).
constexpr int kBrdfLutSamples = 512;

/// (A, B) at one point, with `samples` importance samples (N.V and roughness in [0, 1]).
glm::dvec2 IntegrateBrdfLut(double NdotV, double roughness, int samples);

/// T(N.V) = (1/pi) integral of (1 - V.H)^5 (n.l) dl, h = normalize(l + v): the Fresnel
/// weight the glTF dielectric takes from its diffuse lobe, (1 - w max Fr(V.H)), averaged
/// over a cosine-weighted hemisphere (independent of roughness), with `samples` samples.
double IntegrateDiffuseFresnel(double NdotV, int samples);

/// (A, B, T) in a size x size table (size >= 2), row-major; column x is N.V = x / (size - 1), row y is
/// roughness y / (size - 1) (row 0 smooth), so the end points roughness 1 and N.V 1 are
/// entries, not extrapolated; a lookup of (N.V, roughness) reads texture coordinate
/// (value (size - 1) + 0.5) / size. Rows in parallel (TBB).
std::vector<glm::vec3> GenerateBrdfLut(int size, int samples);

}  // namespace hdgltf::gl

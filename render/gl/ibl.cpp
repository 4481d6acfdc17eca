#include "ibl.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <tbb/parallel_for.h>

#include "brdfReference.h"

namespace hdgltf::gl {
namespace {

// Hammersley point i of n: (i / n, radical inverse of i in base 2).
glm::dvec2 Hammersley(std::uint32_t i, std::uint32_t n) {
  std::uint32_t bits = i;
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return {double(i) / double(n), double(bits) * 2.3283064365386963e-10};
}

}  // namespace

glm::dvec2 IntegrateBrdfLut(double NdotV, double roughness, int samples) {
  NdotV = std::clamp(NdotV, 1e-4, 1.0);
  const double alpha = std::max(roughness * roughness, 1e-4);
  const glm::dvec3 v(std::sqrt(1.0 - NdotV * NdotV), 0.0, NdotV);
  double a = 0.0, b = 0.0;
  for (int i = 0; i < samples; ++i) {
    const glm::dvec2 xi = Hammersley(std::uint32_t(i), std::uint32_t(samples));
    // GGX (Trowbridge-Reitz) distributed half vector around n = +Z.
    const double phi = 2.0 * M_PI * xi.x;
    const double cosTheta = std::sqrt((1.0 - xi.y) / (1.0 + (alpha * alpha - 1.0) * xi.y));
    const double sinTheta = std::sqrt(std::max(0.0, 1.0 - cosTheta * cosTheta));
    const glm::dvec3 h(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta);
    const double VdotH = glm::dot(v, h);
    const glm::dvec3 l = 2.0 * VdotH * h - v;
    const double NdotL = l.z, NdotH = h.z;
    if (NdotL <= 0.0 || VdotH <= 0.0) continue;
    // f (n.l) / pdf with pdf(l) = D (n.h) / (4 v.h): D cancels.
    const double vis = reference::VisibilitySmithGgxCorrelated(NdotL, NdotV, alpha);
    const double weight = vis * NdotL * 4.0 * VdotH / NdotH;
    const double fc = std::pow(1.0 - VdotH, 5.0);
    a += (1.0 - fc) * weight;
    b += fc * weight;
  }
  return {a / samples, b / samples};
}

std::vector<glm::vec2> GenerateBrdfLut(int size, int samples) {
  std::vector<glm::vec2> lut(std::size_t(size) * std::size_t(size));
  tbb::parallel_for(0, size, [&](int y) {
    for (int x = 0; x < size; ++x) {
      lut[std::size_t(y) * std::size_t(size) + std::size_t(x)] =
          glm::vec2(IntegrateBrdfLut((x + 0.5) / size, (y + 0.5) / size, samples));
    }
  });
  return lut;
}

}  // namespace hdgltf::gl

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

// Hammersley point i of n: ((i + 0.5) / n, radical inverse of i in base 2); the half-step
// offset centres the first coordinate's strata (an i / n grid biases a sum by O(1 / n)).
glm::dvec2 Hammersley(std::uint32_t i, std::uint32_t n) {
  std::uint32_t bits = i;
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return {(double(i) + 0.5) / double(n), double(bits) * 2.3283064365386963e-10};
}

}  // namespace

glm::dvec2 IntegrateBrdfLut(double NdotV, double roughness, int samples) {
  NdotV = std::clamp(NdotV, 1e-4, 1.0);
  const double alpha = std::max(roughness * roughness, 1e-4);
  const glm::dvec3 v(std::sqrt(1.0 - NdotV * NdotV), 0.0, NdotV);
  // Smith Lambda for the height-correlated G2 = 1 / (1 + Lambda(v) + Lambda(l)), the form of
  // Appendix B's V = G2 / (4 N.L N.V).
  auto lambda = [&](double c) {
    const double t2 = std::max(0.0, 1.0 - c * c) / std::max(c * c, 1e-300);
    return 0.5 * (std::sqrt(1.0 + alpha * alpha * t2) - 1.0);
  };
  const double lambdaV = lambda(NdotV);
  // GGX visible normals of v (Heitz 2018): f (n.l) / pdf = F G2 / G1(v), so the estimate of
  // the scale and bias needs no D and has little variance even for rough lobes.
  const glm::dvec3 vh = glm::normalize(glm::dvec3(alpha * v.x, alpha * v.y, v.z));
  const double lensq = vh.x * vh.x + vh.y * vh.y;
  const glm::dvec3 t1 = lensq > 0.0 ? glm::dvec3(-vh.y, vh.x, 0.0) / std::sqrt(lensq) : glm::dvec3(1.0, 0.0, 0.0);
  const glm::dvec3 t2 = glm::cross(vh, t1);
  double a = 0.0, b = 0.0;
  for (int i = 0; i < samples; ++i) {
    const glm::dvec2 xi = Hammersley(std::uint32_t(i), std::uint32_t(samples));
    const double r = std::sqrt(xi.x), phi = 2.0 * M_PI * xi.y;
    const double p1 = r * std::cos(phi);
    const double s = 0.5 * (1.0 + vh.z);
    const double p2 = (1.0 - s) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + s * r * std::sin(phi);
    const glm::dvec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
    const glm::dvec3 h = glm::normalize(glm::dvec3(alpha * nh.x, alpha * nh.y, std::max(0.0, nh.z)));
    const double VdotH = glm::dot(v, h);
    const glm::dvec3 l = 2.0 * VdotH * h - v;
    if (l.z <= 0.0 || VdotH <= 0.0) continue;
    const double weight = (1.0 + lambdaV) / (1.0 + lambdaV + lambda(l.z));
    const double fc = std::pow(1.0 - VdotH, 5.0);
    a += (1.0 - fc) * weight;
    b += fc * weight;
  }
  return {a / samples, b / samples};
}

double IntegrateDiffuseFresnel(double NdotV, int samples) {
  NdotV = std::clamp(NdotV, 1e-4, 1.0);
  const glm::dvec3 v(std::sqrt(1.0 - NdotV * NdotV), 0.0, NdotV);
  double t = 0.0;
  for (int i = 0; i < samples; ++i) {
    // Cosine-distributed l around n = +Z: the estimator of (1/pi) integral g (n.l) dl is g.
    const glm::dvec2 xi = Hammersley(std::uint32_t(i), std::uint32_t(samples));
    const double phi = 2.0 * M_PI * xi.x, cosTheta = std::sqrt(1.0 - xi.y), sinTheta = std::sqrt(xi.y);
    const glm::dvec3 l(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta);
    const double VdotH = std::clamp(glm::dot(v, glm::normalize(l + v)), 0.0, 1.0);
    t += std::pow(1.0 - VdotH, 5.0);
  }
  return t / samples;
}

std::vector<glm::vec3> GenerateBrdfLut(int size, int samples) {
  std::vector<glm::vec3> lut(std::size_t(size) * std::size_t(size));
  std::vector<double> fresnelLoss(static_cast<std::size_t>(size));
  for (int x = 0; x < size; ++x) fresnelLoss[std::size_t(x)] = IntegrateDiffuseFresnel(double(x) / (size - 1), samples);
  tbb::parallel_for(0, size, [&](int y) {
    for (int x = 0; x < size; ++x) {
      const glm::dvec2 ab = IntegrateBrdfLut(double(x) / (size - 1), double(y) / (size - 1), samples);
      lut[std::size_t(y) * std::size_t(size) + std::size_t(x)] = glm::vec3(float(ab.x), float(ab.y), float(fresnelLoss[std::size_t(x)]));
    }
  });
  return lut;
}

}  // namespace hdgltf::gl

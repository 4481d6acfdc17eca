#pragma once
// The glTF 2.0 BRDF (Appendix B, with KHR_materials_ior and KHR_materials_specular) in
// double precision, written straight from the specification's formulas with no numerical
// guards: the reference the GLSL implementation (lightingGlsl.cpp, hdBrdf) is measured against.
// Returns f (per color channel) without the N.L factor; NaN/Inf where the math is undefined
// (e.g. roughness 0 at N.H = 1, the delta peak).
#include <algorithm>
#include <array>
#include <cmath>

namespace hdgltf::gl::reference {

struct BrdfInputs {
  double NdotL = 1, NdotV = 1, NdotH = 1, VdotH = 1;
  std::array<double, 3> baseColor{1, 1, 1};
  double metallic = 1, roughness = 1;
  double ior = 1.5;
  double specularWeight = 1;
  std::array<double, 3> specularColor{1, 1, 1};
};

/// Trowbridge-Reitz: D = a^2 / (pi ((N.H)^2 (a^2 - 1) + 1)^2), a = roughness^2.
inline double DistributionGgx(double NdotH, double alpha) {
  const double a2 = alpha * alpha;
  const double f = NdotH * NdotH * (a2 - 1.0) + 1.0;
  return a2 / (M_PI * f * f);
}

/// Height-correlated Smith: V = 0.5 / (N.L sqrt((N.V)^2 (1 - a^2) + a^2) + N.V sqrt((N.L)^2 (1 - a^2) + a^2)).
inline double VisibilitySmithGgxCorrelated(double NdotL, double NdotV, double alpha) {
  const double a2 = alpha * alpha;
  const double gv = NdotL * std::sqrt(NdotV * NdotV * (1.0 - a2) + a2);
  const double gl = NdotV * std::sqrt(NdotL * NdotL * (1.0 - a2) + a2);
  return 0.5 / (gv + gl);
}

/// material = mix(dielectric_brdf, metal_brdf, metallic), with
/// metal_brdf = specular_brdf * (baseColor + (1 - baseColor) (1 - V.H)^5),
/// dielectric_brdf = (1 - w max(Fr)) diffuse_brdf + w Fr specular_brdf,
/// Fr = F0 + (1 - F0)(1 - V.H)^5, F0 = min(((ior - 1)/(ior + 1))^2 specularColor, 1),
/// diffuse_brdf = baseColor / pi, specular_brdf = V * D.
inline std::array<double, 3> Brdf(const BrdfInputs& in) {
  const double alpha = in.roughness * in.roughness;
  const double spec = VisibilitySmithGgxCorrelated(in.NdotL, in.NdotV, alpha) * DistributionGgx(in.NdotH, alpha);
  const double t5 = std::pow(1.0 - std::abs(in.VdotH), 5.0);
  const double r = (in.ior - 1.0) / (in.ior + 1.0);
  std::array<double, 3> fr{};
  double maxFr = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double f0 = std::min(r * r * in.specularColor[c], 1.0);
    fr[c] = f0 + (1.0 - f0) * t5;
    maxFr = std::max(maxFr, fr[c]);
  }
  std::array<double, 3> out{};
  for (int c = 0; c < 3; ++c) {
    const double dielectric =
        (1.0 - in.specularWeight * maxFr) * in.baseColor[c] / M_PI + in.specularWeight * fr[c] * spec;
    const double metal = (in.baseColor[c] + (1.0 - in.baseColor[c]) * t5) * spec;
    out[c] = dielectric * (1.0 - in.metallic) + metal * in.metallic;
  }
  return out;
}

}  // namespace hdgltf::gl::reference

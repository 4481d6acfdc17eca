#pragma once
// The glTF 2.0 BRDF (Appendix B, with KHR_materials_ior, _specular and _sheen) in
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

// KHR_materials_sheen: the "Charlie" lobe of Estevez and Kulla 2017, as the extension's
// implementation notes give it, with alpha_g = sheenRoughness^2 (at least kSheenMinAlpha: the
// distribution's exponent 1 / (2 alpha_g) stays finite; the limit alpha_g -> 0 reflects
// nothing, and kSheenMinAlpha reflects almost nothing). No Fresnel term.
constexpr double kSheenMinAlpha = 1e-4;
inline double SheenAlpha(double sheenRoughness) { return std::max(sheenRoughness * sheenRoughness, kSheenMinAlpha); }

/// D = (2 + 1 / alpha_g) sin(theta_h)^(1 / alpha_g) / (2 pi).
inline double DistributionCharlie(double NdotH, double alphaG) {
  const double sin2h = std::max(0.0, 1.0 - NdotH * NdotH);
  return (2.0 + 1.0 / alphaG) * std::pow(sin2h, 0.5 / alphaG) / (2.0 * M_PI);
}

/// The extension's fitted Lambda: l(x) = a / (1 + b x^c) + d x + e, coefficients interpolated
/// by (1 - alpha_g)^2; Lambda = exp(l(cos)) below cos 0.5, exp(2 l(0.5) - l(1 - cos)) above.
inline double SheenLambda(double cosTheta, double alphaG) {
  const double t = (1.0 - alphaG) * (1.0 - alphaG);
  auto mix = [t](double a, double b) { return a + (b - a) * t; };
  auto l = [&](double x) {
    return mix(21.5473, 25.3245) / (1.0 + mix(3.82987, 3.32435) * std::pow(x, mix(0.19823, 0.16801))) +
           mix(-1.97760, -1.27393) * x + mix(-4.32054, -4.85967);
  };
  const double c = std::abs(cosTheta);
  return c < 0.5 ? std::exp(l(c)) : std::exp(2.0 * l(0.5) - l(1.0 - c));
}

/// V = 1 / ((1 + Lambda(N.V) + Lambda(N.L)) 4 N.V N.L), at most 1 (the Khronos Sample
/// Renderer's bound, which keeps f N.L finite where both directions graze).
inline double VisibilitySheen(double NdotL, double NdotV, double alphaG) {
  const double d = (1.0 + SheenLambda(NdotV, alphaG) + SheenLambda(NdotL, alphaG)) * 4.0 * NdotV * NdotL;
  return d > 1.0 ? 1.0 / d : 1.0;
}

/// The sheen lobe for sheen color 1: D V (without N.L).
inline double SheenBrdf(double NdotL, double NdotV, double NdotH, double sheenRoughness) {
  const double a = SheenAlpha(sheenRoughness);
  return DistributionCharlie(NdotH, a) * VisibilitySheen(NdotL, NdotV, a);
}

/// Its directional albedo E(N.V) = integral of D V (n.l) dl over the hemisphere, by a
/// product rule over the half vector (dl = 4 (v.h) dh): `heights` points in cos(theta_h) =
/// u^2 (dense where the lobe lies, at theta_h near pi/2, for small roughness) times `azimuths`
/// points in phi_h over the half circle (the lobe is symmetric about the plane of n and v).
inline double SheenAlbedo(double NdotV, double sheenRoughness, int heights = 512, int azimuths = 128) {
  NdotV = std::clamp(NdotV, 0.0, 1.0);
  const double sv = std::sqrt(std::max(0.0, 1.0 - NdotV * NdotV));  // v = (sv, 0, NdotV)
  double sum = 0.0;
  for (int i = 0; i < heights; ++i) {
    const double u = (i + 0.5) / heights;
    const double c = u * u, dc = 2.0 * u / heights;
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    double ring = 0.0;
    for (int j = 0; j < azimuths; ++j) {
      const double phi = M_PI * (j + 0.5) / azimuths;
      const double hx = s * std::cos(phi);
      const double VdotH = sv * hx + NdotV * c;
      if (VdotH <= 0.0) continue;
      const double NdotL = 2.0 * VdotH * c - NdotV;  // l = 2 (v.h) h - v
      if (NdotL <= 0.0) continue;
      ring += SheenBrdf(NdotL, NdotV, c, sheenRoughness) * NdotL * 4.0 * VdotH;
    }
    sum += ring * (M_PI / azimuths) * dc;
  }
  return 2.0 * sum;  // both halves of the azimuth circle
}

/// f = sheenColor D V + base min(1 - max(sheenColor) E(N.V), 1 - max(sheenColor) E(N.L)): the
/// base layer's albedo scaling of the extension (Conty and Kulla), with E the directional
/// albedo above; at least 0 (E exceeds 1 where the view grazes, under the bound on V).
inline double SheenAlbedoScaling(double maxSheenColor, double EV, double EL) {
  return std::max(0.0, std::min(1.0 - maxSheenColor * EV, 1.0 - maxSheenColor * EL));
}

}  // namespace hdgltf::gl::reference

#pragma once
// The glTF 2.0 BRDF (Appendix B, with KHR_materials_ior, _specular, _sheen, _iridescence and
// _anisotropy) in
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
  /// KHR_materials_iridescence: strength (0: no film), the film's IOR and thickness (nm).
  double iridescence = 0, iridescenceIor = 1.3, iridescenceThickness = 400;
  /// KHR_materials_anisotropy: strength (0: isotropic) and the directions' projections on the
  /// anisotropy frame (T the direction of the rougher axis, B = N x T).
  double anisotropy = 0;
  double TdotH = 0, BdotH = 0, TdotV = 0, BdotV = 0, TdotL = 0, BdotL = 0;
  /// KHR_materials_transmission: the share of the dielectric's base that is the specular BTDF
  /// rather than the diffuse lobe (Brdf keeps (1 - transmission) of the diffuse; Btdf).
  double transmission = 0;
};

/// KHR_materials_anisotropy: alpha_t = mix(alpha, 1, strength^2) along T, alpha_b = alpha along B.
inline double AnisotropicAlpha(double alpha, double strength) { return alpha + (1.0 - alpha) * strength * strength; }
/// Anisotropic GGX: D = 1 / (pi at ab ((T.H / at)^2 + (B.H / ab)^2 + (N.H)^2)^2).
inline double DistributionGgxAnisotropic(double NdotH, double TdotH, double BdotH, double at, double ab) {
  const double x = TdotH / at, y = BdotH / ab;
  const double f = x * x + y * y + NdotH * NdotH;
  return 1.0 / (M_PI * at * ab * f * f);
}
/// Its height-correlated Smith visibility: 0.5 / (N.L |(at T.V, ab B.V, N.V)| + N.V |(at T.L, ab B.L, N.L)|).
inline double VisibilitySmithGgxAnisotropic(double NdotL, double NdotV, double TdotV, double BdotV, double TdotL, double BdotL,
                                           double at, double ab) {
  const double gv = NdotL * std::sqrt(at * at * TdotV * TdotV + ab * ab * BdotV * BdotV + NdotV * NdotV);
  const double gl = NdotV * std::sqrt(at * at * TdotL * TdotL + ab * ab * BdotL * BdotL + NdotL * NdotL);
  return 0.5 / (gv + gl);
}

// KHR_materials_iridescence: the reflectance of a thin dielectric film (IOR `filmIor`,
// `thicknessNm` thick) between the outside (IOR `outsideIor`) and a base of normal-incidence
// reflectance `baseF0`, at the angle of incidence whose cosine is `cosTheta1`: the Airy sum
// of Belcour and Barla 2017 in the extension's form (Schlick at both interfaces, the
// base's IOR inferred from F0 + 1e-4 with no extinction, phase shifts 0 or pi, the first two
// orders of the spectral integral in Fourier space against Gaussian fits of the CIE XYZ
// matching functions, to linear Rec.709). A film of zero thickness is no film: the base's
// own Schlick Fresnel.
inline std::array<double, 3> ThinFilmSensitivity(double opd, const std::array<double, 3>& shift) {
  const double phase = 2.0 * M_PI * opd * 1e-9;
  const double val[3] = {5.4856e-13, 4.4201e-13, 5.2481e-13};
  const double pos[3] = {1.6810e+06, 1.7953e+06, 2.2084e+06};
  const double var[3] = {4.3278e+09, 9.3046e+09, 6.6121e+09};
  double xyz[3];
  for (int c = 0; c < 3; ++c) {
    xyz[c] = val[c] * std::sqrt(2.0 * M_PI * var[c]) * std::cos(pos[c] * phase + shift[c]) * std::exp(-phase * phase * var[c]);
  }
  xyz[0] += 9.7470e-14 * std::sqrt(2.0 * M_PI * 4.5282e+09) * std::cos(2.2399e+06 * phase + shift[0]) *
            std::exp(-4.5282e+09 * phase * phase);
  for (double& x : xyz) x /= 1.0685e-7;
  return {3.2404542 * xyz[0] - 1.5371385 * xyz[1] - 0.4985314 * xyz[2],
          -0.9692660 * xyz[0] + 1.8760108 * xyz[1] + 0.0415560 * xyz[2],
          0.0556434 * xyz[0] - 0.2040259 * xyz[1] + 1.0572252 * xyz[2]};
}

inline std::array<double, 3> IridescentFresnel(double outsideIor, double filmIor, const std::array<double, 3>& baseF0,
                                               double thicknessNm, double cosTheta1) {
  auto schlick = [](double f0, double c) { return f0 + (1.0 - f0) * std::pow(1.0 - c, 5.0); };
  std::array<double, 3> out{};
  if (thicknessNm <= 0.0) {
    for (int c = 0; c < 3; ++c) out[c] = schlick(baseF0[c], cosTheta1);
    return out;
  }
  const double r0 = std::pow((filmIor - outsideIor) / (filmIor + outsideIor), 2.0);
  const double R12 = schlick(r0, cosTheta1), T121 = 1.0 - R12;
  const double sin2Sq = std::pow(outsideIor / filmIor, 2.0) * (1.0 - cosTheta1 * cosTheta1);
  const double cos2Sq = 1.0 - sin2Sq;
  if (cos2Sq < 0.0) return {1.0, 1.0, 1.0};  // total internal reflection
  const double cosTheta2 = std::sqrt(cos2Sq);
  const double phi12 = filmIor < outsideIor ? M_PI : 0.0, phi21 = M_PI - phi12;
  const double opd = 2.0 * filmIor * thicknessNm * cosTheta2;
  std::array<double, 3> R23{}, phi{}, r123{}, Rs{}, I{};
  for (int c = 0; c < 3; ++c) {
    const double sq = std::sqrt(baseF0[c] + 1e-4);
    const double baseIor = (1.0 + sq) / (1.0 - sq);
    R23[c] = schlick(std::pow((baseIor - filmIor) / (baseIor + filmIor), 2.0), cosTheta2);
    phi[c] = phi21 + (baseIor < filmIor ? M_PI : 0.0);
    const double R123 = std::clamp(R12 * R23[c], 1e-5, 0.9999);
    r123[c] = std::sqrt(R123);
    Rs[c] = T121 * T121 * R23[c] / (1.0 - R123);
    I[c] = R12 + Rs[c];
  }
  std::array<double, 3> Cm{};
  for (int c = 0; c < 3; ++c) Cm[c] = Rs[c] - T121;
  for (int m = 1; m <= 2; ++m) {
    const std::array<double, 3> S = ThinFilmSensitivity(m * opd, {m * phi[0], m * phi[1], m * phi[2]});
    for (int c = 0; c < 3; ++c) {
      Cm[c] *= r123[c];
      I[c] += Cm[c] * 2.0 * S[c];
    }
  }
  for (int c = 0; c < 3; ++c) out[c] = std::max(I[c], 0.0);
  return out;
}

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
/// diffuse_brdf = baseColor / pi, specular_brdf = V * D (KHR_materials_anisotropy: the
/// anisotropic D and V above).
/// KHR_materials_iridescence (strength k > 0) replaces the Fresnel terms, at V.H:
/// metal Fm = mix(Schlick(baseColor), F_film(baseColor), k), metal_brdf = Fm specular_brdf;
/// dielectric Fd = mix(w Fr, F_film(w F0), k), dielectric_brdf = (1 - max(Fd)) diffuse_brdf +
/// Fd specular_brdf (the extension's iridescent_dielectric_layer with KHR_materials_specular).
inline std::array<double, 3> Brdf(const BrdfInputs& in) {
  const double alpha = in.roughness * in.roughness;
  double spec = VisibilitySmithGgxCorrelated(in.NdotL, in.NdotV, alpha) * DistributionGgx(in.NdotH, alpha);
  if (in.anisotropy > 0.0) {
    const double at = AnisotropicAlpha(alpha, in.anisotropy);
    spec = VisibilitySmithGgxAnisotropic(in.NdotL, in.NdotV, in.TdotV, in.BdotV, in.TdotL, in.BdotL, at, alpha) *
           DistributionGgxAnisotropic(in.NdotH, in.TdotH, in.BdotH, at, alpha);
  }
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
  if (in.iridescence > 0.0) {
    std::array<double, 3> f0w{};
    for (int c = 0; c < 3; ++c) f0w[c] = in.specularWeight * std::min(r * r * in.specularColor[c], 1.0);
    const double vh = std::abs(in.VdotH);
    const auto filmD = IridescentFresnel(1.0, in.iridescenceIor, f0w, in.iridescenceThickness, vh);
    const auto filmM = IridescentFresnel(1.0, in.iridescenceIor, in.baseColor, in.iridescenceThickness, vh);
    std::array<double, 3> fd{};
    double maxFd = 0.0;
    for (int c = 0; c < 3; ++c) {
      fd[c] = in.specularWeight * fr[c] + (filmD[c] - in.specularWeight * fr[c]) * in.iridescence;
      maxFd = std::max(maxFd, fd[c]);
    }
    for (int c = 0; c < 3; ++c) {
      const double schlickM = in.baseColor[c] + (1.0 - in.baseColor[c]) * t5;
      const double fm = schlickM + (filmM[c] - schlickM) * in.iridescence;
      const double dielectric = (1.0 - maxFd) * (1.0 - in.transmission) * in.baseColor[c] / M_PI + fd[c] * spec;
      out[c] = dielectric * (1.0 - in.metallic) + fm * spec * in.metallic;
    }
    return out;
  }
  for (int c = 0; c < 3; ++c) {
    const double dielectric =
        (1.0 - in.specularWeight * maxFr) * (1.0 - in.transmission) * in.baseColor[c] / M_PI + in.specularWeight * fr[c] * spec;
    const double metal = (in.baseColor[c] + (1.0 - in.baseColor[c]) * t5) * spec;
    out[c] = dielectric * (1.0 - in.metallic) + metal * in.metallic;
  }
  return out;
}

/// KHR_materials_clearcoat over the material (the coat's normal the base's): coated =
/// mix(material, D V of the coat's alpha, clearcoat Fc), Fc = 0.04 + 0.96 (1 - V.H)^5 (the
/// extension's layering; the coat's IOR is 1.5). Returns the mix weight clearcoat Fc and the
/// coat's lobe D V (without N.L) in `lobe`.
inline double ClearcoatLayer(double clearcoat, double clearcoatRoughness, double NdotL, double NdotV, double NdotH, double VdotH,
                             double* lobe) {
  const double a = clearcoatRoughness * clearcoatRoughness;
  *lobe = DistributionGgx(NdotH, a) * VisibilitySmithGgxCorrelated(NdotL, NdotV, a);
  return clearcoat * (0.04 + 0.96 * std::pow(1.0 - std::abs(VdotH), 5.0));
}

/// KHR_materials_transmission, thin-walled: the specular BTDF for light arriving from below
/// the surface. The glTF BTDF is the specular lobe of the light mirrored through the surface,
/// so the inputs are the mirrored light's: NdotL = N.mirror(L) (= |N.L|), NdotH and VdotH of
/// h = normalize(mirror(L) + V). f_t = transmission (1 - metallic) (1 - max Fd(V.H)) baseColor D V
/// (without |N.L|), with Fd the dielectric's Fresnel (w Fr, or the film's mix with
/// KHR_materials_iridescence), the base's share of fresnel_mix.
inline std::array<double, 3> Btdf(const BrdfInputs& in) {
  const double alpha = in.roughness * in.roughness;
  const double spec = VisibilitySmithGgxCorrelated(in.NdotL, in.NdotV, alpha) * DistributionGgx(in.NdotH, alpha);
  const double t5 = std::pow(1.0 - std::abs(in.VdotH), 5.0);
  const double r = (in.ior - 1.0) / (in.ior + 1.0);
  std::array<double, 3> f0w{};
  double maxFd = 0.0;
  for (int c = 0; c < 3; ++c) f0w[c] = in.specularWeight * std::min(r * r * in.specularColor[c], 1.0);
  const auto film = in.iridescence > 0.0 ? IridescentFresnel(1.0, in.iridescenceIor, f0w, in.iridescenceThickness, std::abs(in.VdotH)) : f0w;
  for (int c = 0; c < 3; ++c) {
    const double f0 = std::min(r * r * in.specularColor[c], 1.0);
    const double fr = in.specularWeight * (f0 + (1.0 - f0) * t5);
    maxFd = std::max(maxFd, fr + (film[c] - fr) * in.iridescence);
  }
  std::array<double, 3> out{};
  for (int c = 0; c < 3; ++c) out[c] = in.transmission * (1.0 - in.metallic) * (1.0 - maxFd) * in.baseColor[c] * spec;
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

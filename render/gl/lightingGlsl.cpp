// The lighting GLSL shared by every program (shaderGen.h, LightingGlsl), in parts kept in
// order (lightingGlslParts.h): the glTF BRDF, its layers, punctual lights and the
// environment's maps and lights (here); the per-pixel sampled environment terms
// (environmentGlsl.cpp); the reference mode's Monte Carlo integrator (referenceGlsl.cpp); and
// hdShade, which puts them together (shadeGlsl.cpp).
#include <string>

#include "lightingGlslParts.h"
#include "shaderGen.h"

namespace hdgltf::gl {
namespace {

// The glTF 2.0 BRDF (Appendix B, with KHR_materials_ior/specular/clearcoat/sheen/iridescence/
// anisotropy) and lighting, shared by every program. hdBrdf* mirror render/gl/brdfReference.h
// (C++, double) line by line; the numerical guards are listed in docs/materials.md.
const char* const kBrdfGlsl = R"GLSL(
const float HD_PI = 3.14159265358979;
const float HD_BIG = 1e30;  // specular values above this are clamped (float range guard)
struct SurfaceInputs {
  vec3 baseColor; float alpha; float metallic; float roughness; vec3 normal;
  float occlusion; vec3 emissive; float alphaCutoff; float ior;
  float specular; vec3 specularColor;
  float clearcoat; float clearcoatRoughness; vec3 clearcoatNormal;
  vec3 sheenColor; float sheenRoughness;
  float iridescence; float iridescenceIor; float iridescenceThickness;
  float anisotropy; vec3 anisotropyDirection;  // strength, and the direction (world, on the surface)
  float transmission; float thickness; vec3 attenuationColor; float attenuationDistance; float dispersion;
  bool unlit; bool customColor; vec3 color;
};
SurfaceInputs hdDefaultSurface(vec3 ng) {
  SurfaceInputs s;
  s.baseColor = vec3(1.0); s.alpha = 1.0; s.metallic = 1.0; s.roughness = 1.0; s.normal = ng;
  s.occlusion = 1.0; s.emissive = vec3(0.0); s.alphaCutoff = 0.5; s.ior = 1.5;
  s.specular = 1.0; s.specularColor = vec3(1.0);
  s.clearcoat = 0.0; s.clearcoatRoughness = 0.0; s.clearcoatNormal = ng;
  s.sheenColor = vec3(0.0); s.sheenRoughness = 0.0;
  s.iridescence = 0.0; s.iridescenceIor = 1.3; s.iridescenceThickness = 400.0;
  s.anisotropy = 0.0; s.anisotropyDirection = vec3(0.0);
  s.transmission = 0.0; s.thickness = 0.0; s.attenuationColor = vec3(1.0); s.attenuationDistance = 0.0; s.dispersion = 0.0;
  s.unlit = false; s.customColor = false; s.color = vec3(0.0);
  return s;
}
uniform int u_lightCount;
uniform int u_lightType[HD_MAX_LIGHTS];      // 0 directional, 1 point, 2 spot
uniform vec3 u_lightColor[HD_MAX_LIGHTS];    // linear color * intensity
uniform vec3 u_lightPosition[HD_MAX_LIGHTS]; // camera-relative world position
uniform vec3 u_lightDirection[HD_MAX_LIGHTS];// world direction the light travels
uniform float u_lightRange[HD_MAX_LIGHTS];   // 0 = infinite
uniform vec2 u_lightCone[HD_MAX_LIGHTS];     // spot: (scale, offset) on cos(angle)
uniform mat3 u_toWorking;   // linear Rec.709 -> working space
vec4 hdToWorking(vec4 c) { return vec4(u_toWorking * c.rgb, c.a); }

// Image-based lighting (render/gl/environment.h): world directions are rotated into the
// environment's frame; the cubemaps hold working-space radiance; intensity is applied here.
uniform samplerCube u_envSpecular;   // glossy chain: mip m prefiltered at alpha u_envGlossyAlpha[m]
uniform samplerCubeArray u_envRough; // rough layers: roughness sqrt(last glossy alpha) .. 1
uniform samplerCube u_envIrradiance; // cosine-weighted mean radiance (irradiance / pi)
uniform sampler2D u_brdfLut;         // split-sum (A, B) and diffuse Fresnel T at (N.V, roughness)
uniform sampler2D u_envEquirect;     // the source image (its 2x2 box chain); A: the luminance of the compact lights' texels (0 elsewhere)
uniform float u_envCompactSpread;    // the compact lights' spread alpha (their energy-weighted mean)
uniform int u_envGlossyLevels;
uniform float u_envGlossyAlpha[8];
uniform int u_envRoughLayers;
uniform float u_envIntensity;
uniform mat3 u_envRotation;
// How much of a lobe of this roughness comes from the prefiltered maps (which hold the
// environment less its lights) rather than from the image itself (a mirror): linear in alpha
// up to the first glossy level. The lights carry the rest of their part (hdEnvLightTake).
float hdEnvPrefilteredWeight(float roughness) {
  return clamp(roughness * roughness / u_envGlossyAlpha[0], 0.0, 1.0);
}
vec2 hdEquirectUv(vec3 e) {
  return vec2(0.5 + atan(e.z, e.x) / (2.0 * HD_PI), acos(clamp(e.y, -1.0, 1.0)) / HD_PI);
}
// Of the compact lights' part of the image, what a lobe of GGX alpha `alpha` leaves to the
// lights themselves (shaded with the exact BRDF, hdSpreadD's lobe of width w = alpha^2 +
// 2 spread^2): alpha^2 / w, all of it once the lobe is much wider than the lights, none for a
// mirror, which sees their own shape in the image (hdEnvMirror, hdEnvLobeImage). Until
// session 28 alpha^2 / (alpha^2 + spread^2): the lights carried more of a glossy lobe's glint
// than their radially even lobe can shape (royal_esplanade's metal r0.10 0.995 of exact now,
// 0.986 so).
float hdEnvLightTake(float alpha) {
  float a2 = alpha * alpha, s2 = u_envCompactSpread * u_envCompactSpread;
  return s2 > 0.0 ? a2 / (a2 + 2.0 * s2) : 1.0;
}
// The mass of hdSpreadD's tail (below) for a light of spread `spread`: (1 - sqrt(1 - alpha^2 / w)) / 2.
float hdSpreadTail(float alpha, float spread) {
  float a2 = alpha * alpha, w = a2 + 2.0 * spread * spread;
  return w > 0.0 ? 0.5 * (1.0 - sqrt(max(1.0 - a2 / w, 0.0))) : 0.0;
}
// The compact lights' share of a read of the image (RGB, and A their filtered luminance).
float hdEnvCompactShare(vec4 m) {
  float lum = dot(m.rgb, vec3(0.2126, 0.7152, 0.0722));
  return m.a > 0.0 ? clamp(m.a / max(lum, 1e-30), 0.0, 1.0) : 0.0;
}
// The image as the mirror-like part of a lobe of alpha `alpha` sees it (e in the image's frame).
vec3 hdEnvMirror(vec3 e, float alpha) {
  vec4 m = textureLod(u_envEquirect, hdEquirectUv(e), 0.0);
  float compact = hdEnvCompactShare(m);
  float take = hdEnvLightTake(alpha);
  // The lights give their whole tail (hdSpreadD's `core`): the image keeps the rest of its share.
  take += (1.0 - take) * hdSpreadTail(alpha, u_envCompactSpread);
  return m.rgb * (1.0 - compact * take);
}
// The part of the compact lights' light a sampled lobe of alpha `alpha` takes from their image
// (hdEnvLobeImage) rather than from the lights: what hdSpreadD's core and tail leave,
// (1 - take)(1 - tail), down to nothing as that falls from 0.25 to 0.15 (a lobe over about
// twice the lights' spread, alpha 0.006 for royal_esplanade's, whose glint the light as a disc
// seen from the view shapes well, hdSpreadDDisc; the grid reads the light through a mip as wide
// as its cells, a blur that made up part of hdSpreadD's shortfall at grazing until session 33,
// and left royal_esplanade's metal r0.10 and glossy coat 0.9 % and 2.2 % long once the disc
// took the light: from 0.1 to 0.05 until then).
float hdEnvCompactImageShare(float alpha) {
  float keep = (1.0 - hdEnvLightTake(alpha)) * (1.0 - hdSpreadTail(alpha, u_envCompactSpread));
  return keep * clamp((keep - 0.15) / 0.1, 0.0, 1.0);
}
// Where a lobe of this roughness reads the maps: the rough layers (linear in roughness), at
// layer coordinate `at`, when it returns true; else the glossy chain (linear in alpha between
// its levels) at mip `at`.
bool hdEnvMapsAt(float roughness, out float at) {
  float a = roughness * roughness;
  float last = u_envGlossyAlpha[u_envGlossyLevels - 1];
  if (a >= last) {
    float start = sqrt(last);
    at = clamp((roughness - start) / max(1.0 - start, 1e-6), 0.0, 1.0) * float(u_envRoughLayers - 1);
    return true;
  }
  at = 0.0;
  for (int i = 0; i + 1 < u_envGlossyLevels; ++i) {
    if (a > u_envGlossyAlpha[i]) at = float(i) + clamp((a - u_envGlossyAlpha[i]) / (u_envGlossyAlpha[i + 1] - u_envGlossyAlpha[i]), 0.0, 1.0);
  }
  return false;
}
vec3 hdEnvironment(vec3 dir, float roughness) {
  vec3 e = u_envRotation * dir;
  float at;
  vec3 prefiltered;
  if (hdEnvMapsAt(roughness, at)) {
    float l0 = min(floor(at), float(u_envRoughLayers - 2));
    prefiltered = mix(textureLod(u_envRough, vec4(e, l0), 0.0).rgb, textureLod(u_envRough, vec4(e, l0 + 1.0), 0.0).rgb, at - l0);
  } else {
    prefiltered = textureLod(u_envSpecular, e, at).rgb;
  }
  float t = hdEnvPrefilteredWeight(roughness);
  vec3 mirror = t < 1.0 ? hdEnvMirror(e, roughness * roughness) : vec3(0.0);
  return u_envIntensity * mix(mirror, prefiltered, t);
}
// The environment's brightest regions (a sun), taken out of the maps above and shaded per
// pixel with the exact BRDF, each lobe widened by the region's angular spread. Of an
// extended light (a panel, a window) the maps keep, level by level, what a lobe that narrow
// would see as a blob (environment.cpp: 1 - hdEnvExtendedLightShare of the level's alpha).
// An extended light is listed whole and in parts after the lights (environmentCube.h): a lobe
// takes it whole up to alpha u_envLightParts.x, in parts from .y, linear between
// (hdEnvLightPartShare); the parts carry its diffuse.
const int HD_MAX_ENV_LIGHTS = 80;  // GlEnvironment::kMaxLights + kMaxLightParts
uniform int u_envLightCount;
// xyz: world, unit; w: the GGX alpha its angular spread adds
uniform vec4 u_envLightDirSpread[HD_MAX_ENV_LIGHTS];
// rgb: radiance x solid angle, intensity applied; a: 0 a compact light, 1 an extended one
// whole (hdEnvExtendedLightShare), 2 a part of one
uniform vec4 u_envLightEnergyExtended[HD_MAX_ENV_LIGHTS];
uniform vec2 u_envLightParts;
float hdEnvLightPartShare(float alpha) {
  return clamp((alpha - u_envLightParts.x) / max(u_envLightParts.y - u_envLightParts.x, 1e-6), 0.0, 1.0);
}
vec3 hdEnvironmentIrradiance(vec3 n) { return u_envIntensity * texture(u_envIrradiance, u_envRotation * n).rgb; }
// The table's entries sit at N.V, roughness = i / (size - 1) (ibl.h).
// (A, B, T): the split-sum scale and bias, and the dielectric diffuse lobe's mean Fresnel loss.
vec3 hdEnvBrdf(float NdotV, float roughness) {
  vec2 size = vec2(textureSize(u_brdfLut, 0));
  return texture(u_brdfLut, (vec2(NdotV, roughness) * (size - 1.0) + 0.5) / size).rgb;
}
// Where the prefiltered map is read for a lobe of this roughness: a rough lobe's energy
// leans from the mirror direction R toward N (Lagarde and de Rousiers 2014, the dominant
// direction), which the N = V = R prefilter does not see.
vec3 hdSpecularDirection(vec3 n, vec3 v, float roughness) {
  vec3 r = reflect(-v, n);
  float a = roughness * roughness;
  return normalize(mix(n, r, (1.0 - a) * (sqrt(1.0 - a) + a)));
}
float hdPow5(float x) { float x2 = x * x; return x2 * x2 * x; }
float hdMax3(vec3 v) { return max(v.x, max(v.y, v.z)); }
// Trowbridge-Reitz / GGX distribution D = a^2 / (pi ((N.H)^2 (a^2 - 1) + 1)^2), a = roughness^2.
// Evaluated as (a / f)^2 / pi with f = (1 - x)(1 + x) + x^2 a^2: the same value, but
// 1 - x^2 is exact near x = 1 and f^2 cannot underflow for tiny a. a = 0 gives D = 0
// (the delta peak at x = 1 is not a function value).
float hdBrdfD(float NdotH, float alpha) {
  float x = clamp(NdotH, 0.0, 1.0);
  float f = (1.0 - x) * (1.0 + x) + x * x * (alpha * alpha);
  if (f <= 0.0) return 0.0;
  float q = alpha / f;
  return q * q / HD_PI;
}
// Height-correlated Smith visibility V = G / (4 N.L N.V) (Appendix B).
float hdBrdfV(float NdotL, float NdotV, float alpha) {
  float a2 = alpha * alpha;
  float gv = NdotL * sqrt(NdotV * NdotV * (1.0 - a2) + a2);
  float gl = NdotV * sqrt(NdotL * NdotL * (1.0 - a2) + a2);
  float d = gv + gl;
  return d > 0.0 ? 0.5 / d : 0.0;
}
#ifdef HD_IRIDESCENCE
// KHR_materials_iridescence (compiled only into programs of iridescent materials): the thin
// film's reflectance, line by line brdfReference.h's ThinFilmSensitivity / IridescentFresnel,
// converted from linear Rec.709 into the working space.
vec3 hdThinFilmSensitivity(float opd, vec3 shift) {
  float phase = 2.0 * HD_PI * opd * 1e-9;
  const vec3 val = vec3(5.4856e-13, 4.4201e-13, 5.2481e-13);
  const vec3 pos = vec3(1.6810e+06, 1.7953e+06, 2.2084e+06);
  const vec3 var = vec3(4.3278e+09, 9.3046e+09, 6.6121e+09);
  vec3 xyz = val * sqrt(2.0 * HD_PI * var) * cos(pos * phase + shift) * exp(-phase * phase * var);
  xyz.x += 9.7470e-14 * sqrt(2.0 * HD_PI * 4.5282e+09) * cos(2.2399e+06 * phase + shift.x) * exp(-4.5282e+09 * phase * phase);
  xyz /= 1.0685e-7;
  return mat3(3.2404542, -0.9692660, 0.0556434, -1.5371385, 1.8760108, -0.2040259, -0.4985314, 0.0415560, 1.0572252) * xyz;
}
vec3 hdIridescentFresnel(float filmIor, vec3 baseF0, float thickness, float cosTheta1) {
  float c1 = clamp(cosTheta1, 0.0, 1.0);
  if (thickness <= 0.0) return baseF0 + (1.0 - baseF0) * hdPow5(1.0 - c1);
  float r0 = (filmIor - 1.0) / (filmIor + 1.0);
  float R12 = r0 * r0 + (1.0 - r0 * r0) * hdPow5(1.0 - c1);
  float T121 = 1.0 - R12;
  float sin2Sq = (1.0 - c1 * c1) / (filmIor * filmIor);
  float cos2Sq = 1.0 - sin2Sq;
  if (cos2Sq < 0.0) return vec3(1.0);
  float c2 = sqrt(cos2Sq);
  float phi21 = filmIor < 1.0 ? 0.0 : HD_PI;
  float opd = 2.0 * filmIor * thickness * c2;
  // The base's IOR from F0 + 1e-4, as the extension writes it: above F0 0.9999 (a white
  // metal) it turns negative, which the extension's phase rule then reads as pi; only the
  // pole at F0 + 1e-4 = 1 itself is moved onto that side.
  vec3 sq = sqrt(baseF0 + 1e-4);
  vec3 den = 1.0 - sq;
  den = mix(den, vec3(-1e-6), lessThan(abs(den), vec3(1e-6)));
  vec3 baseIor = (1.0 + sq) / den;
  vec3 q = (baseIor - filmIor) / (baseIor + filmIor);
  vec3 R23 = q * q + (1.0 - q * q) * hdPow5(1.0 - c2);
  vec3 phi = vec3(phi21) + vec3(lessThan(baseIor, vec3(filmIor))) * HD_PI;
  vec3 R123 = clamp(R12 * R23, 1e-5, 0.9999);
  vec3 r123 = sqrt(R123);
  vec3 Rs = T121 * T121 * R23 / (1.0 - R123);
  vec3 I = R12 + Rs;
  vec3 Cm = Rs - T121;
  for (int m = 1; m <= 2; ++m) {
    Cm *= r123;
    I += Cm * 2.0 * hdThinFilmSensitivity(float(m) * opd, float(m) * phi);
  }
  return u_toWorking * max(I, vec3(0.0));
}
#endif
// The dielectric's Fresnel at V.H as its specular lobe sees it, w Fr (Schlick on F0), or
// with KHR_materials_iridescence (irid = strength, film IOR, thickness in nm) mix(w Fr,
// F_film(w F0), strength); the diffuse lobe keeps 1 - max of it.
vec3 hdDielectricFresnel(float VdotH, vec3 f0, float specularWeight, vec3 irid) {
  float x = clamp(VdotH, 0.0, 1.0);
  vec3 fr = specularWeight * (f0 + (1.0 - f0) * hdPow5(1.0 - x));
#ifdef HD_IRIDESCENCE
  if (irid.x > 0.0) fr = mix(fr, hdIridescentFresnel(irid.y, specularWeight * f0, irid.z, x), irid.x);
#endif
  return fr;
}
// The material BRDF f (without N.L): mix(dielectric, metal, metallic) with Schlick Fresnel on
// V.H; KHR_materials_ior sets the dielectric F0, KHR_materials_specular scales it (weight w,
// color): dielectric = (1 - w max(Fr)) diffuse + w Fr specular. KHR_materials_iridescence
// (irid: strength, film IOR, thickness; strength 0 is no film) mixes each Fresnel term toward
// the film's (brdfReference.h, Brdf).
// hdBrdfLobes: the same for a specular lobe D V given as `spec` (the anisotropic lobe's).
vec3 hdBrdfLobes(float spec, float VdotH, vec3 baseColor, float metallic, float ior, float specularWeight, vec3 specularColor,
                 vec3 irid) {
  float x = clamp(VdotH, 0.0, 1.0);
  float t5 = hdPow5(1.0 - x);
  // 1 - (1 - x)^5 as a polynomial: no cancellation when V.H -> 0 (Fresnel -> 1).
  float s5 = x * (5.0 - x * (10.0 - x * (10.0 - x * (5.0 - x))));
  float r = (ior - 1.0) / (ior + 1.0);
  vec3 f0 = min(vec3(r * r) * specularColor, vec3(1.0));
  vec3 fr = f0 + (1.0 - f0) * t5;
  // 1 - w max(Fr) = (1 - w) + w min(1 - Fr), and 1 - Fr = (1 - F0) s5 exactly.
  vec3 oneMinusFr = (1.0 - f0) * s5;
  float diffuseWeight = (1.0 - specularWeight) + specularWeight * min(oneMinusFr.x, min(oneMinusFr.y, oneMinusFr.z));
  vec3 dielectric = diffuseWeight * (baseColor / HD_PI) + specularWeight * fr * spec;
  vec3 metal = (baseColor + (1.0 - baseColor) * t5) * spec;
#ifdef HD_IRIDESCENCE
  if (irid.x > 0.0) {
    vec3 fd = hdDielectricFresnel(x, f0, specularWeight, irid);
    dielectric = (1.0 - hdMax3(fd)) * (baseColor / HD_PI) + fd * spec;
    metal = mix(baseColor + (1.0 - baseColor) * t5, hdIridescentFresnel(irid.y, baseColor, irid.z, x), irid.x) * spec;
  }
#endif
  return mix(dielectric, metal, metallic);
}
// KHR_materials_transmission, thin-walled: the specular BTDF (brdfReference.h Btdf) for light
// from below, given the cosines of the light mirrored through the surface and of h =
// normalize(mirror(l) + v): transmission (1 - metallic) (1 - max Fd(V.H)) baseColor D V.
vec3 hdBtdf(float NdotL, float NdotV, float NdotH, float VdotH, vec3 baseColor, float metallic, float roughness, float ior,
            float specularWeight, vec3 specularColor, vec3 irid, float transmission) {
  float alpha = roughness * roughness;
  float lobe = min(hdBrdfD(NdotH, alpha) * hdBrdfV(NdotL, NdotV, alpha), HD_BIG);
  float x = clamp(VdotH, 0.0, 1.0);
  float r = (ior - 1.0) / (ior + 1.0);
  vec3 f0 = min(vec3(r * r) * specularColor, vec3(1.0));
  float keep = 1.0 - hdMax3(hdDielectricFresnel(x, f0, specularWeight, irid));
  return (transmission * (1.0 - metallic) * keep * lobe) * baseColor;
}
vec3 hdBrdf(float NdotL, float NdotV, float NdotH, float VdotH, vec3 baseColor, float metallic,
            float roughness, float ior, float specularWeight, vec3 specularColor, vec3 irid) {
  float alpha = roughness * roughness;
  float spec = min(hdBrdfD(NdotH, alpha) * hdBrdfV(NdotL, NdotV, alpha), HD_BIG);
  return hdBrdfLobes(spec, VdotH, baseColor, metallic, ior, specularWeight, specularColor, irid);
}
// KHR_materials_anisotropy's GGX (brdfReference.h, DistributionGgxAnisotropic and
// VisibilitySmithGgxAnisotropic) in the frame (T, B, N), at = alpha along T, ab along B:
// D = ab^3 at^3 / (pi |(ab T.H, at B.H, at ab N.H)|^4), the same value as the reference's form
// without dividing by either alpha (ab = 0 gives D = 0, as the isotropic mirror does).
float hdBrdfDAnisotropic(float NdotH, float TdotH, float BdotH, float at, float ab) {
  float a2 = at * ab;
  vec3 f = vec3(ab * TdotH, at * BdotH, a2 * NdotH);
  float d = dot(f, f);
  if (!(d > 0.0) || a2 <= 0.0) return 0.0;
  float w2 = a2 / d;
  return a2 * w2 * w2 / HD_PI;
}
float hdBrdfVAnisotropic(float NdotL, float NdotV, float TdotV, float BdotV, float TdotL, float BdotL, float at, float ab) {
  float gv = NdotL * length(vec3(at * TdotV, ab * BdotV, NdotV));
  float gl = NdotV * length(vec3(at * TdotL, ab * BdotL, NdotL));
  float d = gv + gl;
  return d > 0.0 ? 0.5 / d : 0.0;
}
// alpha along the anisotropy direction: mix(alpha, 1, strength^2).
float hdAnisotropicAlpha(float alpha, float strength) { return mix(alpha, 1.0, strength * strength); }
// KHR_materials_clearcoat layer: Fresnel on N_c.V with F0 = 0.04 (ior 1.5).
float hdCoatFresnel(float NcdotV) { return 0.04 + 0.96 * hdPow5(1.0 - clamp(NcdotV, 0.0, 1.0)); }

#ifdef HD_SHEEN
// KHR_materials_sheen (compiled only into programs of sheen materials): the Charlie lobe,
// line by line brdfReference.h's DistributionCharlie / SheenLambda / VisibilitySheen, and the
// project's table of its directional albedo (sheen.h): R = E(N.V), G = the base's cosine-
// weighted mean of max(E(N.V), E(N.L)) over the hemisphere, at (N.V, sheen roughness).
uniform sampler2D u_sheenAlbedo;
const float HD_SHEEN_MIN_ALPHA = 1e-4;
float hdSheenAlpha(float sheenRoughness) { return max(sheenRoughness * sheenRoughness, HD_SHEEN_MIN_ALPHA); }
float hdSheenD(float NdotH, float a) {
  float x = clamp(NdotH, 0.0, 1.0);
  float sin2h = (1.0 - x) * (1.0 + x);
  return (2.0 + 1.0 / a) * pow(sin2h, 0.5 / a) / (2.0 * HD_PI);
}
float hdSheenFit(float x, float a) {
  float t = (1.0 - a) * (1.0 - a);
  return mix(21.5473, 25.3245, t) / (1.0 + mix(3.82987, 3.32435, t) * pow(x, mix(0.19823, 0.16801, t))) +
         mix(-1.97760, -1.27393, t) * x + mix(-4.32054, -4.85967, t);
}
float hdSheenLambda(float c, float a) {
  c = abs(c);
  return c < 0.5 ? exp(hdSheenFit(c, a)) : exp(2.0 * hdSheenFit(0.5, a) - hdSheenFit(1.0 - c, a));
}
// At most 1 (the Khronos Sample Renderer's bound): f N.L stays finite where both directions graze.
float hdSheenV(float NdotL, float NdotV, float a) {
  float d = (1.0 + hdSheenLambda(NdotV, a) + hdSheenLambda(NdotL, a)) * 4.0 * NdotV * NdotL;
  return d > 1.0 ? 1.0 / d : 1.0;
}
vec2 hdSheenTable(float NdotV, float sheenRoughness) {
  vec2 size = vec2(textureSize(u_sheenAlbedo, 0));
  return texture(u_sheenAlbedo, (clamp(vec2(NdotV, sheenRoughness), 0.0, 1.0) * (size - 1.0) + 0.5) / size).rg;
}
#endif

int hdLightCount() { return min(u_lightCount, HD_MAX_LIGHTS); }
// Direction to light i and its radiance arriving at p (range and cone attenuation applied).
vec3 hdLightAt(int i, vec3 p, out vec3 l) {
  float atten = 1.0;
  if (u_lightType[i] == 0) {
    l = -u_lightDirection[i];
  } else {
    vec3 d = u_lightPosition[i] - p;
    float dist2 = dot(d, d);
    if (dist2 <= 0.0) { l = vec3(0.0, 0.0, 1.0); return vec3(0.0); }
    float dist = sqrt(dist2);
    l = d / dist;
    // KHR_lights_punctual range window: clamp(1 - (d/range)^4, 0, 1) / d^2.
    atten = 1.0 / dist2;
    if (u_lightRange[i] > 0.0) {
      float q = dist / u_lightRange[i];
      atten *= clamp(1.0 - q * q * q * q, 0.0, 1.0);
    }
    if (u_lightType[i] == 2) {
      float cd = dot(u_lightDirection[i], -l);
      float a = clamp(cd * u_lightCone[i].x + u_lightCone[i].y, 0.0, 1.0);
      atten *= a * a;
    }
  }
  return u_lightColor[i] * atten;
}
vec3 hdSafeNormalize(vec3 v, vec3 fallback) {
  float len2 = dot(v, v);
  return len2 > 0.0 ? v * inversesqrt(len2) : fallback;
}
// What the surface sends toward v for unit radiance arriving from l: BRDF * N.L, with the
// clearcoat layer mixed over the base by its Fresnel (`coat`). Shared by the punctual lights,
// and by the reference mode for every sampled direction.
// The iridescence arguments of hdBrdf: strength (0 where the program has no film), film IOR,
// thickness in nm.
vec3 hdIridescence(SurfaceInputs s) {
#ifdef HD_IRIDESCENCE
  return vec3(clamp(s.iridescence, 0.0, 1.0), s.iridescenceIor, max(s.iridescenceThickness, 0.0));
#else
  return vec3(0.0);
#endif
}
)GLSL";

// The shading frame, the layers and the surface's response to one direction; the environment
// lights' response.
const char* const kFrameGlsl = R"GLSL(
// The share of an extended light's specular that the lights carry where a lobe of this
// roughness reads the prefiltered maps (hdEnvironment): hdEnvPrefilteredWeight (the rest is
// the mirror image, which holds the light whole) times the share the maps leave out, the
// levels' (or layers') shares interpolated as the lookup interpolates them.
float hdEnvPrefilteredExtendedWeight(float roughness) {
  float at, share;
  if (hdEnvMapsAt(roughness, at)) {
    float start = sqrt(u_envGlossyAlpha[u_envGlossyLevels - 1]);
    float l0 = min(floor(at), float(u_envRoughLayers - 2));
    float step = (1.0 - start) / float(u_envRoughLayers - 1);
    float r0 = start + l0 * step, r1 = r0 + step;
    share = mix(hdEnvExtendedLightShare(r0 * r0), hdEnvExtendedLightShare(r1 * r1), at - l0);
  } else {
    int i0 = int(floor(at)), i1 = min(i0 + 1, u_envGlossyLevels - 1);
    share = mix(hdEnvExtendedLightShare(u_envGlossyAlpha[i0]), hdEnvExtendedLightShare(u_envGlossyAlpha[i1]), at - float(i0));
  }
  return hdEnvPrefilteredWeight(roughness) * share;
}
struct ShadeFrame {
  vec3 n, v, nc; float NdotV, NcdotV, roughness, metallic, coatRough, coat;
  float clearcoat;             // KHR_materials_clearcoat's factor (coat: it times the coat's Fresnel at N_c.V)
  float sheenRough, sheenMax;  // sheen roughness and max(sheen color); sheenMax 0: no sheen
  vec2 sheenE;                 // hdSheenTable at N.V
  float aniso;                 // KHR_materials_anisotropy strength (0: isotropic)
  vec3 ta, ba;                 // its frame: ta along the direction (orthogonal to n), ba = n x ta
  float alphaT;                // alpha along ta (the base alpha along ba)
  vec3 p;                      // the shaded point (camera-relative world)
  float transmission;          // KHR_materials_transmission (0: none)
  float transRough;            // the transmitted lobe's roughness
  vec3 volumeRay;              // KHR_materials_volume: the path through the medium (0: thin-walled)
  vec3 attenuation;            // Beer-Lambert along it
  float transLightWeight;      // how much of the transmitted lobe the samples or maps carry rather than the mirror image
  float transExtendedWeight;   // the share of an extended light's transmitted lobe the lights carry
  bool transDelta;             // reference mode: the smooth transmitted lobe is taken as a delta, not sampled
  bool specDelta;              // reference mode: the mirror's specular lobe likewise
  float lightCore, coatLightCore;  // a compact environment light's core weight in hdSpreadD (base lobe, coat; -1: widened)
};
ShadeFrame hdShadeFrame(SurfaceInputs s, vec3 p) {
  ShadeFrame f;
  f.n = s.normal;
  f.v = hdSafeNormalize(-p, vec3(0.0, 0.0, 1.0));
  // N.V < 0 arises only from interpolated or mapped normals; clamped to 0 (Khronos renderer).
  f.NdotV = clamp(dot(f.n, f.v), 0.0, 1.0);
  f.roughness = clamp(s.roughness, 0.0, 1.0);
  f.metallic = clamp(s.metallic, 0.0, 1.0);
  f.nc = s.clearcoatNormal;
  f.coatRough = clamp(s.clearcoatRoughness, 0.0, 1.0);
  f.NcdotV = clamp(dot(f.nc, f.v), 0.0, 1.0);
  f.clearcoat = clamp(s.clearcoat, 0.0, 1.0);
  f.coat = f.clearcoat * hdCoatFresnel(f.NcdotV);
  f.sheenRough = clamp(s.sheenRoughness, 0.0, 1.0);
  f.sheenMax = 0.0;
  f.sheenE = vec2(0.0);
#ifdef HD_SHEEN
  f.sheenMax = max(hdMax3(s.sheenColor), 0.0);
  if (f.sheenMax > 0.0) f.sheenE = hdSheenTable(f.NdotV, f.sheenRough);
#endif
  f.aniso = 0.0;
  f.ta = vec3(1.0, 0.0, 0.0); f.ba = vec3(0.0, 1.0, 0.0);
  f.alphaT = f.roughness * f.roughness;
#ifdef HD_ANISOTROPY
  vec3 ta = s.anisotropyDirection - f.n * dot(f.n, s.anisotropyDirection);
  if (s.anisotropy > 0.0 && dot(ta, ta) > 1e-12) {
    f.aniso = clamp(s.anisotropy, 0.0, 1.0);
    f.ta = normalize(ta);
    f.ba = cross(f.n, f.ta);
    f.alphaT = hdAnisotropicAlpha(f.roughness * f.roughness, f.aniso);
  }
#endif
  f.p = p;
  f.transmission = 0.0;
  f.transRough = f.roughness;
  f.volumeRay = vec3(0.0);
  f.attenuation = vec3(1.0);
#ifdef HD_TRANSMISSION
  f.transmission = clamp(s.transmission, 0.0, 1.0);
  if (f.transmission > 0.0 && s.thickness > 0.0) {
    f.transRough = hdVolumeRoughness(f.roughness, s.ior);
    f.volumeRay = hdVolumeRay(f.n, f.v, s.thickness, s.ior);
    f.attenuation = hdBeerLambert(length(f.volumeRay), s.attenuationColor, s.attenuationDistance);
  }
#endif
  f.transLightWeight = hdEnvPrefilteredWeight(f.transRough);
  f.transExtendedWeight = hdEnvPrefilteredExtendedWeight(f.transRough);
  f.transDelta = false;
  f.specDelta = false;
  f.lightCore = -1.0;
  f.coatLightCore = -1.0;
  return f;
}
// `minRoughness` keeps mirror lobes finite where the integrand is sampled (reference mode);
// `spread` widens every lobe for a light of that angular spread (alpha' = sqrt(alpha^2 +
// spread^2), environment lights).
float hdSpreadRoughness(float roughness, float minRoughness, float spread) {
  float a = roughness * roughness;
  return max(spread > 0.0 ? sqrt(sqrt(a * a + spread * spread)) : roughness, minRoughness);
}
// The GGX D of a lobe of alpha `alpha` for a light of angular spread `spread` (GGX alpha:
// half the light's RMS angle), as a function of N.H. The lobe convolved with the light is
// taken, in the slope domain (u = tan^2 of the half vector's angle), as the density
//   q(u) = (alpha^2 u + A C) / (pi (u + A)^3),  A = w (1 + sqrt(1 - alpha^2 / w)), C = A^2 / w,
// w = alpha^2 + 2 spread^2 (a uniform disc of the light's RMS radius, convolved with GGX,
// peaks at 1 / (pi w)). It integrates to 1 (the light's energy kept), peaks at 1 / (pi w)
// and falls off as alpha^2 / (pi u^2), the lobe's own tail: far from its glint a light is
// seen through the lobe, not through the lobe widened by it (the widened lobe, GGX of alpha
// sqrt(w), spreads (w - alpha^2) / w of a sun over the rest of a glossy surface). With no
// spread it is GGX (A = C = alpha^2). Of its two terms the first is the tail (of mass
// hdSpreadTail) and the second the core; `core` weights the core only (a compact light whose
// core the mirror image carries in part still gives its whole tail).
// A negative `core` is the lobe widened: GGX of alpha sqrt(alpha^2 + spread^2) (the extended
// lights and their parts: a panel is no disc, and what they leave to the lobes' other terms
// is measured with that form). A lobe much wider than the light (alpha^2 over 50 spread^2)
// takes GGX of alpha sqrt(w): its tail is then within 4 % of the lobe's own, and it costs
// what the widened lobe costs.
float hdSpreadD(float NdotH, float alpha, float spread, float core) {
  float x = clamp(NdotH, 0.0, 1.0);
  float a2 = alpha * alpha, s2 = spread * spread;
  if (core < 0.0) return hdBrdfD(x, sqrt(a2 + s2));
  float w = a2 + 2.0 * s2;
  if (a2 > 50.0 * s2) return core * hdBrdfD(x, sqrt(w));
  float A = w * (1.0 + sqrt(max(1.0 - a2 / w, 0.0))), C = A * A / w;
  float u1 = (1.0 - x) * (1.0 + x), x2 = x * x;
  float f = u1 + A * x2;
  return f > 0.0 ? (a2 * u1 + core * A * C * x2) / (HD_PI * f * f * f) : 0.0;
}
// hdSpreadD for a compact light seen from v (world) about n, the light a uniform disc of its
// RMS radius (2 spread, in the light's own directions) about its centroid l: the lobe's D is
// averaged over seven points of the disc (h its centre's half vector; its centre and a hexagon at sqrt(7/12) of its radius,
// which keeps the disc's second moment), each at its own half vector. A disc's image in the
// half-vector domain is halved along the plane of incidence and, across it, halved and divided
// by V.H, so near grazing it is an ellipse that hdSpreadD's radially even form cannot be: a disc of
// royal_esplanade's lights (spread 0.003-0.004) seen by a lobe of alpha 0.01 at N.V 0.37 read
// 1.6 times its exact value at its centre and half of it 0.01 rad across (docs/rendering.md#exact-integral).
// `core` weights what the points add to hdSpreadD's tail, as it weights hdSpreadD's core.
float hdSpreadDDisc(vec3 n, vec3 v, vec3 l, vec3 h, float alpha, float spread, float core) {
  float a2 = alpha * alpha, s2 = spread * spread;
  // Seven points resolve a disc up to about as wide as the lobe: a wider one (warehouse's
  // lamps, spread up to 0.012) would be seven glints; hdSpreadD from spread alpha on, the
  // points up to 0.7 alpha, linear between.
  float points = alpha > 0.0 ? clamp((alpha - spread) / (0.3 * alpha), 0.0, 1.0) : 0.0;
  float x = dot(n, h);
  float plain = hdSpreadD(x, alpha, spread, core);
  if (a2 > 50.0 * s2 || spread <= 0.0 || points <= 0.0) return plain;
  // Far from the glint (the light over three times its radius and the lobe's reach from the
  // mirror direction) the disc is seen through the lobe's tail, which hdSpreadD's form keeps.
  float radius = 2.0 * sqrt(2.0) * spread, reach = 3.0 * (radius + 2.0 * alpha);
  if (1.0 - dot(l, reflect(-v, n)) > 0.5 * reach * reach) return plain;
  vec3 e1 = normalize(cross(l, abs(l.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
  vec3 e2 = cross(l, e1);
  float r = radius * sqrt(7.0 / 12.0);
  float d = hdBrdfD(x, alpha);
  for (int k = 0; k < 6; ++k) {
    float phi = float(k) * (HD_PI / 3.0);
    vec3 lk = normalize(l + r * (cos(phi) * e1 + sin(phi) * e2));
    d += hdBrdfD(dot(n, hdSafeNormalize(lk + v, n)), alpha);
  }
  d /= 7.0;
  float tail = hdSpreadD(x, alpha, spread, 0.0);
  return mix(plain, tail + core * max(d - tail, 0.0), points);
}
// KHR_materials_sheen over the base, for unit radiance from l: the base layer's albedo
// scaling min(1 - m E(N.V), 1 - m E(N.L)) (m = max sheen color) and the sheen lobe D V N.L.
float hdSheenBaseScaling(ShadeFrame f, float NdotL) {
#ifdef HD_SHEEN
  if (f.sheenMax > 0.0) {
    float el = NdotL > 0.0 ? hdSheenTable(NdotL, f.sheenRough).r : 0.0;
    return max(0.0, min(1.0 - f.sheenMax * f.sheenE.r, 1.0 - f.sheenMax * el));
  }
#endif
  return 1.0;
}
vec3 hdSheenLobe(SurfaceInputs s, ShadeFrame f, vec3 l, vec3 h, float NdotL) {
#ifdef HD_SHEEN
  if (f.sheenMax > 0.0 && NdotL > 0.0) {
    float a = hdSheenAlpha(f.sheenRough);
    return s.sheenColor * (min(hdSheenD(dot(f.n, h), a) * hdSheenV(NdotL, f.NdotV, a), HD_BIG) * NdotL);
  }
#endif
  return vec3(0.0);
}
// 1 - w max Fd(V.H): what the dielectric's base (diffuse, transmitted) keeps of the light.
float hdDielectricBaseWeight(SurfaceInputs s, float VdotH) {
  float x = clamp(VdotH, 0.0, 1.0);
  float s5 = x * (5.0 - x * (10.0 - x * (10.0 - x * (5.0 - x))));
  float r = (s.ior - 1.0) / (s.ior + 1.0);
  vec3 f0 = min(vec3(r * r) * s.specularColor, vec3(1.0));
  vec3 oneMinusFr = (1.0 - f0) * s5;
  float dw = (1.0 - s.specular) + s.specular * min(oneMinusFr.x, min(oneMinusFr.y, oneMinusFr.z));
#ifdef HD_IRIDESCENCE
  vec3 irid = hdIridescence(s);
  if (irid.x > 0.0) dw = 1.0 - hdMax3(hdDielectricFresnel(x, f0, s.specular, irid));
#endif
  return dw;
}
// KHR_materials_transmission for unit radiance arriving from l below the surface (N.L < 0):
// the specular BTDF, the GGX lobe of the light mirrored through the surface (microfacet normal
// h = normalize(mirror(l) + v)), tinted by the base color, weighted by the dielectric's
// 1 - w max Fr(V.H) and the transmission, times |N.L| and the volume's attenuation.
vec3 hdTransmissionLobe(SurfaceInputs s, ShadeFrame f, vec3 l, float minRoughness, float spread) {
  float NdotL = dot(f.n, l);
  if (f.transmission <= 0.0 || NdotL >= 0.0 || f.transDelta) return vec3(0.0);
  vec3 lm = l - 2.0 * NdotL * f.n;
  vec3 h = hdSafeNormalize(lm + f.v, f.n);
  float VdotH = dot(f.v, h);
  if (VdotH <= 0.0) return vec3(0.0);
  float r = hdSpreadRoughness(f.transRough, minRoughness, spread);
  return hdBtdf(-NdotL, f.NdotV, dot(f.n, h), VdotH, s.baseColor, f.metallic, r, s.ior, s.specular, s.specularColor, hdIridescence(s),
                f.transmission) * (-NdotL) * f.attenuation;
}
// The clear coat's specular lobe times N.L for direction l (h = normalize(l + v)).
float hdCoatLayer(ShadeFrame f, vec3 l, vec3 h, float minRoughness, float spread) {
  float NcdotL = dot(f.nc, l);
  if (NcdotL <= 0.0) return 0.0;
  float a = max(f.coatRough * f.coatRough, minRoughness * minRoughness);
  if (spread <= 0.0) return min(hdBrdfD(dot(f.nc, h), a) * hdBrdfV(NcdotL, f.NcdotV, a), HD_BIG) * NcdotL;
  return min((f.coatLightCore >= 0.0 ? hdSpreadDDisc(f.nc, f.v, l, h, a, spread, f.coatLightCore) : hdSpreadD(dot(f.nc, h), a, spread, f.coatLightCore)) * hdBrdfV(NcdotL, f.NcdotV, sqrt(a * a + spread * spread)), HD_BIG) * NcdotL;
}
// The clear coat's mix weight for the light from l of half vector h: clearcoat Fc(V.H), the
// extension's layering (the coated material is mix(material, coat, clearcoat Fc(V.H)) per
// direction). Light from below the surface (transmitted) leaves through the coat toward v:
// Fc(N_c.V), f.coat (l + v is near 0 about -v, no half vector); so do the emission and the
// Khronos-compatible mode.
float hdCoatMix(ShadeFrame f, vec3 l, vec3 h) { return dot(f.n, l) > 0.0 ? f.clearcoat * hdCoatFresnel(dot(f.v, h)) : f.coat; }
// Everything of hdSurfaceResponse but the clear coat over it (h = normalize(l + v)).
vec3 hdBaseResponse(SurfaceInputs s, ShadeFrame f, vec3 l, vec3 h, float minRoughness, float spread) {
  float NdotL = dot(f.n, l);
  vec3 c = vec3(0.0);
  if (NdotL > 0.0) {
    // chi+(H.V) (Appendix B): microfacets facing away from the view reflect nothing; the
    // reference's visible-normal sampling never draws them either.
    float VdotH = dot(f.v, h);
#ifdef HD_ANISOTROPY
    if (f.aniso > 0.0) {
      float r = hdSpreadRoughness(f.roughness, minRoughness, spread);
      float rt = hdSpreadRoughness(sqrt(f.alphaT), minRoughness, spread);
      float at = rt * rt, ab = r * r;
      float spec = VdotH > 0.0 ? min(hdBrdfDAnisotropic(dot(f.n, h), dot(f.ta, h), dot(f.ba, h), at, ab) *
                                     hdBrdfVAnisotropic(NdotL, f.NdotV, dot(f.ta, f.v), dot(f.ba, f.v), dot(f.ta, l), dot(f.ba, l), at, ab), HD_BIG)
                               : 0.0;
      c = hdBrdfLobes(spec, VdotH, s.baseColor, f.metallic, s.ior, s.specular, s.specularColor, hdIridescence(s)) * NdotL;
    } else
#endif
    if (f.specDelta) c = hdBrdfLobes(0.0, VdotH, s.baseColor, f.metallic, s.ior, s.specular, s.specularColor, hdIridescence(s)) * NdotL;
    else if (spread > 0.0) {
      float a = max(f.roughness * f.roughness, minRoughness * minRoughness);
      float spec = VdotH > 0.0 ? min((f.lightCore >= 0.0 ? hdSpreadDDisc(f.n, f.v, l, h, a, spread, f.lightCore) : hdSpreadD(dot(f.n, h), a, spread, f.lightCore)) * hdBrdfV(NdotL, f.NdotV, sqrt(a * a + spread * spread)), HD_BIG)
                               : 0.0;
      c = hdBrdfLobes(spec, VdotH, s.baseColor, f.metallic, s.ior, s.specular, s.specularColor, hdIridescence(s)) * NdotL;
    } else
    c = hdBrdf(NdotL, f.NdotV, VdotH > 0.0 ? dot(f.n, h) : 0.0, VdotH, s.baseColor, f.metallic, hdSpreadRoughness(f.roughness, minRoughness, spread),
               s.ior, s.specular, s.specularColor, hdIridescence(s)) * NdotL;
    // Transmission takes its share of the dielectric's diffuse lobe (the base is
    // mix(diffuse, specular BTDF, transmission)).
    if (f.transmission > 0.0) {
      c -= (f.transmission * (1.0 - f.metallic) * hdDielectricBaseWeight(s, VdotH) * NdotL / HD_PI) * s.baseColor;
    }
  } else if (f.transmission > 0.0) {
    c = hdTransmissionLobe(s, f, l, minRoughness, spread);
  }
  if (f.sheenMax > 0.0) c = c * hdSheenBaseScaling(f, NdotL) + hdSheenLobe(s, f, l, h, NdotL);
  return c;
}
vec3 hdSurfaceResponse(SurfaceInputs s, ShadeFrame f, vec3 l, float minRoughness, float spread) {
  vec3 h = hdSafeNormalize(l + f.v, f.n);
  vec3 c = hdBaseResponse(s, f, l, h, minRoughness, spread);
  if (f.coat > 0.0) c = mix(c, vec3(hdCoatLayer(f, l, h, minRoughness, spread)), hdCoatMix(f, l, h));
  return c;
}

// An environment light's response with the base's specular part weighted by `specularWeight`,
// the clear coat's by `coatWeight` and the transmitted lobe by `transWeight`, each the share
// of the light that the lobe's environment term leaves to the lights, and the diffuse part
// (the dielectric's (1 - w max Fr(V.H)) base / pi under the coat, whole in no image) by
// `diffuseWeight` (an extended light's: 0 whole, 1 in parts).
vec3 hdEnvLightResponse(SurfaceInputs s, ShadeFrame f, vec3 l, float spread, float specularWeight, float coatWeight, float transWeight,
                        float diffuseWeight) {
  vec3 h = hdSafeNormalize(l + f.v, f.n);
  // The coat's lobe (evaluated once), weighted apart: its environment term reads the maps at
  // its own roughness.
  float coatLayer = f.coat > 0.0 ? hdCoatLayer(f, l, h, 0.0, spread) : 0.0;
  float coatMix = f.coat > 0.0 ? hdCoatMix(f, l, h) : 0.0;
  vec3 base = hdBaseResponse(s, f, l, h, 0.0, spread);
  vec3 full = f.coat > 0.0 ? mix(base, vec3(coatLayer), coatMix) : base;
  float NdotL = dot(f.n, l);
  // Below the surface only the transmitted lobe answers: weighted as the maps carry it.
  if (NdotL <= 0.0) return full * (f.transmission > 0.0 ? transWeight : specularWeight);
  vec3 coatLobe = vec3(coatMix * coatLayer);
  if (specularWeight >= 1.0 && diffuseWeight >= 1.0) return full + coatLobe * (coatWeight - 1.0);
  float dw = hdDielectricBaseWeight(s, dot(f.v, h)) * (1.0 - f.transmission);
  vec3 diffuse = (1.0 - f.metallic) * dw * s.baseColor / HD_PI * NdotL * (1.0 - coatMix);
  // The sheen lobe is whole too: the samples that carry it read the maps less the lights.
  vec3 whole = diffuse;
  if (f.sheenMax > 0.0) whole = diffuse * hdSheenBaseScaling(f, NdotL) + hdSheenLobe(s, f, l, h, NdotL) * (1.0 - coatMix);
  return whole * diffuseWeight + (full - coatLobe - whole) * specularWeight + coatLobe * coatWeight;
}

)GLSL";

}  // namespace

const char* LightingGlsl() {
  static const std::string kAll =
      std::string(kBrdfGlsl) + EnvironmentSamplingGlsl() + TransmissionGlsl() + kFrameGlsl + ReferenceModeGlsl() + VolumeTraceGlsl() + ShadeGlsl();
  return kAll.c_str();
}

}  // namespace hdgltf::gl

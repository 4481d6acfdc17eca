#include "shaderGen.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "hdgltf/schema/tokens.h"

namespace hdgltf::gl {
namespace {

const char* GlslType(NodeValueType t) {
  switch (t) {
    case NodeValueType::Boolean: return "bool";
    case NodeValueType::Integer: return "int";
    case NodeValueType::Float: return "float";
    case NodeValueType::Vector2: return "vec2";
    case NodeValueType::Vector3:
    case NodeValueType::Color3: return "vec3";
    case NodeValueType::Vector4:
    case NodeValueType::Color4: return "vec4";
    case NodeValueType::Matrix33: return "mat3";
    default: return nullptr;
  }
}

std::uint64_t Fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string AsString(const Value& v) {
  if (auto* s = ValueGet<std::string>(v)) return *s;
  if (auto* t = ValueGet<Token>(v)) return t->GetString();
  if (auto* p = ValueGet<PrimPath>(v)) return p->GetString();
  return {};
}

int AsInt(const Value& v, int fallback) {
  if (auto* i = ValueGet<int>(v)) return *i;
  if (auto* f = ValueGet<float>(v)) return int(*f);
  if (auto* b = ValueGet<bool>(v)) return *b ? 1 : 0;
  return fallback;
}

SamplerState::Wrap ParseWrap(const std::string& s) {
  if (s == "clamp") return SamplerState::Wrap::Clamp;
  if (s == "mirror") return SamplerState::Wrap::Mirror;
  if (s == "constant") return SamplerState::Wrap::Constant;
  return SamplerState::Wrap::Periodic;
}

// The glTF 2.0 BRDF (Appendix B, with KHR_materials_ior/specular/clearcoat) and lighting,
// shared by every program. hdBrdf* mirror render/gl/brdfReference.h (C++, double) line by
// line; the numerical guards are listed in docs/materials.md.
const char* kLightingGlsl = R"GLSL(
const float HD_PI = 3.14159265358979;
const float HD_BIG = 1e30;  // specular values above this are clamped (float range guard)
struct SurfaceInputs {
  vec3 baseColor; float alpha; float metallic; float roughness; vec3 normal;
  float occlusion; vec3 emissive; float alphaCutoff; float ior;
  float specular; vec3 specularColor;
  float clearcoat; float clearcoatRoughness; vec3 clearcoatNormal;
  bool unlit; bool customColor; vec3 color;
};
SurfaceInputs hdDefaultSurface(vec3 ng) {
  SurfaceInputs s;
  s.baseColor = vec3(1.0); s.alpha = 1.0; s.metallic = 1.0; s.roughness = 1.0; s.normal = ng;
  s.occlusion = 1.0; s.emissive = vec3(0.0); s.alphaCutoff = 0.5; s.ior = 1.5;
  s.specular = 1.0; s.specularColor = vec3(1.0);
  s.clearcoat = 0.0; s.clearcoatRoughness = 0.0; s.clearcoatNormal = ng;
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
uniform sampler2D u_envEquirect;     // the source image (background, mirrors, reference mode)
uniform int u_envGlossyLevels;
uniform float u_envGlossyAlpha[8];
uniform int u_envRoughLayers;
uniform float u_envIntensity;
uniform mat3 u_envRotation;
// How much of a lobe of this roughness comes from the prefiltered maps (which hold the
// environment less its lights) rather than from the image itself (a mirror): linear in alpha
// up to the first glossy level. The environment lights' specular part is weighted the same.
float hdEnvPrefilteredWeight(float roughness) {
  return clamp(roughness * roughness / u_envGlossyAlpha[0], 0.0, 1.0);
}
vec2 hdEquirectUv(vec3 e) {
  return vec2(0.5 + atan(e.z, e.x) / (2.0 * HD_PI), acos(clamp(e.y, -1.0, 1.0)) / HD_PI);
}
vec3 hdEnvironment(vec3 dir, float roughness) {
  vec3 e = u_envRotation * dir;
  float a = roughness * roughness;
  float last = u_envGlossyAlpha[u_envGlossyLevels - 1];
  vec3 prefiltered;
  if (a >= last) {
    // Rough layers, linear in roughness.
    float start = sqrt(last);
    float fl = clamp((roughness - start) / max(1.0 - start, 1e-6), 0.0, 1.0) * float(u_envRoughLayers - 1);
    float l0 = min(floor(fl), float(u_envRoughLayers - 2));
    prefiltered = mix(textureLod(u_envRough, vec4(e, l0), 0.0).rgb, textureLod(u_envRough, vec4(e, l0 + 1.0), 0.0).rgb, fl - l0);
  } else {
    // Glossy chain, linear in alpha between its levels.
    float lod = 0.0;
    for (int i = 0; i + 1 < u_envGlossyLevels; ++i) {
      if (a > u_envGlossyAlpha[i]) lod = float(i) + clamp((a - u_envGlossyAlpha[i]) / (u_envGlossyAlpha[i + 1] - u_envGlossyAlpha[i]), 0.0, 1.0);
    }
    prefiltered = textureLod(u_envSpecular, e, lod).rgb;
  }
  float t = hdEnvPrefilteredWeight(roughness);
  vec3 mirror = t < 1.0 ? textureLod(u_envEquirect, hdEquirectUv(e), 0.0).rgb : vec3(0.0);
  return u_envIntensity * mix(mirror, prefiltered, t);
}
// The environment's brightest regions (a sun), taken out of the maps above and shaded per
// pixel with the exact BRDF, each lobe widened by the region's angular spread.
const int HD_MAX_ENV_LIGHTS = 16;
uniform int u_envLightCount;
uniform vec3 u_envLightDir[HD_MAX_ENV_LIGHTS];     // world, unit
uniform vec3 u_envLightEnergy[HD_MAX_ENV_LIGHTS];  // radiance x solid angle, intensity applied
uniform float u_envLightSpread[HD_MAX_ENV_LIGHTS]; // GGX alpha its angular spread adds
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
// The material BRDF f (without N.L): mix(dielectric, metal, metallic) with Schlick Fresnel on
// V.H; KHR_materials_ior sets the dielectric F0, KHR_materials_specular scales it (weight w,
// color): dielectric = (1 - w max(Fr)) diffuse + w Fr specular.
vec3 hdBrdf(float NdotL, float NdotV, float NdotH, float VdotH, vec3 baseColor, float metallic,
            float roughness, float ior, float specularWeight, vec3 specularColor) {
  float alpha = roughness * roughness;
  float spec = min(hdBrdfD(NdotH, alpha) * hdBrdfV(NdotL, NdotV, alpha), HD_BIG);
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
  return mix(dielectric, metal, metallic);
}
// KHR_materials_clearcoat layer: Fresnel on N_c.V with F0 = 0.04 (ior 1.5).
float hdCoatFresnel(float NcdotV) { return 0.04 + 0.96 * hdPow5(1.0 - clamp(NcdotV, 0.0, 1.0)); }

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
struct ShadeFrame {
  vec3 n, v, nc; float NdotV, NcdotV, roughness, metallic, coatRough, coat;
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
  f.coat = clamp(s.clearcoat, 0.0, 1.0) * hdCoatFresnel(f.NcdotV);
  return f;
}
// `minRoughness` keeps mirror lobes finite where the integrand is sampled (reference mode);
// `spread` widens every lobe for a light of that angular spread (alpha' = sqrt(alpha^2 +
// spread^2), environment lights).
float hdSpreadRoughness(float roughness, float minRoughness, float spread) {
  float a = roughness * roughness;
  return max(spread > 0.0 ? sqrt(sqrt(a * a + spread * spread)) : roughness, minRoughness);
}
vec3 hdSurfaceResponse(SurfaceInputs s, ShadeFrame f, vec3 l, float minRoughness, float spread) {
  float NdotL = dot(f.n, l);
  vec3 h = hdSafeNormalize(l + f.v, f.n);
  vec3 c = vec3(0.0);
  if (NdotL > 0.0) {
    // chi+(H.V) (Appendix B): microfacets facing away from the view reflect nothing; the
    // reference's visible-normal sampling never draws them either.
    float VdotH = dot(f.v, h);
    c = hdBrdf(NdotL, f.NdotV, VdotH > 0.0 ? dot(f.n, h) : 0.0, VdotH, s.baseColor, f.metallic, hdSpreadRoughness(f.roughness, minRoughness, spread),
               s.ior, s.specular, s.specularColor) * NdotL;
  }
  if (f.coat > 0.0) {
    float NcdotL = dot(f.nc, l);
    float cr = hdSpreadRoughness(f.coatRough, minRoughness, spread);
    float a = cr * cr;
    float layer = NcdotL > 0.0 ? min(hdBrdfD(dot(f.nc, h), a) * hdBrdfV(NcdotL, f.NcdotV, a), HD_BIG) * NcdotL : 0.0;
    c = mix(c, vec3(layer), f.coat);
  }
  return c;
}

// An environment light's response with its specular part weighted by `specularWeight` (the
// diffuse part, the dielectric's (1 - w max Fr(V.H)) base / pi under the coat, always whole).
vec3 hdEnvLightResponse(SurfaceInputs s, ShadeFrame f, vec3 l, float spread, float specularWeight) {
  vec3 full = hdSurfaceResponse(s, f, l, 0.0, spread);
  if (specularWeight >= 1.0) return full;
  float NdotL = dot(f.n, l);
  if (NdotL <= 0.0) return full * specularWeight;
  vec3 h = hdSafeNormalize(l + f.v, f.n);
  float x = clamp(dot(f.v, h), 0.0, 1.0);
  float s5 = x * (5.0 - x * (10.0 - x * (10.0 - x * (5.0 - x))));
  float r = (s.ior - 1.0) / (s.ior + 1.0);
  vec3 oneMinusFr = (1.0 - min(vec3(r * r) * s.specularColor, vec3(1.0))) * s5;
  float dw = (1.0 - s.specular) + s.specular * min(oneMinusFr.x, min(oneMinusFr.y, oneMinusFr.z));
  vec3 diffuse = (1.0 - f.metallic) * dw * s.baseColor / HD_PI * NdotL * (1.0 - f.coat);
  return diffuse + (full - diffuse) * specularWeight;
}

#ifdef HD_REFERENCE
// Reference mode: the environment term integrated by Monte Carlo, with no prefiltering and no
// table. Each sample pairs one direction drawn from the environment's luminance and one from
// the BRDF (cosine diffuse, GGX visible normals for the specular and clearcoat lobes),
// combined with the balance heuristic.
uniform sampler2D u_envMarginal;     // row CDF (H x 1)
uniform sampler2D u_envConditional;  // per-row CDFs (W x H)
uniform sampler2D u_envDensity;      // texel weights (3x3 max of the luminance)
uniform float u_envPdfScale;         // 0: black environment, no environment sampling
uniform int u_refSamples;
uniform int u_refFrame;
const float HD_REF_MIN_ROUGHNESS = 0.03;
uint hdHashU(uint x) {
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}
float hdRand(inout uint state) {
  state = hdHashU(state + 0x9e3779b9u);
  return float(state >> 8) * (1.0 / 16777216.0);
}
int hdCdfSearch(sampler2D cdf, int row, int n, float u) {
  int lo = 0, hi = n - 1;
  while (lo < hi) {
    int mid = (lo + hi) / 2;
    if (texelFetch(cdf, ivec2(mid, row), 0).r > u) hi = mid; else lo = mid + 1;
  }
  return lo;
}
vec3 hdEquirectDir(vec2 uv) {
  float phi = (uv.x - 0.5) * 2.0 * HD_PI, theta = uv.y * HD_PI;
  return vec3(sin(theta) * cos(phi), cos(theta), sin(theta) * sin(phi));
}
// Environment density (solid angle) of world direction l.
float hdEnvPdf(vec3 l) {
  if (u_envPdfScale <= 0.0) return 0.0;
  ivec2 size = textureSize(u_envEquirect, 0);
  vec3 e = u_envRotation * l;
  vec2 uv = hdEquirectUv(e);
  ivec2 t = ivec2(uv * vec2(size));
  t.x = (t.x % size.x + size.x) % size.x;
  t.y = clamp(t.y, 0, size.y - 1);
  float sinRow = sin(HD_PI * (float(t.y) + 0.5) / float(size.y));
  float sinT = sqrt(max(1.0 - e.y * e.y, 1e-12));
  return texelFetch(u_envDensity, t, 0).r * sinRow / sinT * u_envPdfScale;
}
// Bilinear, as the fast path reads its cubemaps; the density's 3x3 maximum covers it.
vec3 hdEnvRadiance(vec3 l) { return u_envIntensity * textureLod(u_envEquirect, hdEquirectUv(u_envRotation * l), 0.0).rgb; }
// GGX visible-normal sampling (Heitz 2018): the sampled direction's weight f cos / pdf stays
// bounded at grazing views, where sampling D alone has unbounded variance.
vec3 hdSampleVndf(vec3 n, vec3 v, float alpha, vec2 xi) {
  vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 t = normalize(cross(up, n)), b = cross(n, t);
  vec3 ve = vec3(dot(v, t), dot(v, b), max(dot(v, n), 1e-4));
  vec3 vh = normalize(vec3(alpha * ve.x, alpha * ve.y, ve.z));
  float lensq = vh.x * vh.x + vh.y * vh.y;
  vec3 t1 = lensq > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(lensq) : vec3(1.0, 0.0, 0.0);
  vec3 t2 = cross(vh, t1);
  float r = sqrt(xi.x), phi = 2.0 * HD_PI * xi.y;
  float p1 = r * cos(phi), p2 = r * sin(phi);
  float sh = 0.5 * (1.0 + vh.z);
  p2 = (1.0 - sh) * sqrt(max(0.0, 1.0 - p1 * p1)) + sh * p2;
  vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  vec3 he = normalize(vec3(alpha * nh.x, alpha * nh.y, max(nh.z, 0.0)));
  vec3 h = t * he.x + b * he.y + n * he.z;
  return reflect(-v, h);
}
// Its density of l: G1(v) D(h) / (4 N.V) = D(h) / (2 (N.V + sqrt(a^2 + (1 - a^2) N.V^2))).
float hdVndfPdf(vec3 n, vec3 v, vec3 l, float alpha) {
  vec3 h = hdSafeNormalize(l + v, n);
  if (dot(v, h) <= 0.0 || dot(n, l) <= 0.0) return 0.0;
  float nv = max(dot(n, v), 1e-4), a2 = alpha * alpha;
  return hdBrdfD(dot(n, h), alpha) / (2.0 * (nv + sqrt(a2 + (1.0 - a2) * nv * nv)));
}

vec3 hdReferenceEnvironment(SurfaceInputs s, ShadeFrame f) {
  // A view below the shading normal's horizon (interpolated or mapped normals) is moved onto
  // it, so sampling, density and BRDF all see one valid view direction.
  float nv = dot(f.n, f.v);
  if (nv < 1e-4) {
    f.v = normalize(f.v + f.n * (1e-4 - nv));
    f.NdotV = clamp(dot(f.n, f.v), 0.0, 1.0);
  }
  float a = max(f.roughness, HD_REF_MIN_ROUGHNESS); a *= a;
  float ac = max(f.coatRough, HD_REF_MIN_ROUGHNESS); ac *= ac;
  // Lobe probabilities: the coat when present, diffuse in proportion to the dielectric part.
  float pCoat = f.coat > 0.0 ? 0.3 : 0.0;
  float pDiffuse = (1.0 - pCoat) * 0.5 * (1.0 - f.metallic);
  float pSpec = 1.0 - pCoat - pDiffuse;
  uint state = hdHashU(uint(gl_FragCoord.x) * 1973u + uint(gl_FragCoord.y) * 9277u + uint(u_refFrame) * 26699u);
  vec3 sum = vec3(0.0);
  for (int i = 0; i < u_refSamples; ++i) {
    for (int strategy = 0; strategy < 2; ++strategy) {
      vec3 l;
      if (strategy == 0) {
        if (u_envPdfScale <= 0.0) continue;
        ivec2 size = textureSize(u_envEquirect, 0);
        int row = hdCdfSearch(u_envMarginal, 0, size.y, hdRand(state));
        int col = hdCdfSearch(u_envConditional, row, size.x, hdRand(state));
        vec2 uv = (vec2(col, row) + vec2(hdRand(state), hdRand(state))) / vec2(size);
        l = transpose(u_envRotation) * hdEquirectDir(uv);
      } else {
        float pick = hdRand(state);
        vec2 xi = vec2(hdRand(state), hdRand(state));
        if (pick < pDiffuse) {
          float cosT = sqrt(1.0 - xi.y), sinT = sqrt(xi.y), phi = 2.0 * HD_PI * xi.x;
          vec3 up = abs(f.n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
          vec3 t = normalize(cross(up, f.n)), b = cross(f.n, t);
          l = t * (sinT * cos(phi)) + b * (sinT * sin(phi)) + f.n * cosT;
        } else if (pick < pDiffuse + pSpec) {
          l = hdSampleVndf(f.n, f.v, a, xi);
        } else {
          l = hdSampleVndf(f.nc, f.v, ac, xi);
        }
      }
      float pdfBrdf = pDiffuse * max(dot(f.n, l), 0.0) / HD_PI + pSpec * hdVndfPdf(f.n, f.v, l, a) +
                      (pCoat > 0.0 ? pCoat * hdVndfPdf(f.nc, f.v, l, ac) : 0.0);
      float pdf = hdEnvPdf(l) + pdfBrdf;
      if (!(pdf > 0.0)) continue;
      vec3 c = hdSurfaceResponse(s, f, l, HD_REF_MIN_ROUGHNESS, 0.0) * hdEnvRadiance(l) / pdf;
      if (all(lessThan(abs(c), vec3(HD_BIG)))) sum += c;
    }
  }
  return sum / float(max(u_refSamples, 1));
}
#endif

// The environment's Fresnel-weighted specular albedo for F0: the split sum F0 A + B (the
// glTF BRDF, single scattering), or, with u_iblMultiScatter, the Khronos Sample Renderer's
// compensated form: a roughness-dependent Fresnel (Fdez-Aguera 2019) plus the energy of
// multiple scattering between microfacets.
uniform int u_iblMultiScatter;
vec3 hdIblFresnel(float NdotV, float roughness, vec3 F0, vec2 ab) {
  if (u_iblMultiScatter == 0) return F0 * ab.x + ab.y;
  vec3 Fr = max(vec3(1.0 - roughness), F0) - F0;
  vec3 kS = F0 + Fr * hdPow5(1.0 - NdotV);
  vec3 FssEss = kS * ab.x + ab.y;
  float Ems = 1.0 - (ab.x + ab.y);
  vec3 Favg = F0 + (1.0 - F0) / 21.0;
  return FssEss + Ems * FssEss * Favg / (1.0 - Favg * Ems);
}

vec3 hdShade(SurfaceInputs s, vec3 p) {
  ShadeFrame f = hdShadeFrame(s, p);
  vec3 color = vec3(0.0);
  for (int i = 0; i < hdLightCount(); ++i) {
    vec3 l;
    vec3 radiance = hdLightAt(i, p, l);
    color += hdSurfaceResponse(s, f, l, 0.0, 0.0) * radiance;
  }
  // Indirect light from the environment; occlusion applies to it only, as the Khronos Sample
  // Renderer does.
#ifdef HD_REFERENCE
  vec3 ambient = hdReferenceEnvironment(s, f);
#else
  // Split sum: prefiltered radiance times the tabulated DFG terms, the same layering.
  vec3 abt = hdEnvBrdf(f.NdotV, f.roughness);
  vec2 ab = abt.xy;
  vec3 prefiltered = hdEnvironment(hdSpecularDirection(f.n, f.v, f.roughness), f.roughness);
  float q = (s.ior - 1.0) / (s.ior + 1.0);
  vec3 f0 = min(vec3(q * q) * s.specularColor, vec3(1.0));
  vec3 specD = hdIblFresnel(f.NdotV, f.roughness, f0, ab);
  // The diffuse lobe keeps 1 - w max Fr(V.H) of each direction's light (Appendix B); over a
  // cosine-weighted hemisphere that is 1 - w (F0 + (1 - F0) T) with F0 the largest channel.
  // The Khronos-compatible mode keeps that renderer's 1 - w max(F0 A + B).
  float f0max = hdMax3(f0);
  float diffuseWeight = u_iblMultiScatter == 0 ? 1.0 - s.specular * (f0max + (1.0 - f0max) * abt.z) : 1.0 - s.specular * hdMax3(specD);
  vec3 dielectric = diffuseWeight * s.baseColor * hdEnvironmentIrradiance(f.n) + s.specular * specD * prefiltered;
  vec3 metal = hdIblFresnel(f.NdotV, f.roughness, s.baseColor, ab) * prefiltered;
  vec3 ambient = mix(dielectric, metal, f.metallic);
  if (f.coat > 0.0) {
    vec2 abc = hdEnvBrdf(f.NcdotV, f.coatRough).xy;
    ambient = mix(ambient, hdEnvironment(hdSpecularDirection(f.nc, f.v, f.coatRough), f.coatRough) * (abc.x + abc.y), f.coat);
  }
  // The lights' specular part counts where the maps, not the image, carry the lobe.
  float lightSpecular = hdEnvPrefilteredWeight(f.roughness);
  for (int i = 0; i < min(u_envLightCount, HD_MAX_ENV_LIGHTS); ++i) {
    ambient += hdEnvLightResponse(s, f, u_envLightDir[i], u_envLightSpread[i], lightSpecular) * u_envLightEnergy[i];
  }
#endif
  color += ambient * s.occlusion;
  return color + s.emissive * (1.0 - f.coat);
}
)GLSL";

// Normal mapping. With TANGENT: the interpolated frame, bitangent = cross(N, T) * w (§3.7.2.1).
// Without it on triangles: a frame from screen-space derivatives of position and UV. Points
// and lines without TANGENT keep the interpolated normal (no surface to derive a frame from).
const char* kNormalMapAttributeGlsl = R"GLSL(
vec3 hdNormalMap(vec3 n, vec2 uv, vec3 tn) {
  vec3 t = v_tangent.xyz - n * dot(n, v_tangent.xyz);
  vec3 b = v_bitangent - n * dot(n, v_bitangent);
  if (dot(t, t) <= 0.0 || dot(b, b) <= 0.0) return n;  // zero-length tangent / w = 0
  if (!gl_FrontFacing) { t = -t; b = -b; }
  return hdSafeNormalize(mat3(normalize(t), normalize(b), n) * tn, n);
}
)GLSL";
const char* kNormalMapDerivativeGlsl = R"GLSL(
vec3 hdNormalMap(vec3 n, vec2 uv, vec3 tn) {
  vec3 dp1 = dFdx(v_position), dp2 = dFdy(v_position);
  vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
  float det = duv1.x * duv2.y - duv2.x * duv1.y;
  if (det == 0.0) return n;  // degenerate UVs: no frame
  vec3 t = (dp1 * duv2.y - dp2 * duv1.y) / det;
  vec3 b = (dp2 * duv1.x - dp1 * duv2.x) / det;
  t = t - n * dot(n, t);
  if (dot(t, t) < 1e-24) return n;
  t = normalize(t);
  // The image's up is -dP/dv (glTF's v points down); mirrored UVs flip the bitangent.
  vec3 bn = cross(n, t) * (dot(cross(n, t), b) > 0.0 ? -1.0 : 1.0);
  return hdSafeNormalize(mat3(t, bn, n) * tn, n);
}
)GLSL";
const char* kNormalMapNoneGlsl = R"GLSL(
vec3 hdNormalMap(vec3 n, vec2 uv, vec3 tn) { return n; }
)GLSL";
// MaterialX place2d in MaterialX's texture space (v up): pivot, scale (divides), rotate
// (degrees, counter-clockwise), offset (subtracted); operationorder 0 = SRT, 1 = TRS.
const char* kPlace2dGlsl = R"GLSL(
vec2 hdPlace2d(vec2 uv, vec2 pivot, vec2 scale, float rotateDeg, vec2 offset, int order) {
  vec2 m = vec2(uv.x, 1.0 - uv.y) - pivot;
  float a = radians(rotateDeg);
  mat2 rot = mat2(cos(a), sin(a), -sin(a), cos(a));
  if (order == 0) m = rot * (m / scale) - offset;
  else m = (rot * (m - offset)) / scale;
  m += pivot;
  return vec2(m.x, 1.0 - m.y);
}
)GLSL";

std::mutex& ModelMutex() {
  static std::mutex m;
  return m;
}
std::map<Token, SurfaceModel>& Models() {
  static std::map<Token, SurfaceModel> models;
  return models;
}
const SurfaceModel* FindModel(const Token& type) {
  std::lock_guard lock(ModelMutex());
  auto it = Models().find(type);
  return it == Models().end() ? nullptr : &it->second;  // entries are never erased
}

class Emitter {
 public:
  Emitter(const MaterialNetwork& net, const NodeRegistry& reg, const std::function<bool(const PrimPath&)>& avail,
          CompiledNetwork& out)
      : _net(net), _reg(reg), _avail(avail), _out(out) {}

  bool Run() {
    const auto& terms = MaterialTerminalTokens();
    auto t = _net.terminals.find(terms.surface);
    if (t == _net.terminals.end()) return Fail("network has no 'surface' terminal");
    const MaterialNode* surface = Node(t->second.upstreamNode);
    if (!surface) return Fail("surface terminal names a missing node");
    if (surface->nodeTypeId != NodeTypeTokens().gltf_pbr && !FindModel(surface->nodeTypeId)) {
      std::string supported;
      for (const Token& m : GetSurfaceModelTypes()) supported += (supported.empty() ? "" : ", ") + m.GetString();
      return Fail("node " + t->second.upstreamNode.GetString() + ": surface type '" + surface->nodeTypeId.GetString() +
                  "' is not executed by the GL backend (supported: " + supported + ")");
    }
    _out.surfaceType = surface->nodeTypeId;
    if (!Visit(t->second.upstreamNode)) return false;
    _out.libraries = (_usesPlace2d ? std::string(kPlace2dGlsl) : std::string()) + _modelGlsl;
    _out.signature = _sig.str();
    _out.structureHash = Fnv1a(_out.signature);
    _out.surfaceCode = _code.str();
    return true;
  }

 private:
  bool Fail(const std::string& msg) {
    _out.errors.push_back(msg);
    return false;
  }
  const MaterialNode* Node(const PrimPath& p) const {
    auto it = _net.nodes.find(p);
    return it == _net.nodes.end() ? nullptr : &it->second;
  }
  const Value* Param(const MaterialNode& n, const Token& input) const {
    auto it = n.parameters.find(input);
    return it == n.parameters.end() ? nullptr : &it->second;
  }
  // Structural parameter value (part of the signature), falling back to the definition's default.
  Value Structural(int k, const MaterialNode& n, const NodeDefinition& def, const Token& input) {
    const Value* v = Param(n, input);
    Value value = v ? *v : Value();
    if (!v) {
      if (const NodeInputDef* in = def.FindInput(input)) value = in->defaultValue;
    }
    std::string text = AsString(value);
    if (text.empty()) text = std::to_string(AsInt(value, 0));
    _sig << " " << k << "." << input.GetString() << "=" << text;
    return value;
  }

  // GLSL expression for an input: upstream variable, or a uniform holding the value.
  // Empty when the input is unconnected and has no value (the node then uses a builtin).
  std::string In(int k, const MaterialNode& n, const NodeDefinition& def, const Token& input) {
    if (auto c = n.inputConnections.find(input); c != n.inputConnections.end() && !c->second.empty()) {
      const MaterialConnection& conn = c->second.front();
      auto idx = _index.find(conn.upstreamNode);
      if (idx == _index.end()) return {};
      _sig << " " << k << "." << input.GetString() << "<-" << idx->second << "." << conn.upstreamOutputName.GetString();
      return "n" + std::to_string(idx->second) + "_" + conn.upstreamOutputName.GetString();
    }
    const NodeInputDef* in = def.FindInput(input);
    if (!in) return {};
    const Value* v = Param(n, input);
    const Value value = v ? *v : in->defaultValue;
    if (ValueIsEmpty(value) || !GlslType(in->type)) return {};
    Value stored = value;
    if (in->type == NodeValueType::Float) {  // ints/doubles are valid float parameters
      if (auto* d = ValueGet<double>(value)) stored = float(*d);
      if (auto* i = ValueGet<int>(value)) stored = float(*i);
    }
    const std::string name = "u" + std::to_string(k) + "_" + input.GetString();
    _sig << " " << k << "." << input.GetString() << "=u";
    _out.uniforms.push_back({name, in->type, stored, _pathOf[k], input});
    _decls << "uniform " << GlslType(in->type) << " " << name << ";\n";
    return name;
  }

  bool Visit(const PrimPath& path) {
    if (_index.count(path)) return true;
    if (_visiting.count(path)) return Fail("node " + path.GetString() + " is part of a cycle");
    const MaterialNode* n = Node(path);
    if (!n) return Fail("connection to missing node " + path.GetString());
    const NodeDefinition* def = _reg.Find(n->nodeTypeId);
    if (!def) return Fail("node " + path.GetString() + ": unknown node type '" + n->nodeTypeId.GetString() + "'");
    _visiting.insert(path);
    for (const auto& [input, conns] : n->inputConnections) {
      for (const auto& c : conns) {
        if (!Visit(c.upstreamNode)) return false;
      }
    }
    _visiting.erase(path);
    const int k = int(_pathOf.size());
    _index[path] = k;
    _pathOf.push_back(path);
    _sig << "|" << k << ":" << n->nodeTypeId.GetString();
    return EmitNode(k, *n, *def);
  }

  // A texture lookup for node k; returns the vec4 expression, or empty if the texture is absent.
  std::string Sample(int k, const MaterialNode& n, const NodeDefinition& def) {
    const auto& in = NodeInputTokens();
    const Value file = Structural(k, n, def, in.file);
    PrimPath tex;
    if (auto* p = ValueGet<PrimPath>(file)) tex = *p;
    else if (auto* s = ValueGet<std::string>(file); s && !s->empty()) {
      if (auto parsed = PrimPath::Parse(*s)) tex = *parsed;
    }
    const bool present = !tex.IsEmpty() && _avail(tex);
    _sig << " " << k << ".present=" << present;
    if (!present) return {};
    const int set = AsInt(Structural(k, n, def, in.uvindex), 0);
    SamplerState sampler;
    sampler.wrapS = ParseWrap(AsString(Structural(k, n, def, in.uaddressmode)));
    sampler.wrapT = ParseWrap(AsString(Structural(k, n, def, in.vaddressmode)));
    sampler.nearest = AsString(Structural(k, n, def, in.filtertype)) == "closest";
    if (def.FindInput(in.minfilter)) sampler.minNearest = AsString(Structural(k, n, def, in.minfilter)) == "closest";
    if (def.FindInput(in.mipfilter)) {
      const std::string mip = AsString(Structural(k, n, def, in.mipfilter));
      sampler.mip = mip == "none" ? SamplerState::Mip::None : mip == "closest" ? SamplerState::Mip::Nearest : SamplerState::Mip::Linear;
    }
    std::string uv = In(k, n, def, in.texcoord);
    int uvSet = -1;
    double uvAreaScale = 1.0, uvMinScale = 1.0;
    if (uv.empty()) {
      uvSet = set;
      if (set < 0 || set > 3) {
        _out.errors.push_back("node " + _pathOf[k].GetString() + ": uvindex " + std::to_string(set) + " is outside 0..3");
        return {};
      }
      uv = "HD_ST" + std::to_string(set);
      _out.texcoordSetsRead |= 1u << set;
    }
    // Texture placement (MaterialX place2d; KHR_texture_transform maps onto it): emitted only
    // when the node sets or connects a placement input, so plain textures pay nothing.
    bool placed = false;
    for (const Token& t : {in.scale, in.rotate, in.offset, in.pivot}) {
      if (n.parameters.count(t) || n.inputConnections.count(t)) placed = true;
    }
    _sig << " " << k << ".placed=" << placed;
    if (placed) {
      _usesPlace2d = true;
      // The finest sampled mip level follows the coordinate's scale (docs/rendering.md).
      if (n.inputConnections.count(in.scale)) {
        uvSet = -1;
      } else if (auto it = n.parameters.find(in.scale); it != n.parameters.end()) {
        if (auto* v = ValueGet<glm::vec2>(it->second)) {
          uvAreaScale = std::abs(double(v->x) * double(v->y));
          uvMinScale = std::min(std::abs(double(v->x)), std::abs(double(v->y)));
        } else {
          uvSet = -1;
        }
      }
      const std::string placedUv = "n" + std::to_string(k) + "_uv";
      _code << "  vec2 " << placedUv << " = hdPlace2d(" << uv << ", " << In(k, n, def, in.pivot) << ", " << In(k, n, def, in.scale)
            << ", " << In(k, n, def, in.rotate) << ", " << In(k, n, def, in.offset) << ", "
            << AsInt(Structural(k, n, def, in.operationorder), 1) << ");\n";
      uv = placedUv;
    }
    const std::string sampler2d = "t" + std::to_string(k);
    _out.textures.push_back({sampler2d, tex, sampler, uvSet, uvAreaScale, uvMinScale});
    _decls << "uniform sampler2D " << sampler2d << ";\n";
    _lastUv = uv;
    // Color textures arrive in linear Rec.709 (hardware sRGB decode or CPU conversion) and
    // move to the working space here; raw data (normals, metallic-roughness, occlusion) never does.
    const bool isColor = AsString(Structural(k, n, def, in.colorspace)) != "raw";
    const std::string lookup = "texture(" + sampler2d + ", " + uv + ")";
    return isColor ? "hdToWorking(" + lookup + ")" : lookup;
  }

  // Channels of image node k's lookup that the network reads: one for a float image; for a
  // vector3/color3 image whose every consumer is an extract_vector3, just the extracted
  // components (glTF metallic-roughness reads G and B); otherwise RGB, or RGBA for color4.
  std::uint8_t ChannelsRead(int k, const Token& type, int channel) const {
    const auto& types = NodeTypeTokens();
    if (type == types.gltf_image_float) return std::uint8_t(1u << (channel >= 1 && channel <= 3 ? channel : 0));
    if (type == types.gltf_image_color4) return 0xF;
    std::uint8_t mask = 0;
    for (const auto& [path, node] : _net.nodes) {
      for (const auto& [input, connections] : node.inputConnections) {
        for (const MaterialConnection& c : connections) {
          if (c.upstreamNode != _pathOf[k]) continue;
          if (node.nodeTypeId != types.extract_vector3) return 0x7;
          auto it = node.parameters.find(NodeInputTokens().index);
          const int index = it == node.parameters.end() ? -1 : AsInt(it->second, -1);
          if (index < 0 || index > 2) return 0x7;  // unset or unreadable: assume all three
          mask |= std::uint8_t(1u << index);
        }
      }
    }
    return mask ? mask : 0x7;
  }

  bool EmitNode(int k, const MaterialNode& n, const NodeDefinition& def) {
    const auto& types = NodeTypeTokens();
    const auto& in = NodeInputTokens();
    const std::string K = "n" + std::to_string(k) + "_";
    std::ostringstream& c = _code;
    const Token& type = n.nodeTypeId;
    if (type == types.texcoord_vector2) {
      const int set = AsInt(Structural(k, n, def, in.index), 0);
      if (set < 0 || set > 3) return Fail("node " + _pathOf[k].GetString() + ": texcoord index outside 0..3");
      _out.texcoordSetsRead |= 1u << set;
      c << "  vec2 " << K << "out = HD_ST" << set << ";\n";
    } else if (type == types.geomcolor_color4) {
      Structural(k, n, def, in.index);
      _out.readsVertexColor = true;
      c << "  vec4 " << K << "out = HD_COLOR0;\n";
    } else if (type == types.gltf_colorimage) {
      const std::string tex = Sample(k, n, def);
      const std::string color = In(k, n, def, in.color);
      std::string geom = In(k, n, def, in.geomcolor);
      const std::string fallback = In(k, n, def, in.default_);
      c << "  vec4 " << K << "t = " << (tex.empty() ? fallback : tex) << ";\n";
      c << "  vec4 " << K << "m = " << K << "t * " << color << " * " << (geom.empty() ? "vec4(1.0)" : geom) << ";\n";
      c << "  vec3 " << K << "outcolor = " << K << "m.rgb;\n";
      c << "  float " << K << "outa = " << K << "m.a;\n";
    } else if (type == types.gltf_image_float || type == types.gltf_image_color3 || type == types.gltf_image_color4 ||
               type == types.gltf_image_vector3) {
      const std::string tex = Sample(k, n, def);
      const std::string fallback = In(k, n, def, in.default_);
      const bool hasFactor = def.FindInput(in.factor) != nullptr;
      const std::string factor = hasFactor ? In(k, n, def, in.factor) : std::string();
      std::string swz;
      const char* glslOut = "float";
      int ch = -1;
      if (type == types.gltf_image_float) {
        ch = AsInt(Structural(k, n, def, in.channel), -1);
        swz = ch == 1 ? ".g" : ch == 2 ? ".b" : ch == 3 ? ".a" : ".r";
      } else if (type == types.gltf_image_color4) {
        swz = "";
        glslOut = "vec4";
      } else {
        swz = ".rgb";
        glslOut = "vec3";
      }
      if (!tex.empty()) _out.textures.back().channels = ChannelsRead(k, type, ch);
      c << "  " << glslOut << " " << K << "out = " << (tex.empty() ? fallback : "(" + tex + ")" + swz);
      if (!factor.empty()) c << " * " << factor;
      c << ";\n";
    } else if (type == types.gltf_normalmap) {
      const std::string tex = Sample(k, n, def);
      if (tex.empty()) {
        c << "  vec3 " << K << "out = HD_NG;\n";  // no map: the geometric normal
      } else {
        _out.usesNormalMap = true;
        _out.textures.back().channels = 0x7;  // xyz
        const std::string scale = In(k, n, def, in.normal_scale);
        c << "  vec3 " << K << "tn = (" << tex << ").rgb * 2.0 - 1.0;\n";
        c << "  " << K << "tn.xy *= " << scale << ";\n";
        c << "  vec3 " << K << "out = hdNormalMap(HD_NG, " << _lastUv << ", " << K << "tn);\n";
      }
    } else if (type == types.extract_vector3) {
      const int index = AsInt(Structural(k, n, def, in.index), 0);
      if (index < 0 || index > 2) return Fail("node " + _pathOf[k].GetString() + ": extract index outside 0..2");
      c << "  float " << K << "out = (" << In(k, n, def, in.in) << ")[" << index << "];\n";
    } else if (type == types.multiply_float) {
      c << "  float " << K << "out = " << In(k, n, def, in.in1) << " * " << In(k, n, def, in.in2) << ";\n";
    } else if (type == types.multiply_color3) {
      c << "  vec3 " << K << "out = " << In(k, n, def, in.in1) << " * " << In(k, n, def, in.in2) << ";\n";
    } else if (type == types.mix_float) {
      c << "  float " << K << "out = mix(" << In(k, n, def, in.bg) << ", " << In(k, n, def, in.fg) << ", "
        << In(k, n, def, in.mix) << ");\n";
    } else if (type == types.gltf_pbr) {
      _out.alphaMode = AsInt(Structural(k, n, def, in.alpha_mode), 0);
      _out.unlit = AsInt(Structural(k, n, def, in.unlit), 0) != 0;
      _out.usesColor0 = true;  // glTF: COLOR_0 always multiplies base color
      const std::string normal = In(k, n, def, in.normal);
      const std::string coatNormal = In(k, n, def, in.clearcoat_normal);
      c << "  s.baseColor = " << In(k, n, def, in.base_color) << ";\n";
      c << "  s.alpha = " << In(k, n, def, in.alpha) << ";\n";
      c << "  s.metallic = " << In(k, n, def, in.metallic) << ";\n";
      c << "  s.roughness = " << In(k, n, def, in.roughness) << ";\n";
      c << "  s.normal = " << (normal.empty() ? "HD_NG" : "hdSafeNormalize(" + normal + ", HD_NG)") << ";\n";
      c << "  s.occlusion = " << In(k, n, def, in.occlusion) << ";\n";
      c << "  s.emissive = " << In(k, n, def, in.emissive) << " * " << In(k, n, def, in.emissive_strength) << ";\n";
      c << "  s.alphaCutoff = " << In(k, n, def, in.alpha_cutoff) << ";\n";
      c << "  s.ior = " << In(k, n, def, in.ior) << ";\n";
      c << "  s.specular = " << In(k, n, def, in.specular) << ";\n";
      c << "  s.specularColor = " << In(k, n, def, in.specular_color) << ";\n";
      // The clearcoat layer costs nothing unless the material has one (structural).
      const bool coat = n.inputConnections.count(in.clearcoat) ||
                        (Param(n, in.clearcoat) && ValueGetOr(*Param(n, in.clearcoat), 0.0f) != 0.0f);
      _sig << " " << k << ".coat=" << coat;
      if (coat) {
        c << "  s.clearcoat = " << In(k, n, def, in.clearcoat) << ";\n";
        c << "  s.clearcoatRoughness = " << In(k, n, def, in.clearcoat_roughness) << ";\n";
        c << "  s.clearcoatNormal = " << (coatNormal.empty() ? "HD_NG" : "hdSafeNormalize(" + coatNormal + ", HD_NG)") << ";\n";
      }
    } else if (const SurfaceModel* model = FindModel(type)) {
      _out.alphaMode = model->alphaModeInput.IsEmpty() ? 0 : AsInt(Structural(k, n, def, model->alphaModeInput), 0);
      if (!model->alphaCutoffInput.IsEmpty()) {
        c << "  s.alphaCutoff = " << In(k, n, def, model->alphaCutoffInput) << ";\n";
      }
      std::string args;
      for (const NodeInputDef& input : def.inputs) {
        if (!GlslType(input.type)) {
          Structural(k, n, def, input.name);
          continue;
        }
        std::string e = In(k, n, def, input.name);
        if (e.empty()) e = std::string(GlslType(input.type)) + "(0)";
        args += ", " + e;
      }
      c << "  " << model->function << "(s" << args << ");\n";
      _modelGlsl += model->glsl + "\n";
    } else {
      return Fail("node " + _pathOf[k].GetString() + ": type '" + type.GetString() + "' is not executed by the GL backend");
    }
    return true;
  }

 public:
  std::string Declarations() const { return _decls.str(); }

 private:
  const MaterialNetwork& _net;
  const NodeRegistry& _reg;
  const std::function<bool(const PrimPath&)>& _avail;
  CompiledNetwork& _out;
  std::map<PrimPath, int> _index;
  std::set<PrimPath> _visiting;
  std::vector<PrimPath> _pathOf;
  std::ostringstream _sig, _code, _decls;
  std::string _lastUv;
  bool _usesPlace2d = false;
  std::string _modelGlsl;
};


}  // namespace

const char* LightingGlsl() { return kLightingGlsl; }

std::uint32_t PrimFeatures::Bits() const {
  return (hasNormals ? 1u : 0u) | (hasColor0 ? 2u : 0u) | (doubleSided ? 4u : 0u) | ((texcoordSets & 0xFu) << 4) |
         (hasTangents ? 1u << 8 : 0u) | (std::uint32_t(kind) << 9) | (reference ? 1u << 12 : 0u);
}

PrimFeatures EffectiveFeatures(const CompiledNetwork& net, const PrimFeatures& prim) {
  PrimFeatures f;
  f.kind = prim.kind;
  f.hasNormals = prim.hasNormals;
  // glTF §3.7.2.1: without NORMAL, flat normals are used and TANGENT is ignored.
  f.hasTangents = prim.hasTangents && prim.hasNormals && net.usesNormalMap;
  f.texcoordSets = UsedTexcoordSets(net, prim);
  f.hasColor0 = prim.hasColor0 && net.usesColor0;
  f.doubleSided = prim.kind == PrimitiveKind::Triangles && prim.doubleSided;
  f.reference = prim.reference;
  return f;
}

ProgramKey MakeProgramKey(const CompiledNetwork& net, const PrimFeatures& prim) {
  return {net.structureHash, EffectiveFeatures(net, prim).Bits()};
}

std::string DescribeProgramKey(const CompiledNetwork& net, const PrimFeatures& prim) {
  const PrimFeatures f = EffectiveFeatures(net, prim);
  char hash[20];
  std::snprintf(hash, sizeof hash, "%08llx", static_cast<unsigned long long>(net.structureHash & 0xffffffffull));
  std::string d = net.surfaceType.GetString() + "#" + hash;
  d += f.kind == PrimitiveKind::Triangles ? " tri" : f.kind == PrimitiveKind::Lines ? " lines" : " points";
  for (int s = 0; s < 4; ++s) {
    if (f.texcoordSets & (1u << s)) d += " uv" + std::to_string(s);
  }
  if (!net.textures.empty()) d += " textures:" + std::to_string(net.textures.size());
  if (f.hasNormals) d += " normals";
  if (f.hasTangents) d += " tangents";
  else if (net.usesNormalMap) d += f.kind == PrimitiveKind::Triangles ? " derivativeFrame" : " noNormalMap";
  if (f.hasColor0) d += " color0";
  if (f.doubleSided) d += " doubleSided";
  if (f.reference) d += " reference";
  d += net.alphaMode == 1 ? " mask" : net.alphaMode == 2 ? " blend" : " opaque";
  if (net.unlit || (f.kind != PrimitiveKind::Triangles && !f.hasNormals)) d += " unlit";
  return d;
}

void RegisterSurfaceModel(SurfaceModel model) {
  std::lock_guard lock(ModelMutex());
  Models()[model.nodeType] = std::move(model);
}

std::vector<Token> GetSurfaceModelTypes() {
  std::vector<Token> out = {NodeTypeTokens().gltf_pbr};
  std::lock_guard lock(ModelMutex());
  for (const auto& [t, m] : Models()) out.push_back(t);
  return out;
}

CompiledNetwork CompileNetwork(const MaterialNetwork& net, const NodeRegistry& registry,
                               const std::function<bool(const PrimPath&)>& textureAvailable) {
  CompiledNetwork out;
  out.errors = [&] {
    std::vector<std::string> msgs;
    for (const Error& e : registry.Validate(net)) msgs.push_back(e.message);
    return msgs;
  }();
  if (!out.errors.empty()) return out;
  Emitter e(net, registry, textureAvailable, out);
  if (!e.Run()) return out;
  if (!out.errors.empty()) return out;
  out.surfaceCode = e.Declarations() + "\x1f" + out.surfaceCode;  // split in GenerateShaders
  out.valid = true;
  return out;
}

std::uint32_t UsedTexcoordSets(const CompiledNetwork& net, const PrimFeatures& prim) {
  return net.texcoordSetsRead & prim.texcoordSets;
}

ShaderSources GenerateShaders(const CompiledNetwork& net, const PrimFeatures& primIn) {
  const PrimFeatures prim = EffectiveFeatures(net, primIn);
  const std::uint32_t sets = prim.texcoordSets;
  const bool color0 = prim.hasColor0;
  const bool tangents = prim.hasTangents;
  const bool triangles = prim.kind == PrimitiveKind::Triangles;
  // Points and lines without NORMAL are drawn unlit, in their color (glTF §3.7.2.1).
  const bool unlit = net.unlit || (!triangles && !prim.hasNormals);
  std::ostringstream vs, fs;
  vs << "#version 410 core\n"
     << "layout(location = 0) in vec3 a_position;\n"
     << (prim.hasNormals ? "layout(location = 1) in vec3 a_normal;\n" : "")
     << (color0 ? "layout(location = 2) in vec4 a_color0;\n" : "")
     << (tangents ? "layout(location = 7) in vec4 a_tangent;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "layout(location = " << 3 + s << ") in vec2 a_st" << s << ";\n";
  }
  vs << "uniform mat4 u_modelRelative;  // object -> camera-relative world\n"
     << "uniform mat3 u_toWorking;  // linear Rec.709 -> working space (COLOR_0 is linear Rec.709)\n"
     << "uniform mat3 u_normalMatrix;\n"
     << "uniform mat4 u_viewRotationProjection;\n"
     << "out vec3 v_position;\n"
     << (prim.hasNormals ? "out vec3 v_normal;\n" : "") << (color0 ? "out vec4 v_color0;\n" : "")
     << (tangents ? "out vec3 v_tangent;\nout vec3 v_bitangent;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "out vec2 v_st" << s << ";\n";
  }
  vs << "void main() {\n"
     << "  vec4 p = u_modelRelative * vec4(a_position, 1.0);\n"
     << "  v_position = p.xyz;\n"
     << (prim.hasNormals ? "  v_normal = u_normalMatrix * a_normal;\n" : "")
     << (color0 ? "  v_color0 = vec4(u_toWorking * a_color0.rgb, a_color0.a);\n" : "");
  if (tangents) {
    // Tangent and bitangent are directions on the surface: transformed by the model matrix
    // (the bitangent built in object space, so mirrored transforms keep the frame right).
    vs << "  v_tangent = mat3(u_modelRelative) * a_tangent.xyz;\n"
       << "  v_bitangent = mat3(u_modelRelative) * (cross(a_normal, a_tangent.xyz) * a_tangent.w);\n";
  }
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) vs << "  v_st" << s << " = a_st" << s << ";\n";
  }
  vs << "  gl_Position = u_viewRotationProjection * p;\n}\n";

  const std::size_t split = net.surfaceCode.find('\x1f');
  const std::string decls = split == std::string::npos ? std::string() : net.surfaceCode.substr(0, split);
  const std::string body = split == std::string::npos ? net.surfaceCode : net.surfaceCode.substr(split + 1);
  fs << "#version 410 core\n#define HD_MAX_LIGHTS " << kMaxLights << "\n" << (prim.reference ? "#define HD_REFERENCE\n" : "")
     << "in vec3 v_position;\n"
     << (prim.hasNormals ? "in vec3 v_normal;\n" : "") << (color0 ? "in vec4 v_color0;\n" : "")
     << (tangents ? "in vec3 v_tangent;\nin vec3 v_bitangent;\n" : "");
  for (int s = 0; s < 4; ++s) {
    if (sets & (1u << s)) fs << "in vec2 v_st" << s << ";\n#define HD_ST" << s << " v_st" << s << "\n";
    else fs << "#define HD_ST" << s << " vec2(0.0)\n";
  }
  fs << "#define HD_COLOR0 " << (color0 ? "v_color0" : "vec4(1.0)") << "\n"
     << "layout(location = 0) out vec4 o_color;\n"
     << "layout(location = 1) out vec4 o_normal;\n"
     << "layout(location = 2) out int o_primId;\n"
     << "uniform int u_primId;\n"
     << kLightingGlsl
     << (!net.usesNormalMap ? "" : tangents ? kNormalMapAttributeGlsl : triangles ? kNormalMapDerivativeGlsl : kNormalMapNoneGlsl)
     << net.libraries << decls << "void main() {\n";
  // Geometric normal: interpolated, or flat from derivatives when NORMAL is absent (§3.7.2.1);
  // back faces of double-sided materials flip it (§3.9.6).
  if (prim.hasNormals) fs << "  vec3 hdNg = hdSafeNormalize(v_normal, vec3(0.0, 0.0, 1.0));\n";
  else if (triangles) fs << "  vec3 hdNg = hdSafeNormalize(cross(dFdx(v_position), dFdy(v_position)), vec3(0.0, 0.0, 1.0));\n";
  else fs << "  vec3 hdNg = hdSafeNormalize(-v_position, vec3(0.0, 0.0, 1.0));\n";
  if (prim.doubleSided) fs << "  if (!gl_FrontFacing) hdNg = -hdNg;\n";
  fs << "#define HD_NG hdNg\n"
     << "  SurfaceInputs s = hdDefaultSurface(hdNg);\n"
     << body;
  if (color0) fs << "  s.baseColor *= v_color0.rgb;\n  s.alpha *= v_color0.a;\n";
  if (net.alphaMode == 1) fs << "  if (s.alpha < s.alphaCutoff) discard;\n  s.alpha = 1.0;\n";
  else if (net.alphaMode == 0) fs << "  s.alpha = 1.0;\n";
  if (unlit) fs << "  vec3 c = s.baseColor;\n";
  else fs << "  vec3 c = s.customColor ? s.color : s.unlit ? s.baseColor : hdShade(s, v_position);\n";
  if (net.alphaMode == 2) fs << "  o_color = vec4(c * s.alpha, s.alpha);  // premultiplied\n";
  else fs << "  o_color = vec4(c, 1.0);\n";
  fs << "  o_normal = vec4(s.normal, 1.0);\n  o_primId = u_primId;\n}\n";
  return {vs.str(), fs.str()};
}

}  // namespace hdgltf::gl

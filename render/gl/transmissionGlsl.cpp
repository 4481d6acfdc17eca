// KHR_materials_transmission, _volume and _dispersion: what lies behind a transmissive surface
// (HD_TRANSMISSION), part of LightingGlsl (lightingGlsl.cpp). The render pass captures the
// opaque draws without the background before it draws transmissive ones (glTransmission.cpp);
// a transmissive surface reads that capture where the light leaves the medium, mip-filtered
// by its lobe's width, and the environment where the capture holds nothing.
#include "lightingGlslParts.h"

namespace hdgltf::gl {

const char* TransmissionGlsl() {
  return R"GLSL(
#ifdef HD_TRANSMISSION
uniform sampler2D u_transmissionScene;  // the opaque draws, premultiplied (alpha: coverage), mipmapped
uniform mat4 u_viewRotationProjection;  // camera-relative world -> clip (the vertex stage's)
// KHR_materials_volume: refraction widens the transmitted lobe less the closer the IOR is to 1
// (the Khronos Sample Renderer's rule: roughness x clamp(2 ior - 2, 0, 1)).
float hdVolumeRoughness(float roughness, float ior) { return roughness * clamp(2.0 * ior - 2.0, 0.0, 1.0); }
// The path through the medium: the view ray refracted into the surface over `thickness`, in
// the node's units (v_modelScale: the lengths of the model matrix's axes).
vec3 hdVolumeRay(vec3 n, vec3 v, float thickness, float ior) {
  vec3 r = hdSafeNormalize(refract(-v, n, 1.0 / max(ior, 1e-4)), -n);
  return r * thickness * v_modelScale;
}
// Beer-Lambert: the attenuation color is what remains after `attenuationDistance` (0: none).
vec3 hdBeerLambert(float distance, vec3 color, float attenuationDistance) {
  if (attenuationDistance <= 0.0 || distance <= 0.0) return vec3(1.0);
  return pow(clamp(color, vec3(0.0), vec3(1.0)), vec3(distance / attenuationDistance));
}
// The captured opaque scene at camera-relative point q's projection (level `lod`;
// premultiplied, alpha its coverage; nothing off screen or behind the eye).
vec4 hdCapturedScene(vec3 q, float lod) {
  vec4 clip = u_viewRotationProjection * vec4(q, 1.0);
  if (clip.w <= 0.0) return vec4(0.0);
  vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return vec4(0.0);
  return textureLod(u_transmissionScene, uv, lod);
}
float hdCaptureLod(float roughness) {
  ivec2 size = textureSize(u_transmissionScene, 0);
  return log2(float(max(size.x, size.y))) * roughness;
}
// What the transmitted lobe of `roughness` receives at point p, weighted by what the base
// keeps: `keep` (the lobe's (A + B) - w (max(F0) A + B)) times the captured scene, over
// `environment` (the environment's share, weighted already) where the capture holds nothing.
// Thin-walled (thickness 0): the scene straight behind p. Through a volume: at the exit point
// p + volumeRay, the environment along the ray from the eye to it (hdEnvironment, weighted
// by `keep`: `environment` is unused); with KHR_materials_dispersion each channel refracts at
// its own IOR, ior -/+ (ior - 1) dispersion / 40 for red and blue (the C and F lines,
// dispersion = 20 / Abbe number).
vec3 hdTransmittedRadiance(vec3 n, vec3 v, vec3 p, vec3 volumeRay, float roughness, float ior, float thickness, float dispersion,
                           float keep, vec3 environment) {
  float lod = hdCaptureLod(roughness);
  if (thickness <= 0.0) {
    vec4 scene = hdCapturedScene(p, lod);
    return keep * scene.rgb + (1.0 - scene.a) * environment;
  }
  vec3 c;
  float halfSpread = (ior - 1.0) * 0.025 * dispersion;
  for (int i = 0; i < 3; ++i) {
    if (i > 0 && dispersion <= 0.0) break;
    vec3 q = p + (dispersion > 0.0 ? hdVolumeRay(n, v, thickness, ior + (float(i) - 1.0) * halfSpread) : volumeRay);
    vec4 scene = hdCapturedScene(q, lod);
    vec3 behind = keep * (scene.rgb + (1.0 - scene.a) * hdEnvironment(hdSafeNormalize(q, -v), roughness));
    if (dispersion <= 0.0) return behind;
    c[i] = behind[i];
  }
  return c;
}
// The thin-walled transmitted lobe's environment term, per pixel (the per-pixel sampled
// path, hdEnvSpecularSampled): the reflection lobe of `alpha` for the view on the same
// visible-normal samples, each direction mirrored through the surface, returned as the
// ratio estimates (x, y) of its parts (1 - s5) and s5 against the table's A and B, so the
// transmitted light is x (1 - w max(F0)) + y (1 - w).
void hdEnvTransmittedSampled(vec3 n, vec3 v, float NdotV, float alpha, vec2 ab, out vec3 x, out vec3 y) {
  x = vec3(0.0); y = vec3(0.0);
  float wx = 0.0, wy = 0.0;
  vec3 t, b, ve;
  float nv = hdViewFrame(n, v, NdotV, t, b, ve);
  float a = max(alpha, 1e-4), a2 = a * a;
  float lambdaV = nv + sqrt(a2 + (1.0 - a2) * nv * nv);
  int count = u_envSpecularSamples;
  int share;
  int shares = hdSampleShares(share);
  float base = log2(6.0 * u_envSourceSize * u_envSourceSize / (4.0 * HD_PI * float(count * shares)));
  for (int i = 0; i < count; ++i) {
    vec2 xi = hdSharePoint(i, count, share, shares);
    vec3 he = hdSampleVndfLocal(ve, a, xi);
    float VdotH = dot(ve, he);
    vec3 le = 2.0 * VdotH * he - ve;
    if (le.z <= 0.0 || VdotH <= 0.0) continue;
    float pdf = hdBrdfD(he.z, a) / (2.0 * lambdaV);
    // One level sharper than the sample's solid angle asks: every pixel of a transmissive
    // surface looks at much the same region behind it, where the reads' blur adds to the lobe
    // alike and biases the image (venice, 32 samples: +7.8 % in the mean at the nominal
    // level, +2.1 % one level down; docs/rendering.md#transmission).
    float lod = clamp(0.5 * (base - log2(max(pdf, 1e-30))) - 1.0, 0.0, u_envSourceLevels - 1.0);
    vec3 l = t * le.x + b * le.y - n * le.z;  // mirrored through the surface
    vec3 radiance = textureLod(u_envSource, u_envRotation * l, lod).rgb;
    float w = 2.0 * le.z * hdBrdfV(le.z, nv, a) * lambdaV;
    float s5 = hdPow5(1.0 - VdotH);
    x += radiance * (w * (1.0 - s5));
    y += radiance * (w * s5);
    wx += w * (1.0 - s5);
    wy += w * s5;
  }
  x *= u_envIntensity * ab.x / max(wx, 1e-20);
  y *= u_envIntensity * ab.y / max(wy, 1e-20);
}
#endif
)GLSL";
}

}  // namespace hdgltf::gl

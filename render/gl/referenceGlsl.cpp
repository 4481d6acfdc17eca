// The reference mode's Monte Carlo integrator of the environment term (HD_REFERENCE), part of
// LightingGlsl (lightingGlsl.cpp): environment importance sampling and BRDF sampling combined
// by the balance heuristic, over hdSurfaceResponse (every layer the fast path has).
#include "lightingGlslParts.h"

namespace hdgltf::gl {

const char* ReferenceModeGlsl() {
  return R"GLSL(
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
#ifdef HD_TRANSMISSION
// A volume's draw traced through its mesh (volumeTraceGlsl.cpp, after this part).
bool hdTracesVolume(ShadeFrame f);
vec3 hdTracedVolumeRadiance(SurfaceInputs s, ShadeFrame f, vec3 l, inout uint state);
#endif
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
// l turned by the rotation that takes unit `from` to unit `to` (c = from.to; none when they
// are nearly opposite).
vec3 hdTurn(vec3 l, vec3 from, vec3 to, float c) {
  if (c <= -0.999) return l;
  vec3 axis = cross(from, to);
  return l * c + cross(axis, l) + axis * (dot(axis, l) / (1.0 + c));
}
// The radiance a direction brings: below a transmissive surface, the captured opaque scene at
// the pixel the light leaves the medium from (unfiltered: the samples spread the lobe over
// the environment, not over the scene behind) over the environment where it holds nothing;
// below a volume whose mesh is traced, the light traced through it.
vec3 hdRefRadiance(SurfaceInputs s, ShadeFrame f, vec3 l, inout uint state) {
#ifdef HD_TRANSMISSION
  if (f.transmission > 0.0 && dot(f.n, l) < 0.0) {
    if (hdTracesVolume(f)) return hdTracedVolumeRadiance(s, f, l, state);
    vec4 clip = u_viewRotationProjection * vec4(f.p + f.volumeRay, 1.0);
    vec4 scene = vec4(0.0);
    if (clip.w > 0.0) {
      vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
      if (all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)))) scene = textureLod(u_transmissionScene, uv, 0.0);
    }
    // Through a volume the fast path reads the environment along the eye's ray to the exit
    // point; the sampled lobe (about -v) is turned the same way, so both integrate one model.
    vec3 q = hdSafeNormalize(f.p + f.volumeRay, -f.v);
    if (dot(f.volumeRay, f.volumeRay) > 0.0) l = hdTurn(l, -f.v, q, dot(-f.v, q));
    return scene.rgb + (1.0 - scene.a) * hdEnvRadiance(l);
  }
#endif
  return hdEnvRadiance(l);
}
vec3 hdSampleVndf(vec3 n, vec3 v, float alpha, vec2 xi) {
  vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 t = normalize(cross(up, n)), b = cross(n, t);
  vec3 he = hdSampleVndfLocal(vec3(dot(v, t), dot(v, b), max(dot(v, n), 1e-4)), alpha, xi);
  return reflect(-v, t * he.x + b * he.y + n * he.z);
}
// Its density of l: G1(v) D(h) / (4 N.V) = D(h) / (2 (N.V + sqrt(a^2 + (1 - a^2) N.V^2))).
// (Below the surface too: a reflected sample lands there with this density, where a
// transmitted lobe answers it.)
float hdVndfPdf(vec3 n, vec3 v, vec3 l, float alpha) {
  vec3 h = hdSafeNormalize(l + v, n);
  if (dot(v, h) <= 0.0 || dot(n, h) <= 0.0) return 0.0;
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
#ifdef HD_TRANSMISSION
  // A traced volume attenuates along its chords, not by the screen-space model's path.
  if (hdTracesVolume(f)) f.attenuation = vec3(1.0);
#endif
  float a = max(f.roughness, HD_REF_MIN_ROUGHNESS); a *= a;
  // An anisotropic lobe is sampled as the isotropic one of its wider alpha (unbiased: the
  // density below is that strategy's own).
  if (f.aniso > 0.0) a = max(a, f.alphaT);
  float ac = max(f.coatRough, HD_REF_MIN_ROUGHNESS); ac *= ac;
  // Lobe probabilities: the coat when present, diffuse in proportion to the dielectric part.
  float pCoat = f.coat > 0.0 ? 0.3 : 0.0;
  // The sheen lobe: directions uniform over the hemisphere (it lies toward grazing ones).
  float pSheen = f.sheenMax > 0.0 ? 0.25 : 0.0;
  // The transmitted lobe (KHR_materials_transmission): visible normals of its own roughness,
  // the reflected direction mirrored through the surface.
  float at = max(f.transRough, HD_REF_MIN_ROUGHNESS); at *= at;
  uint state = hdHashU(uint(gl_FragCoord.x) * 1973u + uint(gl_FragCoord.y) * 9277u + uint(u_refFrame) * 26699u);
  // A mirror's specular lobe (roughness 0, isotropic) is a delta: taken in its one direction
  // with its exact weight, the lobes' specular part at V.H = N.V (the GGX lobe's integral is 1
  // as alpha goes to 0), and left out of the samples. (Widened to HD_REF_MIN_ROUGHNESS, a
  // mirror read 3-10 % bright under a small sun.)
  vec3 deltaWeight = vec3(0.0), delta = vec3(0.0);
  if (f.roughness <= 0.0 && f.aniso <= 0.0) {
    vec3 irid = hdIridescence(s);
    vec3 w = hdBrdfLobes(1.0, f.NdotV, s.baseColor, f.metallic, s.ior, s.specular, s.specularColor, irid) -
             hdBrdfLobes(0.0, f.NdotV, s.baseColor, f.metallic, s.ior, s.specular, s.specularColor, irid);
    w *= hdSheenBaseScaling(f, f.NdotV) * (1.0 - f.coat);
    delta += w * hdRefRadiance(s, f, reflect(-f.v, f.n), state) * float(u_refSamples);
    f.specDelta = true;
  }
  // A smooth transmitted lobe likewise, in the direction -v (refracted into a volume): its
  // weight the BTDF's integral as the roughness goes to 0, transmission (1 - w max Fd(N.V))
  // times the base color, under the sheen's albedo scaling and the coat. (Widened, clear glass
  // read -0.8 % in the white furnace, and noisily.)
#ifdef HD_TRANSMISSION
  if (f.transmission > 0.0 && f.transRough <= 0.0) {
    float q = (s.ior - 1.0) / (s.ior + 1.0);
    vec3 f0 = min(vec3(q * q) * s.specularColor, vec3(1.0));
    float keep = 1.0 - hdMax3(hdDielectricFresnel(f.NdotV, f0, s.specular, hdIridescence(s)));
    deltaWeight = f.transmission * (1.0 - f.metallic) * keep * s.baseColor * f.attenuation * hdSheenBaseScaling(f, -1.0) * (1.0 - f.coat);
    // (Traced, each sample follows its own path through the medium; else one read is exact.)
    if (!hdTracesVolume(f)) delta += deltaWeight * hdRefRadiance(s, f, -f.v, state) * float(u_refSamples);
    f.transDelta = true;
  }
#endif
  float pTrans = f.transmission > 0.0 && !f.transDelta ? 0.5 * f.transmission * (1.0 - f.metallic) * (1.0 - pCoat - pSheen) : 0.0;
  float pDiffuse = (1.0 - pCoat - pSheen - pTrans) * (f.specDelta ? 1.0 : 0.5 * (1.0 - f.metallic));
  float pSpec = 1.0 - pCoat - pSheen - pDiffuse - pTrans;
  vec3 sum = delta;
  for (int i = 0; i < u_refSamples; ++i) {
#ifdef HD_TRANSMISSION
    if (f.transDelta && hdTracesVolume(f)) sum += deltaWeight * hdRefRadiance(s, f, -f.v, state);
#endif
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
        } else if (pick < pDiffuse + pSpec + pTrans) {
          l = hdSampleVndf(f.n, f.v, at, xi);
          l -= 2.0 * dot(f.n, l) * f.n;
        } else if (pick < pDiffuse + pSpec + pTrans + pSheen) {
          float cosT = xi.y, sinT = sqrt(max(0.0, 1.0 - xi.y * xi.y)), phi = 2.0 * HD_PI * xi.x;
          vec3 up = abs(f.n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
          vec3 t = normalize(cross(up, f.n)), b = cross(f.n, t);
          l = t * (sinT * cos(phi)) + b * (sinT * sin(phi)) + f.n * cosT;
        } else {
          l = hdSampleVndf(f.nc, f.v, ac, xi);
        }
      }
      float pdfBrdf = pDiffuse * max(dot(f.n, l), 0.0) / HD_PI + pSpec * hdVndfPdf(f.n, f.v, l, a) +
                      (pCoat > 0.0 ? pCoat * hdVndfPdf(f.nc, f.v, l, ac) : 0.0) +
                      (dot(f.n, l) > 0.0 ? pSheen / (2.0 * HD_PI) : 0.0) +
                      (pTrans > 0.0 ? pTrans * hdVndfPdf(f.n, f.v, l - 2.0 * dot(f.n, l) * f.n, at) : 0.0);
      float pdf = hdEnvPdf(l) + pdfBrdf;
      if (!(pdf > 0.0)) continue;
      vec3 response = hdSurfaceResponse(s, f, l, HD_REF_MIN_ROUGHNESS, 0.0);
      // A direction the surface does not answer brings nothing: no radiance read (below an
      // opaque surface, or far outside a narrow lobe: under 1e-9 of its density).
      if (!(hdMax3(response) >= 1e-9 * pdf)) continue;
      vec3 c = response * hdRefRadiance(s, f, l, state) / pdf;
      if (all(lessThan(abs(c), vec3(HD_BIG)))) sum += c;
    }
  }
  return sum / float(max(u_refSamples, 1));
}
#endif
)GLSL";
}

}  // namespace hdgltf::gl

// The reference mode's path through a KHR_materials_volume draw (HD_REFERENCE with
// HD_TRANSMISSION), part of LightingGlsl (lightingGlsl.cpp): where the fast path reads the
// light behind a volume at a screen-space exit point, the reference traces the light through
// the draw's own closed mesh (traceMesh.h: its triangles in a hierarchy, two buffer textures):
// refracted at the entry point, Beer-Lambert along every chord, at each exit the Fresnel share
// leaves (refracted out) and the rest reflects inside, totally where refraction is impossible.
#include "lightingGlslParts.h"

namespace hdgltf::gl {

const char* VolumeTraceGlsl() {
  return R"GLSL(
#if defined(HD_REFERENCE) && defined(HD_TRANSMISSION)
uniform isamplerBuffer u_traceNodes;     // TraceMesh::nodes
uniform samplerBuffer u_traceTriangles;  // TraceMesh::triangles
uniform int u_traceNodeCount;            // 0: this draw is not traced (the screen-space model)
uniform mat4 u_traceWorldToObject;       // camera-relative world -> the mesh's object space
const int HD_TRACE_BOUNCES = 16;
bool hdTracesVolume(ShadeFrame f) { return u_traceNodeCount > 0 && f.transmission > 0.0 && dot(f.volumeRay, f.volumeRay) > 0.0; }
// The nearest hit of p + t d (t > 0, world units as d is normalized) on the draw's mesh that
// is not triangle `skip` (gl_PrimitiveID numbering): its distance, world normal (the
// interpolated vertex normal) and triangle.
bool hdTraceMesh(vec3 p, vec3 d, int skip, out float tHit, out vec3 nHit, out int triHit) {
  vec3 o = (u_traceWorldToObject * vec4(p, 1.0)).xyz;
  vec3 od = mat3(u_traceWorldToObject) * d;
  // (a component near 0 as 1e-20 of either sign: the slab test's answer does not depend on it)
  vec3 inv = 1.0 / mix(vec3(1e-20), od, greaterThan(abs(od), vec3(1e-20)));
  float best = 3.0e38;
  int bestK = -1;
  vec2 bestUv = vec2(0.0);
  // The threaded order: into an inner node whose box the ray meets, else past its subtree.
  for (int node = 0; node < u_traceNodeCount;) {
    ivec4 a = texelFetch(u_traceNodes, 2 * node), b = texelFetch(u_traceNodes, 2 * node + 1);
    vec3 t0 = (intBitsToFloat(a.xyz) - o) * inv, t1 = (intBitsToFloat(b.xyz) - o) * inv;
    vec3 tn = min(t0, t1), tf = max(t0, t1);
    float enter = max(max(tn.x, tn.y), max(tn.z, 0.0)), leave = min(min(tf.x, tf.y), min(tf.z, best));
    if (!(enter <= leave)) { node = a.w; continue; }
    if (b.w < 0) { ++node; continue; }
    for (int k = b.w / 8; k < b.w / 8 + b.w % 8; ++k) {
      vec4 p0 = texelFetch(u_traceTriangles, 6 * k);
      if (int(p0.w) == skip) continue;
      vec3 e1 = texelFetch(u_traceTriangles, 6 * k + 1).xyz - p0.xyz, e2 = texelFetch(u_traceTriangles, 6 * k + 2).xyz - p0.xyz;
      vec3 pv = cross(od, e2);
      float det = dot(e1, pv);
      if (abs(det) < 1e-30) continue;
      float id = 1.0 / det;
      vec3 tv = o - p0.xyz;
      float u = dot(tv, pv) * id;
      if (u < 0.0 || u > 1.0) continue;
      vec3 qv = cross(tv, e1);
      float v = dot(od, qv) * id;
      if (v < 0.0 || u + v > 1.0) continue;
      float t = dot(e2, qv) * id;
      if (t > 0.0 && t < best) { best = t; bestK = k; bestUv = vec2(u, v); }
    }
    node = a.w;
  }
  if (bestK < 0) return false;
  vec3 n = (1.0 - bestUv.x - bestUv.y) * texelFetch(u_traceTriangles, 6 * bestK + 3).xyz +
           bestUv.x * texelFetch(u_traceTriangles, 6 * bestK + 4).xyz + bestUv.y * texelFetch(u_traceTriangles, 6 * bestK + 5).xyz;
  // Object-space normals to world: the inverse transpose of object -> world.
  nHit = hdSafeNormalize(transpose(mat3(u_traceWorldToObject)) * n, -d);
  tHit = best;
  triHit = int(texelFetch(u_traceTriangles, 6 * bestK).w);
  return true;
}
// What leaves the medium at x along `leaving`: the captured opaque scene at x's projection (as the
// fast path reads it; only the draw's own mesh is traced) over the environment along `leaving`.
vec3 hdTraceOutside(vec3 x, vec3 leaving) {
  vec4 scene = hdCapturedScene(x, 0.0);
  return scene.rgb + (1.0 - scene.a) * hdEnvRadiance(leaving);
}
// The light that arrives inside the medium at p against direction d (d: the refracted ray,
// pointing into the medium), at one IOR, as one random path: at each exit it leaves (refracted)
// with the probability 1 - F of Schlick's Fresnel at the outside angle and reflects otherwise,
// always where the reflection is total; Beer-Lambert along every chord. (An unbiased estimate
// of the sum over every exit of its refracted share; the Fresnel at the entry is the surface
// lobe's.) Where the mesh is open and the ray finds no surface, it leaves `reach` (the
// screen-space model's path length) along d.
vec3 hdTraceMedium(vec3 p, vec3 d, int skip, float ior, vec3 attenuationColor, float attenuationDistance, float reach, inout uint state) {
  float q = (ior - 1.0) / (ior + 1.0), f0 = q * q;
  vec3 weight = vec3(1.0);
  for (int bounce = 0; bounce < HD_TRACE_BOUNCES; ++bounce) {
    float t;
    vec3 n;
    int tri;
    if (!hdTraceMesh(p, d, skip, t, n, tri)) return weight * hdBeerLambert(reach, attenuationColor, attenuationDistance) * hdTraceOutside(p + d * reach, d);
    vec3 x = p + t * d;
    weight *= hdBeerLambert(t, attenuationColor, attenuationDistance);
    if (dot(n, d) < 0.0) n = -n;  // outward, along the ray
    float cosIn = dot(d, n);
    float sin2Out = ior * ior * (1.0 - cosIn * cosIn);
    if (sin2Out < 1.0) {
      float cosOut = sqrt(1.0 - sin2Out);
      float fr = f0 + (1.0 - f0) * hdPow5(1.0 - cosOut);
      if (hdRand(state) >= fr) return weight * hdTraceOutside(x, hdSafeNormalize(ior * d - (ior * cosIn - cosOut) * n, d));
    }
    d = d - 2.0 * cosIn * n;
    p = x;
    skip = tri;
  }
  return vec3(0.0);
}
// The traced counterpart of the screen-space model for a direction l the reference sampled
// below the surface (the thin-walled lobe about -v): l turned as -v turns into the refracted
// ray, then traced; with KHR_materials_dispersion each channel at its own IOR.
vec3 hdTracedVolumeRadiance(SurfaceInputs s, ShadeFrame f, vec3 l, inout uint state) {
  vec3 c = vec3(0.0);
  float halfSpread = (s.ior - 1.0) * 0.025 * s.dispersion;
  for (int i = 0; i < 3; ++i) {
    if (i > 0 && s.dispersion <= 0.0) break;
    float ior = s.ior + (s.dispersion > 0.0 ? (float(i) - 1.0) * halfSpread : 0.0);
    vec3 r = hdSafeNormalize(refract(-f.v, f.n, 1.0 / max(ior, 1e-4)), -f.n);
    vec3 d = hdTurn(l, -f.v, r, dot(-f.v, r));
    vec3 traced = hdTraceMedium(f.p, hdSafeNormalize(d, r), gl_PrimitiveID, ior, s.attenuationColor, s.attenuationDistance,
                                 length(f.volumeRay), state);
    if (s.dispersion <= 0.0) return traced;
    c[i] = traced[i];
  }
  return c;
}
#endif
)GLSL";
}

}  // namespace hdgltf::gl

// The fast path's per-pixel environment terms, part of LightingGlsl (lightingGlsl.cpp): GGX
// visible-normal sampling (isotropic and anisotropic), the sampled specular lobe with its
// layers (sheen scaling, the thin film), the thin film's diffuse loss, the sheen lobe's own
// environment term.
#include "lightingGlslParts.h"

namespace hdgltf::gl {

const char* EnvironmentSamplingGlsl() {
  return R"GLSL(
// GGX visible-normal sampling (Heitz 2018) in a tangent frame: the half vector for the view
// ve (z along the normal). The sampled direction's weight f cos / pdf stays bounded at
// grazing views, where sampling D alone has unbounded variance.
// (alphaXY: the lobe's alpha along x and y, KHR_materials_anisotropy's at and ab in its frame.)
vec3 hdSampleVndfLocal2(vec3 ve, vec2 alphaXY, vec2 xi) {
  vec3 vh = normalize(vec3(alphaXY.x * ve.x, alphaXY.y * ve.y, ve.z));
  float lensq = vh.x * vh.x + vh.y * vh.y;
  vec3 t1 = lensq > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(lensq) : vec3(1.0, 0.0, 0.0);
  vec3 t2 = cross(vh, t1);
  float r = sqrt(xi.x), phi = 2.0 * HD_PI * xi.y;
  float p1 = r * cos(phi), p2 = r * sin(phi);
  float sh = 0.5 * (1.0 + vh.z);
  p2 = (1.0 - sh) * sqrt(max(0.0, 1.0 - p1 * p1)) + sh * p2;
  vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
  return normalize(vec3(alphaXY.x * nh.x, alphaXY.y * nh.y, max(nh.z, 0.0)));
}
vec3 hdSampleVndfLocal(vec3 ve, float alpha, vec2 xi) { return hdSampleVndfLocal2(ve, vec2(alpha), xi); }

// A fixed set of `count` points: point i is ((i + 1/2) / N, radical inverse of i) (Hammersley),
// rotated (Cranley-Patterson) by `shift`.
vec2 hdSetPoint(int i, int count, vec2 shift) {
  return fract(vec2((float(i) + 0.5) / float(count), float(bitfieldReverse(uint(i))) * 2.3283064365386963e-10) + shift);
}
// Point j of the two-dimensional Sobol sequence, a (0,2)-sequence in base 2: x the radical
// inverse of j, y its second dimension, whose generator matrix is Pascal's triangle mod 2:
// bit r of y (from the top) is the parity of the bits c of j with C(c, r) odd, that is (Lucas)
// with r a subset of c, the superset-parity transform of j's bits, five shift-and-xor steps
// without branches. Every block of 2^m consecutive points from a multiple of 2^m is a
// (0,m,2)-net, one point in each of the unit square's elementary intervals of area 2^-m, and
// so is any run of such blocks.
vec2 hdSobol2(uint j) {
  uint z = j;
  z ^= (z >> 1) & 0x55555555u;
  z ^= (z >> 2) & 0x33333333u;
  z ^= (z >> 4) & 0x0F0F0F0Fu;
  z ^= (z >> 8) & 0x00FF00FFu;
  z ^= (z >> 16) & 0x0000FFFFu;
  return vec2(float(bitfieldReverse(j)), float(bitfieldReverse(z))) * 2.3283064365386963e-10;
}
// A pixel's sample sets. Shaded once per pixel, the centred Hammersley set of `count`
// points. Shaded per sample (S sample frames, glSampleFrames.cpp: u_sampleShare is the
// frame's index s, u_sampleShares S), sample s takes the s-th block of `count` consecutive
// points of hdSobol2: each sample's share is a net of its own (for a power-of-two count)
// that covers the whole lobe, and the S shares together are the net of N S points, so the
// pixel averages N S stratified samples for the cost of N (read at the mip that N S samples
// call for). The shares used to be rotations of the Hammersley set by the R2 sequence's step,
// which are no net together (the rough metals as rendered: 1.65/255, against 1.37 now and
// 1.10 for one set of 128 shaded per pixel); interleaved subsets of one set are strips, not
// nets (each share sees part of the lobe). Alone, a Sobol block of 32 is a worse quadrature
// than the Hammersley set (the iridescent film in a uniform environment 1.0058 against
// 1.0009), hence the two. hdSampleShares returns S and sets this sample's share.
#ifdef HD_PER_SAMPLE
uniform int u_sampleShare, u_sampleShares;
#endif
int hdSampleShares(out int share) {
#ifdef HD_PER_SAMPLE
  share = u_sampleShare;
  return max(u_sampleShares, 1);
#else
  share = 0;
  return 1;
#endif
}
// Point i of share `share` of `shares`, each of `count` points, centred in its cell of the
// N S grid.
vec2 hdSharePoint(int i, int count, int share, int shares) {
  if (shares == 1) return hdSetPoint(i, count, vec2(0.0, 0.5 / float(count)));
  return hdSobol2(uint(share * count + i)) + 0.5 / float(count * shares);
}
// The fast path's specular environment term, per pixel: the GGX lobe for the true view,
// integrated by filtered importance sampling (Colbert and Krivanek 2007) of the energy-exact
// source cube (the environment less its lights): N visible-normal samples on a fixed
// Hammersley set in the frame of the view, each read from the source mip whose texel solid
// angle matches the sample's, 1 / (N pdf). Returns (x, y) with the lobe's response to F0
// equal to F0 x + y (Schlick: F = F0 (1 - s5) + s5, s5 = (1 - V.H)^5), so one pass serves the
// metal and the dielectric lobes. Each is a ratio estimate: the weighted mean radiance of the
// samples (weights G2/G1 (1 - s5) and G2/G1 s5) times the exact energy of that part, the
// split-sum table's A and B; a uniform environment is exact at any sample count, and only
// the lobe's shape is left to the samples.
uniform samplerCube u_envSource;
uniform float u_envSourceSize;
uniform float u_envSourceLevels;
uniform int u_envSpecularSamples;    // 0: the split sum
// How much of a lobe the samples carry rather than the mirror image: linear in alpha up to
// the alpha whose lobe spans one source texel, (pi / 2) / size, where the cube stops
// resolving it (the lights carry the rest of their part: hdEnvLightTake, hdEnvExtendedLightShare).
float hdEnvSampledWeight(float roughness) {
  return clamp(roughness * roughness * u_envSourceSize / (0.5 * HD_PI), 0.0, 1.0);
}
// The extended lights (panels, windows: environment.h) are points a narrow lobe would see as
// blobs: of their specular, the lights carry the share hdEnvExtendedLightShare(alpha) (0 up
// to u_envExtendedShare.x, 1 from .y, linear between) and the samples the rest, reading their
// luminance from the source cube's A (u_envExtendedColor: their RGB per unit of it).
uniform vec3 u_envExtendedColor;
uniform vec2 u_envExtendedShare;
float hdEnvExtendedLightShare(float alpha) {
  return clamp((alpha - u_envExtendedShare.x) / max(u_envExtendedShare.y - u_envExtendedShare.x, 1e-6), 0.0, 1.0);
}
// A lobe the lights leave the extended ones to (hdEnvExtendedLightShare 0: alpha up to
// u_envExtendedShare.x, 0.01; 1.001 because roughness 0.1 squared in float is over 0.01) is
// left whole to the image as it sees it (hdEnvLobeImage), not sampled from the source cube:
// the cube, box-splatted from the image and read bilinearly, blurs such a lobe by its own
// width. Session 31 sampled it from the image instead; on a CPU rasterizer a SIMD block
// holding both kinds of pixel then ran both loops (DamagedHelmet, whose roughness texture is
// a quarter at most 0.1: +0.12 s), and a warehouse window's glints made those samples' means
// 1.5-1.9 % high, where the grid's are within 0.4 %.
bool hdEnvNarrowLobe(float alpha) { return alpha > 0.0 && alpha <= 1.001 * u_envExtendedShare.x; }
// The image less its compact lights' texels in direction l (world), for a sample standing for
// the solid angle 1 / (total pdf): read at the level whose texel at the equator spans that
// angle. An equirect's texels narrow toward the poles in azimuth only, so the level follows
// their height, not their solid angle (by solid angle a studio's ceiling panels near the zenith
// were read blurred: its metal r0.10 2.68/255 against 2.04).
vec3 hdEnvImageSky(vec3 l, float total, float pdf) {
  ivec2 size = textureSize(u_envEquirect, 0);
  float perTexel = float(size.x) * float(size.y) / (2.0 * HD_PI * HD_PI);  // 1 / an equator texel's solid angle
  vec4 m = textureLod(u_envEquirect, hdEquirectUv(u_envRotation * l), max(0.5 * log2(max(perTexel / (total * pdf), 1e-30)), 0.0));
  return m.rgb * (1.0 - hdEnvCompactShare(m));
}
// The frame of the view about n (t along v's tangential part, b = n x t) and the view in it,
// ve = (sin, 0, cos); returns the view's cosine, at least 1e-4.
float hdViewFrame(vec3 n, vec3 v, float NdotV, out vec3 t, out vec3 b, out vec3 ve) {
  vec3 tv = v - n * dot(n, v);
  float tl = dot(tv, tv);
  t = tl > 1e-10 ? tv * inversesqrt(tl) : normalize(cross(abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0), n));
  b = cross(n, t);
  float nv = max(NdotV, 1e-4);
  ve = vec3(sqrt(max(0.0, 1.0 - nv * nv)), 0.0, nv);
  return nv;
}
// One sample of hdEnvSpecularSampled's lobe (xi: its point of the set), added to the sums
// (xw: the F0 part's weighted radiance and weight, yw: the Schlick part's), its light read from
// the source cube.
#ifdef HD_IRIDESCENCE
#define HD_IRID_SUMS , vec3 irid, vec3 f0, float specularWeight, vec3 baseColor, inout vec3 id, inout vec3 im
#else
#define HD_IRID_SUMS
#endif
void hdEnvLobeSampleAdd(vec2 xi, vec3 n, vec3 t, vec3 b, vec3 ve, float nv, float at, float a, bool anisotropic, float lambdaV,
                        float base, vec3 extended, vec3 sheen, inout vec4 xw, inout vec4 yw HD_IRID_SUMS) {
  vec3 he = hdSampleVndfLocal2(ve, vec2(at, a), xi);
  float VdotH = dot(ve, he);
  vec3 le = 2.0 * VdotH * he - ve;
  if (le.z <= 0.0 || VdotH <= 0.0) return;
  // pdf(l) = D(h) G1(v) / (4 N.V) = D(h) / (2 lambdaV)
  float pdf = (anisotropic ? hdBrdfDAnisotropic(he.z, he.x, he.y, at, a) : hdBrdfD(he.z, a)) / (2.0 * lambdaV);
  vec3 l = t * le.x + b * le.y + n * le.z;
  float lod = clamp(0.5 * (base - log2(max(pdf, 1e-30))), 0.0, u_envSourceLevels - 1.0);
  vec4 texel = textureLod(u_envSource, u_envRotation * l, lod);
  vec3 radiance = texel.rgb + texel.a * extended;
#ifdef HD_SHEEN
  if (sheen.x > 0.0) radiance *= max(0.0, 1.0 - sheen.x * max(sheen.y, hdSheenTable(le.z, sheen.z).r));
#endif
  // G2 / G1(v) = 4 N.L N.V V / G1(v) = 2 N.L V lambdaV
  float w = 2.0 * le.z * (anisotropic ? hdBrdfVAnisotropic(le.z, ve.z, ve.x, ve.y, le.x, le.y, at, a) : hdBrdfV(le.z, nv, a)) * lambdaV;
  float s5 = hdPow5(1.0 - VdotH);
  xw += vec4(radiance, 1.0) * (w * (1.0 - s5));
  yw += vec4(radiance, 1.0) * (w * s5);
#ifdef HD_IRIDESCENCE
  if (irid.x > 0.0) {
    id += radiance * w * hdDielectricFresnel(VdotH, f0, specularWeight, irid);
    im += radiance * w * mix(baseColor + (1.0 - baseColor) * s5, hdIridescentFresnel(irid.y, baseColor, irid.z, VdotH), irid.x);
  }
#endif
}
// `sheen` (KHR_materials_sheen over the lobe: max sheen color, E(N.V), sheen roughness) scales
// each sample by the base layer's albedo scaling for its direction.
// KHR_materials_iridescence (programs with HD_IRIDESCENCE; `irid` as hdBrdf's, strength 0
// skips it): the film's reflectance is no linear function of F0, so the same samples also
// weigh each direction by the dielectric's and the metal's Fresnel at its own V.H, returned as
// ratio estimates against the lobe's whole energy A + B: `id` and `im`.
#ifdef HD_IRIDESCENCE
#define HD_IRID_PARAMS , vec3 irid, vec3 f0, float specularWeight, vec3 baseColor, out vec3 id, out vec3 im
#define HD_IRID_ARGS(irid, f0, w, base, id, im) , irid, f0, w, base, id, im
#else
#define HD_IRID_PARAMS
#define HD_IRID_ARGS(irid, f0, w, base, id, im)
#endif
// `aniso` (KHR_materials_anisotropy: the direction ta, orthogonal to n, and its alpha; w <=
// alpha: isotropic) samples the anisotropic lobe in the frame (ta, n x ta, n) instead, each
// sample weighted by its own G2 / G1: an unbiased estimate (the table's A and B are the
// isotropic lobe's, so the ratio estimates do not apply).
void hdEnvSpecularSampled(vec3 n, vec3 v, float NdotV, float alpha, vec2 ab, vec3 sheen, vec4 aniso, out vec3 x, out vec3 y HD_IRID_PARAMS) {
  x = vec3(0.0); y = vec3(0.0);
#ifdef HD_IRIDESCENCE
  id = vec3(0.0); im = vec3(0.0);
#endif
  vec3 t, b, ve;
  float nv = hdViewFrame(n, v, NdotV, t, b, ve);
  float a = max(alpha, 1e-4), a2 = a * a;
  float lambdaV = nv + sqrt(a2 + (1.0 - a2) * nv * nv);  // 2 N.V / G1(v)
  bool anisotropic = aniso.w > a;
  float at = max(aniso.w, a);
  if (anisotropic) {
    t = aniso.xyz;
    b = cross(n, t);
    ve = vec3(dot(v, t), dot(v, b), nv);
    ve = normalize(ve);
    lambdaV = ve.z + length(vec3(at * ve.x, a * ve.y, ve.z));
  }
  int count = u_envSpecularSamples;
  int share;
  int shares = hdSampleShares(share), total = count * shares;
  // log2 of 1 / (N texel solid angle); a sample's lod is half log2 of its solid angle over a texel's.
  float base = log2(6.0 * u_envSourceSize * u_envSourceSize / (4.0 * HD_PI * float(total)));
  vec3 extended = (1.0 - hdEnvExtendedLightShare(at)) * u_envExtendedColor;  // the lights use the wider alpha too
  // A narrow lobe takes no samples (hdEnvNarrowLobe): the caller gives it to the image whole.
  if (hdEnvNarrowLobe(at)) count = 0;
  vec4 xw = vec4(0.0), yw = vec4(0.0);
  for (int i = 0; i < count; ++i) {
    hdEnvLobeSampleAdd(hdSharePoint(i, count, share, shares), n, t, b, ve, nv, at, a, anisotropic, lambdaV, base, extended,
                       sheen, xw, yw HD_IRID_ARGS(irid, f0, specularWeight, baseColor, id, im));
  }
  x = xw.rgb;
  y = yw.rgb;
  float wx = xw.a, wy = yw.a;
  if (anisotropic) {
    // Ratio estimates as below, with the lobe's energy (no table holds the anisotropic one)
    // from four times as many samples of the same lobe, without texture reads, on the
    // unshifted set: in a uniform environment the answer is that energy estimate.
    int m = 4 * count;
    float ex = 0.0, ey = 0.0;
    for (int j = 0; j < m; ++j) {
      vec2 xi = hdSetPoint(j, m, vec2(0.0));
      vec3 he = hdSampleVndfLocal2(ve, vec2(at, a), xi);
      float VdotH = dot(ve, he);
      vec3 le = 2.0 * VdotH * he - ve;
      if (le.z <= 0.0 || VdotH <= 0.0) continue;
      float w = 2.0 * le.z * hdBrdfVAnisotropic(le.z, ve.z, ve.x, ve.y, le.x, le.y, at, a) * lambdaV;
      float s5 = hdPow5(1.0 - VdotH);
      ex += w * (1.0 - s5);
      ey += w * s5;
    }
    ex /= float(m);
    ey /= float(m);
#ifdef HD_IRIDESCENCE
    float e = u_envIntensity * (ex + ey) / max(wx + wy, 1e-20);
    id *= e;
    im *= e;
#endif
    x *= u_envIntensity * ex / max(wx, 1e-20);
    y *= u_envIntensity * ey / max(wy, 1e-20);
    return;
  }
#ifdef HD_IRIDESCENCE
  float e = u_envIntensity * (ab.x + ab.y) / max(wx + wy, 1e-20);
  id *= e;
  im *= e;
#endif
  // Ratio estimates: the lobe's mean radiance from the samples, its energy from the table
  // (A, B), so a uniform environment is exact whatever the sample count.
  x *= u_envIntensity * ab.x / max(wx, 1e-20);
  y *= u_envIntensity * ab.y / max(wy, 1e-20);
}

// The tail of a narrow lobe beyond the core a grid of half vectors covers (hdEnvLobeImage):
// GGX's slope density falls only as alpha^2 / |s|^4, so a lobe of alpha 0.0025 still sends a
// seventh of its energy beyond the grid's 3.5 alpha, where a window a few degrees from the
// mirror direction lights it (warehouse's metal r0.05, as rendered: 0.98 -> 0.61/255 with the
// tail alone; the pixels beside its windows read half of exact without it).
// HD_GLINT_TAIL_SAMPLES slopes from the GGX density restricted to |s| > rc (mass
// alpha^2 / (alpha^2 + rc^2)), about n in the frame (t, b), each read from the image less its
// compact lights (hdEnvImageSky; the lights give their own tail, hdSpreadTail) and weighted
// by the rest of the lobe's integrand, G2 V.H / (N.V cos theta_h) (1 at the lobe's centre). Returns the weighted sum over the samples, per
// unit of the tail's mass; `weight` the sum of the weights. MSAA samples take shares of one
// sequence, as hdEnvSpecularSampled does.
const int HD_GLINT_TAIL_SAMPLES = 32;
vec3 hdEnvLobeTail(vec3 n, vec3 v, vec3 t, vec3 b, float alpha, float rc, out float weight) {
  vec3 sum = vec3(0.0);
  weight = 0.0;
  float a2 = alpha * alpha;
  float nv = max(dot(n, v), 1e-4);
  float from = rc * rc / (a2 + rc * rc), mass = 1.0 - from;
  int share;
  int shares = hdSampleShares(share), total = HD_GLINT_TAIL_SAMPLES * shares;
  for (int i = 0; i < HD_GLINT_TAIL_SAMPLES; ++i) {
    vec2 xi = hdSharePoint(i, HD_GLINT_TAIL_SAMPLES, share, shares);
    float u = min(from + mass * xi.x, 0.999999);
    float sl = alpha * sqrt(u / (1.0 - u)), phi = 2.0 * HD_PI * xi.y;
    vec3 h = normalize(n + sl * (cos(phi) * t + sin(phi) * b));
    float VdotH = dot(v, h);
    vec3 l = 2.0 * VdotH * h - v;
    float nl = dot(n, l);
    if (nl <= 0.0 || VdotH <= 0.0) continue;
    float cosH = dot(n, h);
    // pdf(l) = D(h) cos theta_h / (4 mass V.H): the restricted density over half vectors,
    // D cos theta_h / mass, through dl = 4 V.H dh.
    float pdf = hdBrdfD(cosH, alpha) * cosH / (4.0 * mass * VdotH);
    float w = 4.0 * nl * nv * hdBrdfV(nl, nv, alpha) * VdotH / (nv * cosH);
    sum += w * hdEnvImageSky(l, float(total), pdf);
    weight += w;
  }
  sum /= float(HD_GLINT_TAIL_SAMPLES);
  weight /= float(HD_GLINT_TAIL_SAMPLES);
  return sum;
}
// The image as a narrow lobe of alpha `alpha` about n sees it from v (world), in two parts:
// `skyWeight` times the image without the compact lights' texels, plus their own texels times
// hdEnvCompactImageShare. Each is the lobe's mean over a grid of half vectors (HD_GLINT_GRID^2,
// spaced 5 alpha / HD_GLINT_GRID in slope about n, each read at the mip of its spacing and
// weighted by the GGX slope density there): a lookup at the mirror direction alone misses the
// bright texels the lobe's core reaches (a sun's halo beside a dark sky), and where the lobe is
// as narrow as the compact lights their shape is what it shows, which a light's radially even
// lobe has not. The grid covers the lobe's core, slopes up to HD_GLINT_CORE alpha; the sky's
// part beyond it is the lobe's tail, sampled (hdEnvLobeTail; the compact lights give their own
// tail, hdSpreadTail). Each sample frame (hdSampleShares) moves the grid by its own fraction of
// a cell, so that the frames of a pixel sum a finer grid than any one of them reads. A lobe
// narrower than a tenth of a texel reads the mirror direction only for its core.
// Measured as rendered (4x) for the lobes hdEnvNarrowLobe gives it whole (session 32): 5^2 ->
// 7^2 points royal_esplanade's metal r0.10 1.29 -> 0.85/255, the moving grid its mean 0.9867
// -> 0.9877 (the sun's glint, 40 % of the light at 12 of 380 pixels, still read short).
const int HD_GLINT_GRID = 7;
const float HD_GLINT_CORE = 3.5355;  // the grid's corners, 2.5 sqrt(2): its cells reach 2.5 alpha along each axis
vec3 hdEnvLobeImage(vec3 n, vec3 v, float alpha, float skyWeight) {
  float compactWeight = hdEnvCompactImageShare(alpha);
  if (skyWeight <= 0.0 && compactWeight <= 0.0) return vec3(0.0);
  float rows = float(textureSize(u_envEquirect, 0).y);
  float step = alpha * 5.0 / float(HD_GLINT_GRID);
  float texels = 2.0 * step * rows / HD_PI;
  vec3 r = reflect(-v, n);
  float mid = 0.5 * float(HD_GLINT_GRID - 1);
  if (skyWeight <= 0.0) {
    // Only the compact lights: none of them within the grid's reach, nothing to add.
    float reach = log2(max(2.0 * (mid + 1.0) * texels, 1.0));
    if (textureLod(u_envEquirect, hdEquirectUv(u_envRotation * r), reach + 1.0).a <= 0.0) return vec3(0.0);
  }
  int grid = texels < 0.1 ? 1 : HD_GLINT_GRID;
  if (grid == 1) mid = 0.0;
  float lod = log2(max(texels, 1.0));
  vec3 t = normalize(cross(abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0), n));
  vec3 b = cross(n, t);
  vec3 sky = vec3(0.0), compact = vec3(0.0);
  float weight = 0.0;
  float core = HD_GLINT_CORE * alpha;
  int share;
  hdSampleShares(share);
  vec2 offset = grid > 1 ? fract(float(share) * vec2(0.7548776662, 0.5698402910) + 0.5) - 0.5 : vec2(0.0);
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      vec2 sl = (vec2(float(i), float(j)) - mid + offset) * step;
      vec3 l = reflect(-v, normalize(n + sl.x * t + sl.y * b));
      if (dot(n, l) <= 0.0 && grid > 1) continue;
      float q = grid > 1 ? 1.0 + dot(sl, sl) / (alpha * alpha) : 1.0;
      float w = 1.0 / (q * q);
      vec4 m = textureLod(u_envEquirect, hdEquirectUv(u_envRotation * l), lod);
      vec3 c = m.rgb * hdEnvCompactShare(m);
      compact += w * c;
      sky += w * (m.rgb - c);
      weight += w;
    }
  }
  if (weight <= 0.0) return vec3(0.0);
  sky /= weight;
  compact /= weight;
  if (skyWeight > 0.0) {
    // The core holds 1 - tail of the lobe's mass (its own weight about 1); the tail's samples
    // their weighted share of the rest.
    float tail = alpha * alpha / (alpha * alpha + core * core), tailWeight;
    vec3 tailSum = hdEnvLobeTail(n, v, t, b, alpha, core, tailWeight);
    sky = ((1.0 - tail) * sky + tail * tailSum) / max((1.0 - tail) + tail * tailWeight, 1e-6);
  }
  return skyWeight * sky + compactWeight * compact;
}

#ifdef HD_IRIDESCENCE
// What the film adds to the dielectric diffuse lobe's Fresnel loss in the environment: the
// cosine-weighted mean over the hemisphere of max(Fd(V.H)) - w max(Fr(V.H)) (hdDielectricFresnel
// less its Schlick part, whose mean the table's T gives exactly), over 16 fixed directions in
// the frame of the view (no texture reads: the loss does not depend on the environment).
const int HD_IRID_DIFFUSE_SAMPLES = 16;
float hdIridescentDiffuseExcess(float NdotV, vec3 f0, float specularWeight, vec3 irid) {
  float nv = max(NdotV, 1e-4);
  vec3 ve = vec3(sqrt(max(0.0, 1.0 - nv * nv)), 0.0, nv);
  float f0max = hdMax3(f0), sum = 0.0;
  for (int i = 0; i < HD_IRID_DIFFUSE_SAMPLES; ++i) {
    vec2 xi = hdSetPoint(i, HD_IRID_DIFFUSE_SAMPLES, vec2(0.0));
    float sinT = sqrt(xi.x), phi = 2.0 * HD_PI * xi.y;
    vec3 le = vec3(sinT * cos(phi), sinT * sin(phi), sqrt(max(0.0, 1.0 - xi.x)));
    float VdotH = clamp(dot(ve, normalize(le + ve)), 0.0, 1.0);
    sum += hdMax3(hdDielectricFresnel(VdotH, f0, specularWeight, irid)) -
           specularWeight * (f0max + (1.0 - f0max) * hdPow5(1.0 - VdotH));
  }
  return sum / float(HD_IRID_DIFFUSE_SAMPLES);
}
#endif

#ifdef HD_SHEEN
// The sheen lobe's environment term, per shaded point: HD_SHEEN_SAMPLES directions uniform
// over the hemisphere (the Charlie lobe is wide and lies toward grazing directions, where a
// cosine or visible-normal set is thin), read from the source cube at the mip of their solid
// angle, as a ratio estimate: the samples' D V N.L-weighted mean radiance times the lobe's
// exact albedo E(N.V) from the table, so a uniform environment is exact at any count. MSAA
// samples take shares of one sequence, as hdEnvSpecularSampled does. The same samples give
// `baseKeep`: what the base under the sheen keeps of the light they see, 1 - m max(E(N.V),
// E(N.L)) per direction (m = max sheen color) weighted by N.L and the radiance, against the
// same weighting in a uniform light, per channel; the caller's cosine-weighted mean (the
// table's G) times it is the light-weighted mean, and exactly G in a uniform environment.
// (G alone put the velvet spheres under city 2.2-2.5 % bright; 64 samples, 32 until session 30:
// at 32, 4x as rendered, city's velvet r0.80 read 1.0102 of exact, at 64 1.0087.)
const int HD_SHEEN_SAMPLES = 64;
vec3 hdEnvSheenSampled(vec3 n, vec3 v, float NdotV, float sheenRoughness, float E, float m, out vec3 baseKeep) {
  vec3 t, b, ve;
  float nv = hdViewFrame(n, v, NdotV, t, b, ve);
  float a = hdSheenAlpha(sheenRoughness);
  int share;
  int shares = hdSampleShares(share);
  // Each sample covers 2 pi / (N S) of solid angle: the mip whose texels are that large.
  float lod = clamp(0.5 * log2(6.0 * u_envSourceSize * u_envSourceSize / (2.0 * float(HD_SHEEN_SAMPLES * shares))) - 1.0,
                    0.0, u_envSourceLevels - 1.0);
  vec3 sum = vec3(0.0), lit = vec3(0.0), litKept = vec3(0.0);
  float wsum = 0.0, cosines = 0.0, cosinesKept = 0.0;
  for (int i = 0; i < HD_SHEEN_SAMPLES; ++i) {
    vec2 xi = hdSharePoint(i, HD_SHEEN_SAMPLES, share, shares);
    float cosT = xi.x, sinT = sqrt(max(0.0, 1.0 - cosT * cosT)), phi = 2.0 * HD_PI * xi.y;
    vec3 le = vec3(sinT * cos(phi), sinT * sin(phi), cosT);
    vec3 he = normalize(le + ve);
    vec3 l = t * le.x + b * le.y + n * le.z;
    vec3 radiance = textureLod(u_envSource, u_envRotation * l, lod).rgb;
    // What the base keeps of this direction's light, against its cosine-weighted mean.
    float keep = max(0.0, 1.0 - m * max(E, hdSheenTable(le.z, sheenRoughness).r)) * le.z;
    lit += radiance * le.z;
    litKept += radiance * keep;
    cosines += le.z;
    cosinesKept += keep;
    float w = min(hdSheenD(he.z, a) * hdSheenV(le.z, nv, a), HD_BIG) * le.z;
    if (!(w > 0.0)) continue;
    sum += radiance * w;
    wsum += w;
  }
  baseKeep = vec3(1.0);
  if (cosinesKept > 0.0) {
    for (int c = 0; c < 3; ++c) {
      if (lit[c] > 0.0) baseKeep[c] = (litKept[c] / lit[c]) * (cosines / cosinesKept);
    }
  }
  return wsum > 0.0 ? u_envIntensity * E * sum / wsum : E * hdEnvironmentIrradiance(n);
}
#endif

)GLSL";
}

}  // namespace hdgltf::gl

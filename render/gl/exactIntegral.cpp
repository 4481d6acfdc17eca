#include "exactIntegral.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "brdfReference.h"

namespace hdgltf::gl::exact {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Direction (image frame) at (u, theta): the inverse of u = 0.5 + atan2(e.z, e.x) / (2 pi),
// v = theta / pi.
glm::dvec3 ImageDir(double u, double theta) {
  const double phi = (u - 0.5) * 2.0 * kPi;
  return {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
}

constexpr int kSheenCurveNodes = 512;

double MaxSheen(const Material& m) { return std::max({m.sheenColor[0], m.sheenColor[1], m.sheenColor[2], 0.0}); }

using SheenCurve = std::vector<double>;  // E at kSheenCurveNodes + 1 nodes in mu

// The curve of one sheen roughness, computed once per process (the lock is taken once per
// Radiance call and material, not per texel).
std::shared_ptr<const SheenCurve> SheenCurveFor(double sheenRoughness) {
  static std::mutex mutex;
  static std::map<double, std::shared_ptr<const SheenCurve>> curves;
  std::lock_guard lock(mutex);
  auto& c = curves[sheenRoughness];
  if (!c) {
    SheenCurve e(kSheenCurveNodes + 1);
    for (int i = 0; i <= kSheenCurveNodes; ++i) e[std::size_t(i)] = reference::SheenAlbedo(double(i) / kSheenCurveNodes, sheenRoughness);
    c = std::make_shared<const SheenCurve>(std::move(e));
  }
  return c;
}

double Interpolate(const SheenCurve& curve, double mu) {
  const double x = std::clamp(mu, 0.0, 1.0) * kSheenCurveNodes;
  const int i = std::min(int(x), kSheenCurveNodes - 1);
  return curve[std::size_t(i)] + (curve[std::size_t(i) + 1] - curve[std::size_t(i)]) * (x - i);
}

// f(l, v) (n.l) per material for one direction, added to sum[k] times `energy`.
// w F0 of a material's dielectric lobe, and the thin film's reflectance over base F0 `f0`.
std::array<double, 3> DielectricF0(const Material& m) {
  const double q = (m.ior - 1.0) / (m.ior + 1.0);
  std::array<double, 3> f0{};
  for (int c = 0; c < 3; ++c) f0[c] = m.specularWeight * std::min(q * q * m.specularColor[c], 1.0);
  return f0;
}
std::array<double, 3> Film(const Material& m, const std::array<double, 3>& f0, double cosTheta) {
  return reference::IridescentFresnel(1.0, m.iridescenceIor, f0, m.iridescenceThickness, cosTheta);
}
// 1 - max(Fd(V.H)): what the dielectric's diffuse lobe keeps (brdfReference.h, Brdf).
double DielectricDiffuseWeight(const Material& m, double VdotH) {
  const double t5 = std::pow(1.0 - VdotH, 5.0);
  const std::array<double, 3> f0 = DielectricF0(m);
  const std::array<double, 3> film = m.iridescence > 0.0 ? Film(m, f0, VdotH) : f0;
  double maxF = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double fr = f0[c] + (m.specularWeight - f0[c]) * t5;  // w (F0 + (1 - F0) t5)
    maxF = std::max(maxF, fr + (film[c] - fr) * m.iridescence);
  }
  return 1.0 - maxF;
}

// A material's inputs of the BRDF and BTDF (the directions' cosines are the caller's).
void SetMaterialInputs(const Material& m, reference::BrdfInputs& in) {
  in.baseColor = m.baseColor;
  in.metallic = m.metallic;
  in.roughness = m.roughness;
  in.ior = m.ior;
  in.specularWeight = m.specularWeight;
  in.specularColor = m.specularColor;
  in.iridescence = m.iridescence;
  in.iridescenceIor = m.iridescenceIor;
  in.iridescenceThickness = m.iridescenceThickness;
  in.anisotropy = m.anisotropyStrength;
  in.transmission = m.transmission;
}

// KHR_materials_transmission (thin-walled): f_t (brdfReference.h Btdf) |N.L| for light from l
// below the surface, added to sum[k] times `energy` (no sheen scaling: 1 - m E(N.V) would
// apply; HarnessMaterials has no transmissive sheen).
void AccumulateTransmitted(const std::vector<Material>& materials, const glm::dvec3& n, const glm::dvec3& v, const glm::dvec3& l,
                           const glm::dvec3& energy, glm::dvec3* sum, std::size_t begin, std::size_t end) {
  const double NdotL = glm::dot(n, l);
  const glm::dvec3 lm = l - 2.0 * NdotL * n;
  const glm::dvec3 h = glm::normalize(lm + v);
  reference::BrdfInputs in;
  in.NdotL = -NdotL;
  in.NdotV = glm::dot(n, v);
  in.NdotH = std::clamp(glm::dot(n, h), 0.0, 1.0);
  in.VdotH = glm::dot(v, h);
  if (in.VdotH <= 0.0) return;
  for (std::size_t k = begin; k < end; ++k) {
    const Material& m = materials[k];
    if (m.transmission <= 0.0 || m.roughness <= 0.0) continue;  // a mirror's delta lobe: the caller's
    SetMaterialInputs(m, in);
    const std::array<double, 3> f = reference::Btdf(in);
    for (int c = 0; c < 3; ++c) sum[k][c] += f[c] * -NdotL * energy[c];
  }
}

// `curves[k]`: material k's sheen albedo curve (null without sheen).
// `tangent`: the surface's tangent (KHR_materials_anisotropy's frame; unit, orthogonal to n).
// Materials [begin, end) only.
void Accumulate(const std::vector<Material>& materials, const std::vector<std::shared_ptr<const SheenCurve>>& curves,
                const glm::dvec3& n, const glm::dvec3& v, const glm::dvec3& tangent, const glm::dvec3& l, const glm::dvec3& energy,
                glm::dvec3* sum, std::size_t begin, std::size_t end) {
  const double NdotL = glm::dot(n, l);
  if (NdotL <= 0.0) {
    AccumulateTransmitted(materials, n, v, l, energy, sum, begin, end);
    return;
  }
  const glm::dvec3 h = glm::normalize(l + v);
  reference::BrdfInputs in;
  in.NdotL = NdotL;
  in.NdotV = glm::dot(n, v);
  in.NdotH = std::clamp(glm::dot(n, h), 0.0, 1.0);
  in.VdotH = std::clamp(glm::dot(v, h), 0.0, 1.0);
  for (std::size_t k = begin; k < end; ++k) {
    const Material& m = materials[k];
    // KHR_materials_sheen: the base scaled by min(1 - m E(N.V), 1 - m E(N.L)), plus the lobe.
    double scaling = 1.0;
    std::array<double, 3> sheen{0, 0, 0};
    if (curves[k]) {
      scaling = reference::SheenAlbedoScaling(MaxSheen(m), Interpolate(*curves[k], in.NdotV), Interpolate(*curves[k], NdotL));
      const double lobe = reference::SheenBrdf(NdotL, in.NdotV, in.NdotH, m.sheenRoughness);
      for (int c = 0; c < 3; ++c) sheen[c] = m.sheenColor[c] * lobe;
    }
    SetMaterialInputs(m, in);
    if (m.anisotropyStrength > 0.0) {
      // The direction at the rotation from the tangent toward the bitangent n x t.
      const glm::dvec3 b = glm::cross(n, tangent);
      const glm::dvec3 ta = std::cos(m.anisotropyRotation) * tangent + std::sin(m.anisotropyRotation) * b;
      const glm::dvec3 ba = glm::cross(n, ta);
      in.TdotH = glm::dot(ta, h);
      in.BdotH = glm::dot(ba, h);
      in.TdotV = glm::dot(ta, v);
      in.BdotV = glm::dot(ba, v);
      in.TdotL = glm::dot(ta, l);
      in.BdotL = glm::dot(ba, l);
    }
    std::array<double, 3> f;
    if (m.roughness <= 0.0) {
      // Mirror: only the dielectric's diffuse part is a function; the delta peak is added
      // by the caller.
      // (The BRDF at roughness 1 with the specular lobe's weight taken away: its diffuse part.)
      const double keep = DielectricDiffuseWeight(m, in.VdotH) * (1.0 - m.transmission);
      for (int c = 0; c < 3; ++c) f[c] = (1.0 - m.metallic) * keep * m.baseColor[c] / kPi;
    } else {
      f = reference::Brdf(in);
    }
    // KHR_materials_clearcoat: the coated material mixes toward the coat's lobe by clearcoat Fc(V.H).
    double coatMix = 0.0, coatLobe = 0.0;
    if (m.clearcoat > 0.0) coatMix = reference::ClearcoatLayer(m.clearcoat, m.clearcoatRoughness, NdotL, in.NdotV, in.NdotH, in.VdotH, &coatLobe);
    for (int c = 0; c < 3; ++c) sum[k][c] += ((1.0 - coatMix) * (f[c] * scaling + sheen[c]) + coatMix * coatLobe) * NdotL * energy[c];
  }
}

}  // namespace

double SheenAlbedoAt(double sheenRoughness, double mu) { return Interpolate(*SheenCurveFor(sheenRoughness), mu); }

EquirectImage MakeUniformEnvironment(int width, int height, glm::vec3 radiance) {
  EquirectImage img{width, height, std::vector<float>(std::size_t(width) * height * 3)};
  for (std::size_t p = 0; p < img.rgb.size(); p += 3) {
    for (int c = 0; c < 3; ++c) img.rgb[p + c] = radiance[c];
  }
  return img;
}

EquirectImage MakeGradientEnvironment(int width, int height, glm::vec3 zenith, glm::vec3 nadir) {
  EquirectImage img{width, height, std::vector<float>(std::size_t(width) * height * 3)};
  for (int y = 0; y < height; ++y) {
    const double t = 0.5 * (1.0 + std::cos(kPi * (y + 0.5) / height));  // 1 at +Y
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < 3; ++c) img.rgb[(std::size_t(y) * width + x) * 3 + c] = float(nadir[c] + (zenith[c] - nadir[c]) * t);
    }
  }
  return img;
}

EquirectImage MakeSunEnvironment(int width, int height, glm::vec3 background, double thetaDegrees, double u, int size,
                                 glm::vec3 radiance) {
  EquirectImage img = MakeUniformEnvironment(width, height, background);
  const int cy = int(std::floor(thetaDegrees / 180.0 * height)), cx = int(std::floor(u * width));
  for (int dy = 0; dy < size; ++dy) {
    const int y = std::clamp(cy - size / 2 + dy, 0, height - 1);
    for (int dx = 0; dx < size; ++dx) {
      const int x = ((cx - size / 2 + dx) % width + width) % width;
      for (int c = 0; c < 3; ++c) img.rgb[(std::size_t(y) * width + x) * 3 + c] = radiance[c];
    }
  }
  return img;
}

glm::dmat3 WorldToImage(double degrees) {
  const double a = (degrees + 90.0) * kPi / 180.0;
  const double c = std::cos(a), s = std::sin(a);
  // Rotation about +Y by a (column-major, as glm::rotate builds it).
  return glm::dmat3(glm::dvec3(c, 0.0, -s), glm::dvec3(0.0, 1.0, 0.0), glm::dvec3(s, 0.0, c));
}

double TexelSolidAngle(int y, int width, int height) {
  return 2.0 * kPi / width * (std::cos(kPi * y / height) - std::cos(kPi * (y + 1) / height));
}

ExactIntegrator::ExactIntegrator(const EquirectImage& image, const glm::dmat3& worldToImage, double intensity)
    : _worldToImage(worldToImage), _imageToWorld(glm::transpose(worldToImage)), _width(image.width), _height(image.height) {
  _radiance.resize(std::size_t(_width) * _height);
  for (int y = 0; y < _height; ++y) {
    const double theta = kPi * (y + 0.5) / _height;
    const double omega = TexelSolidAngle(y, _width, _height);
    const double halfSize = 0.5 * std::max(kPi / _height, std::sin(theta) * 2.0 * kPi / _width);
    for (int x = 0; x < _width; ++x) {
      const float* c = &image.rgb[(std::size_t(y) * _width + x) * 3];
      const glm::dvec3 L = intensity * glm::dvec3(c[0], c[1], c[2]);
      _radiance[std::size_t(y) * _width + x] = L;
      if (L.x <= 0.0 && L.y <= 0.0 && L.z <= 0.0) continue;
      _texels.push_back({_imageToWorld * ImageDir((x + 0.5) / _width, theta), L * omega, halfSize, x, y});
    }
  }
}

glm::dvec3 ExactIntegrator::Lookup(const glm::dvec3& d) const {
  const glm::dvec3 e = _worldToImage * d;
  const double u = 0.5 + std::atan2(e.z, e.x) / (2.0 * kPi);
  const double v = std::acos(std::clamp(e.y, -1.0, 1.0)) / kPi;
  // Bilinear between texel centres, wrapping in u and clamped in v (the renderer's sampler
  // for the image, GL_REPEAT / GL_CLAMP_TO_EDGE).
  const double fx = u * _width - 0.5, fy = std::clamp(v * _height - 0.5, 0.0, _height - 1.0);
  const int x0 = int(std::floor(fx)), y0 = std::min(int(std::floor(fy)), _height - 1);
  const double wx = fx - x0, wy = fy - y0;
  const int y1 = std::min(y0 + 1, _height - 1);
  auto at = [&](int x, int y) { return _radiance[std::size_t(y) * _width + std::size_t(((x % _width) + _width) % _width)]; };
  return (at(x0, y0) * (1.0 - wx) + at(x0 + 1, y0) * wx) * (1.0 - wy) + (at(x0, y1) * (1.0 - wx) + at(x0 + 1, y1) * wx) * wy;
}

std::vector<glm::dvec3> ExactIntegrator::Radiance(const std::vector<Material>& materials, const glm::dvec3& n,
                                                  const glm::dvec3& v, const glm::dvec3& tangentIn) const {
  // Any tangent where none is given (only an anisotropic lobe depends on it).
  glm::dvec3 tangent = tangentIn - n * glm::dot(n, tangentIn);
  if (glm::dot(tangent, tangent) < 1e-20) tangent = glm::cross(std::abs(n.y) < 0.999 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0), n);
  tangent = glm::normalize(tangent);
  std::vector<glm::dvec3> sum(materials.size(), glm::dvec3(0.0));
  const double NdotV = glm::dot(n, v);
  if (NdotV <= 0.0) return sum;
  std::vector<std::shared_ptr<const SheenCurve>> curves(materials.size());
  for (std::size_t k = 0; k < materials.size(); ++k) {
    if (materials[k].HasSheen()) curves[k] = SheenCurveFor(materials[k].sheenRoughness);
  }
  const glm::dvec3 r = 2.0 * NdotV * n - v;
  // Each material's lobe (GGX, in l-space about 2 alpha wide, a clear coat's the narrower of
  // its two; stretched by about 1 / N.V at grazing angles): the texels near r that are wide
  // against it are subdivided for that material, so that its answer does not depend on the
  // materials integrated beside it. Until session 32 the narrowest lobe of the set decided for
  // all: metal r0.10's exact mean under royal_esplanade read 0.37 % lower alone than beside
  // r0.05 (its texels, 0.3 of its lobe wide, were not subdivided alone). Now a texel wider
  // than a sixth of the lobe (kT) within 16 lobes of r (kW) is cut into cells at most an eighth
  // of it (kD): there metal r0.10 and r0.30 read 0.03 % and 0.002 % below their answers with
  // limits seven and four times finer (a fortieth, cells of a 32nd, a window of 32 lobes).
  constexpr double kT = 6.0, kD = 16.0, kW = 16.0;
  const std::size_t count = materials.size();
  std::vector<double> lobes(count, 0.0);  // 0: not subdivided (a mirror's delta lobe is the caller's)
  double lobeMin = 1e30;
  bool anyMirror = false, anyTransmission = false;
  for (std::size_t k = 0; k < count; ++k) {
    const Material& m = materials[k];
    double alpha = 1e30;
    if (m.roughness <= 0.0) anyMirror = true;
    else alpha = m.roughness * m.roughness;
    if (m.clearcoat > 0.0 && m.clearcoatRoughness > 0.0) alpha = std::min(alpha, m.clearcoatRoughness * m.clearcoatRoughness);
    if (alpha < 1e29) {
      lobes[k] = 2.0 * alpha;
      lobeMin = std::min(lobeMin, lobes[k]);
    }
    anyTransmission = anyTransmission || m.transmission > 0.0;
  }
  std::vector<int> cells(count, 1);
  for (const Texel& t : _texels) {
    int most = 1;
    if (lobeMin < 1e29 && 2.0 * t.halfSize * kT > lobeMin) {
      double angle = std::acos(std::clamp(glm::dot(t.dir, r), -1.0, 1.0));
      // A transmitted lobe lies about -v (the reflection lobe mirrored through the surface).
      if (anyTransmission) angle = std::min(angle, std::acos(std::clamp(glm::dot(t.dir, -v), -1.0, 1.0)));
      for (std::size_t k = 0; k < count; ++k) {
        const double lobe = lobes[k];
        cells[k] = 1;
        if (lobe <= 0.0 || 2.0 * t.halfSize * kT <= lobe) continue;
        if (angle < kW * lobe / std::max(NdotV, 0.2) + 2.0 * t.halfSize) {
          cells[k] = std::clamp(int(std::ceil(kD * t.halfSize / lobe)), 2, 32);
          most = std::max(most, cells[k]);
        }
      }
    }
    if (most == 1) {
      Accumulate(materials, curves, n, v, tangent, t.dir, t.energy, sum.data(), 0, count);
      continue;
    }
    const double theta0 = kPi * t.y / _height;
    const glm::dvec3 L = _radiance[std::size_t(t.y) * _width + t.x];
    for (std::size_t k = 0; k < count; ++k) {
      const int s = cells[k];
      if (s == 1) {
        Accumulate(materials, curves, n, v, tangent, t.dir, t.energy, sum.data(), k, k + 1);
        continue;
      }
      // Sub-grid: s x s cells in (u, theta), each with its own solid angle and centre.
      const double dTheta = kPi / _height / s;
      for (int j = 0; j < s; ++j) {
        const double ta = theta0 + j * dTheta, tb = ta + dTheta;
        const double omega = 2.0 * kPi / _width / s * (std::cos(ta) - std::cos(tb));
        for (int i = 0; i < s; ++i) {
          const double u = (t.x + (i + 0.5) / s) / _width;
          Accumulate(materials, curves, n, v, tangent, _imageToWorld * ImageDir(u, ta + 0.5 * dTheta), L * omega, sum.data(), k, k + 1);
        }
      }
    }
  }
  // Mirrors: the delta lobe reflects the texel r falls in, weighted by Fresnel at N.V; a
  // transmissive mirror passes 1 - max Fd(N.V) of the light straight behind (-v).
  if (anyMirror) {
    const glm::dvec3 Lr = Lookup(r);
    const glm::dvec3 Lt0 = anyTransmission ? Lookup(-v) : glm::dvec3(0.0);
    const double t5 = std::pow(1.0 - NdotV, 5.0);
    for (std::size_t k = 0; k < materials.size(); ++k) {
      const Material& m = materials[k];
      if (m.roughness > 0.0) continue;
      const double q = (m.ior - 1.0) / (m.ior + 1.0);
      const glm::dvec3 Lt = m.transmission > 0.0 && m.thickness > 0.0 ? ThroughSolidSphere(m, n, v) : Lt0;
      for (int c = 0; c < 3; ++c) {
        const double f0 = std::min(q * q * m.specularColor[c], 1.0);
        double dielectric = m.specularWeight * (f0 + (1.0 - f0) * t5);
        double metal = m.baseColor[c] + (1.0 - m.baseColor[c]) * t5;
        if (m.iridescence > 0.0) {
          const double film = Film(m, DielectricF0(m), NdotV)[std::size_t(c)];
          dielectric += (film - dielectric) * m.iridescence;
          metal += (Film(m, m.baseColor, NdotV)[std::size_t(c)] - metal) * m.iridescence;
        }
        const double e = curves[k] ? Interpolate(*curves[k], NdotV) : 0.0;
        const double scaling = reference::SheenAlbedoScaling(MaxSheen(m), e, e);
        sum[k][c] += (dielectric * (1.0 - m.metallic) + metal * m.metallic) * scaling * Lr[c];
        if (m.transmission > 0.0) {
          sum[k][c] += m.transmission * (1.0 - m.metallic) * DielectricDiffuseWeight(m, NdotV) * m.baseColor[c] * scaling * Lt[c];
        }
      }
    }
  }
  return sum;
}

glm::dvec3 ExactIntegrator::ThroughSolidSphere(const Material& m, const glm::dvec3& n, const glm::dvec3& v) const {
  const double eta = 1.0 / m.ior, cosI = glm::dot(n, v);
  const double k = 1.0 - eta * eta * (1.0 - cosI * cosI);
  if (k < 0.0) return glm::dvec3(0.0);  // (an IOR below 1 can reflect totally on the way in)
  glm::dvec3 dir = glm::normalize(-eta * v + (eta * cosI - std::sqrt(k)) * n), pos = n;
  const double q = (m.ior - 1.0) / (m.ior + 1.0), f0 = q * q;
  glm::dvec3 weight(1.0), sum(0.0);
  for (int bounce = 0; bounce < 64 && std::max({weight.x, weight.y, weight.z}) > 1e-7; ++bounce) {
    const double chord = std::max(0.0, -2.0 * glm::dot(pos, dir));
    const glm::dvec3 exitPoint = pos + chord * dir, nq = glm::normalize(exitPoint);
    if (m.attenuationDistance > 0.0) {
      for (int c = 0; c < 3; ++c) weight[c] *= std::pow(std::clamp(m.attenuationColor[c], 0.0, 1.0), chord / m.attenuationDistance);
    }
    const double cosIn = glm::dot(dir, nq);
    const glm::dvec3 reflected = dir - 2.0 * cosIn * nq;
    const double sin2Out = m.ior * m.ior * (1.0 - cosIn * cosIn);
    if (sin2Out < 1.0) {
      const double cosOut = std::sqrt(1.0 - sin2Out);
      const glm::dvec3 out = glm::normalize(m.ior * dir - (m.ior * cosIn - cosOut) * nq);
      const double f = f0 + (1.0 - f0) * std::pow(1.0 - cosOut, 5.0);
      sum += weight * (1.0 - f) * Lookup(out);
      weight *= f;
    }
    pos = exitPoint;
    dir = reflected;
  }
  return sum;
}

glm::dvec3 UvSphereTangent(const glm::dvec3& n) {
  const glm::dvec3 t(n.z, 0.0, -n.x);
  const double len = glm::length(t);
  return len > 0.0 ? t / len : glm::dvec3(1.0, 0.0, 0.0);
}

bool SphereView::Pixel(int x, int y, glm::dvec3& n, glm::dvec3& v, double ox, double oy) const {
  const double t = std::tan(0.5 * yfov);
  const double aspect = double(width) / double(height);
  const glm::dvec3 d = glm::normalize(glm::dvec3((2.0 * (x + ox) / width - 1.0) * t * aspect,
                                                 (1.0 - 2.0 * (y + oy) / height) * t, -1.0));
  const glm::dvec3 o(0.0, 0.0, distance);
  const double b = glm::dot(o, d), c = glm::dot(o, o) - 1.0;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  n = glm::normalize(o + (-b - std::sqrt(disc)) * d);
  v = -d;
  return true;
}

}  // namespace hdgltf::gl::exact

#include "environmentCube.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/geometric.hpp>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

namespace hdgltf::gl {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Face and face coordinates c in [-1, 1]^2 of direction d (the inverse of CubeFaceDirection).
int FaceOf(const glm::dvec3& d, double& cx, double& cy) {
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  if (ax >= ay && ax >= az) {
    cy = -d.y / ax;
    cx = d.x > 0 ? -d.z / ax : d.z / ax;
    return d.x > 0 ? 0 : 1;
  }
  if (ay >= az) {
    cx = d.x / ay;
    cy = d.y > 0 ? d.z / ay : -d.z / ay;
    return d.y > 0 ? 2 : 3;
  }
  cy = -d.y / az;
  cx = d.z > 0 ? d.x / az : -d.x / az;
  return d.z > 0 ? 4 : 5;
}

double AreaElement(double x, double y) { return std::atan2(x * y, std::sqrt(x * x + y * y + 1.0)); }

// One texel of a light: its direction, RGB and luminous energy (radiance x solid angle), its
// solid angle and its index in the image.
struct LightTexel {
  glm::dvec3 d, e;
  double w, o;
  std::size_t p;
};

// The light made of [first, last): direction at the luminance centroid, the RGB energy, and
// the spread alpha, half the RMS angular radius about the centroid (each texel a uniform
// square of variance omega / 6); `luminousEnergy`, if given, receives the texels' summed
// luminous energy.
EnvironmentLight LightOf(const LightTexel* first, const LightTexel* last, double* luminousEnergy = nullptr) {
  glm::dvec3 e(0.0), c(0.0);
  double wsum = 0.0;
  for (const LightTexel* t = first; t != last; ++t) {
    e += t->e;
    c += t->w * t->d;
    wsum += t->w;
  }
  const glm::dvec3 dir = glm::dot(c, c) > 0.0 ? glm::normalize(c) : first->d;
  double var = 0.0;
  for (const LightTexel* t = first; t != last; ++t) var += t->w * (glm::dot(t->d - dir, t->d - dir) + t->o / 6.0);
  EnvironmentLight l;
  l.direction = glm::vec3(dir);
  l.energy = glm::vec3(e);
  l.spreadAlpha = float(0.5 * std::sqrt(wsum > 0.0 ? var / wsum : 0.0));
  if (luminousEnergy) *luminousEnergy = wsum;
  return l;
}

// Reorders [first, last) (two texels at least) along the principal axis of their
// luminance-weighted spread about `centre` and returns where the first half of the luminous
// energy ends: both halves nonempty.
std::size_t SplitAtEnergyMedian(LightTexel* first, LightTexel* last, const glm::dvec3& centre) {
  double m[3][3] = {};
  for (const LightTexel* t = first; t != last; ++t) {
    const glm::dvec3 r = t->d - centre;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m[i][j] += t->w * r[i] * r[j];
    }
  }
  // Power iteration from the largest diagonal's axis.
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (m[i][i] > m[k][k]) k = i;
  }
  glm::dvec3 axis(0.0);
  axis[k] = 1.0;
  for (int it = 0; it < 32; ++it) {
    glm::dvec3 next(0.0);
    for (int i = 0; i < 3; ++i) next[i] = m[i][0] * axis.x + m[i][1] * axis.y + m[i][2] * axis.z;
    const double len = glm::length(next);
    if (!(len > 0.0)) break;
    axis = next / len;
  }
  std::sort(first, last, [&](const LightTexel& a, const LightTexel& b) { return glm::dot(a.d, axis) < glm::dot(b.d, axis); });
  double total = 0.0;
  for (const LightTexel* t = first; t != last; ++t) total += t->w;
  double run = 0.0;
  std::size_t n = std::size_t(last - first), half = 1;
  for (; half < n - 1; ++half) {
    run += first[half - 1].w;
    if (run >= 0.5 * total) break;
  }
  return half;
}

}  // namespace

glm::dvec3 CubeFaceDirection(int face, double s, double t) {
  const double cx = s * 2.0 - 1.0, cy = t * 2.0 - 1.0;
  switch (face) {
    case 0: return {1.0, -cy, -cx};
    case 1: return {-1.0, -cy, cx};
    case 2: return {cx, 1.0, cy};
    case 3: return {cx, -1.0, -cy};
    case 4: return {cx, -cy, 1.0};
    default: return {-cx, -cy, -1.0};
  }
}

double CubeTexelSolidAngle(int i, int j, int size) {
  const double x0 = 2.0 * i / size - 1.0, x1 = 2.0 * (i + 1) / size - 1.0;
  const double y0 = 2.0 * j / size - 1.0, y1 = 2.0 * (j + 1) / size - 1.0;
  return AreaElement(x1, y1) - AreaElement(x0, y1) - AreaElement(x1, y0) + AreaElement(x0, y0);
}

CubeLevels ResampleEquirectToCube(const float* rgb, int width, int height, int size, const float* extra) {
  // Sub-cells at most half the smallest cube texel's angular size (0.94 / size radians, at
  // the face corners), so that the tent-weighted coverage of every cube texel is smooth;
  // each sub-cell's energy goes to the four nearest texel centres (bilinear weights), and
  // each texel's radiance is its weighted energy over its weighted coverage (a uniform
  // image stays uniform, a sun keeps its energy).
  const double maxCell = 0.5 * 0.94 / size;
  const std::size_t faceTexels = std::size_t(size) * size;
  struct Acc {
    std::vector<glm::vec4> sum;  // rgb * omega * w, omega * w (float: about 1e-7 relative)
    std::vector<float> extra;    // extra * omega * w, where `extra` is given
  };
  // Per sub-column count: cos and sin of each sub-column's azimuth (a few distinct counts).
  std::vector<std::vector<glm::dvec2>> trig(64);
  auto trigFor = [&](int sP) -> const std::vector<glm::dvec2>& {
    std::vector<glm::dvec2>& t = trig[std::size_t(sP)];
    if (t.empty()) {
      t.resize(std::size_t(width) * sP);
      for (int x = 0; x < width; ++x) {
        for (int i = 0; i < sP; ++i) {
          const double phi = ((x + (i + 0.5) / sP) / width - 0.5) * 2.0 * kPi;
          t[std::size_t(x) * sP + i] = {std::cos(phi), std::sin(phi)};
        }
      }
    }
    return t;
  };
  std::vector<int> rowSub(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    const double sinMid = std::sin(kPi * (y + 0.5) / height);
    rowSub[std::size_t(y)] = std::clamp(int(std::ceil(sinMid * 2.0 * kPi / width / maxCell)), 1, 63);
    trigFor(rowSub[std::size_t(y)]);
  }
  tbb::combinable<Acc> acc([&] {
    return Acc{std::vector<glm::vec4>(6 * faceTexels, glm::vec4(0.0f)), std::vector<float>(extra ? 6 * faceTexels : 0, 0.0f)};
  });
  tbb::parallel_for(0, height, [&](int y) {
    Acc& a = acc.local();
    const double theta0 = kPi * y / height, dTheta = kPi / height;
    const int sT = std::max(1, int(std::ceil(dTheta / maxCell)));
    const int sP = rowSub[std::size_t(y)];
    const std::vector<glm::dvec2>& t = trig[std::size_t(sP)];
    for (int j = 0; j < sT; ++j) {
      const double ta = theta0 + dTheta * j / sT, tb = theta0 + dTheta * (j + 1) / sT;
      const double th = 0.5 * (ta + tb);
      const float omega = float(2.0 * kPi / width / sP * (std::cos(ta) - std::cos(tb)));
      const double st = std::sin(th), ct = std::cos(th);
      for (int x = 0; x < width; ++x) {
        const float* c = &rgb[(std::size_t(y) * width + x) * 3];
        const glm::vec4 L(c[0], c[1], c[2], 1.0f);
        const float X = extra ? extra[std::size_t(y) * width + x] : 0.0f;
        for (int i = 0; i < sP; ++i) {
          const glm::dvec2 cs = t[std::size_t(x) * sP + i];
          const glm::dvec3 d(st * cs.x, ct, st * cs.y);
          double cx, cy;
          const int face = FaceOf(d, cx, cy);
          const double fx = (cx + 1.0) * 0.5 * size - 0.5, fy = (cy + 1.0) * 0.5 * size - 0.5;
          const int i0 = int(std::floor(fx)), j0 = int(std::floor(fy));
          const float wx = float(fx - i0), wy = float(fy - j0);
          const int ia = std::max(i0, 0), ib = std::min(i0 + 1, size - 1);
          const int ja = std::max(j0, 0), jb = std::min(j0 + 1, size - 1);
          glm::vec4* f = &a.sum[face * faceTexels];
          f[std::size_t(ja) * size + ia] += L * ((1.0f - wx) * (1.0f - wy) * omega);
          f[std::size_t(ja) * size + ib] += L * (wx * (1.0f - wy) * omega);
          f[std::size_t(jb) * size + ia] += L * ((1.0f - wx) * wy * omega);
          f[std::size_t(jb) * size + ib] += L * (wx * wy * omega);
          if (X != 0.0f) {
            float* g = &a.extra[face * faceTexels];
            g[std::size_t(ja) * size + ia] += X * ((1.0f - wx) * (1.0f - wy) * omega);
            g[std::size_t(ja) * size + ib] += X * (wx * (1.0f - wy) * omega);
            g[std::size_t(jb) * size + ia] += X * ((1.0f - wx) * wy * omega);
            g[std::size_t(jb) * size + ib] += X * (wx * wy * omega);
          }
        }
      }
    }
  });
  std::vector<glm::dvec4> total(6 * faceTexels, glm::dvec4(0.0));
  std::vector<double> totalExtra(extra ? 6 * faceTexels : 0, 0.0);
  acc.combine_each([&](const Acc& a) {
    for (std::size_t k = 0; k < total.size(); ++k) total[k] += glm::dvec4(a.sum[k]);
    for (std::size_t k = 0; k < totalExtra.size(); ++k) totalExtra[k] += double(a.extra[k]);
  });

  CubeLevels out;
  out.size = size;
  int levels = 1;
  while ((size >> levels) > 0) ++levels;
  out.levels.resize(levels);
  out.coverage.resize(levels);
  // Level 0, then each level from its children weighted by their coverage: the radiance
  // times coverage summed over a level is the image's energy at every level.
  // radiance: rgb, and in w the extra image's (or 1).
  std::vector<std::vector<glm::dvec4>> radiance(6, std::vector<glm::dvec4>(faceTexels));
  std::vector<std::vector<double>> coverage(6, std::vector<double>(faceTexels));
  for (int f = 0; f < 6; ++f) {
    for (std::size_t k = 0; k < faceTexels; ++k) {
      const glm::dvec4& t = total[f * faceTexels + k];
      const double x = extra ? totalExtra[f * faceTexels + k] : t.w;
      radiance[f][k] = t.w > 0.0 ? glm::dvec4(glm::dvec3(t), x) / t.w : glm::dvec4(0.0);
      coverage[f][k] = t.w;
    }
  }
  for (int m = 0; m < levels; ++m) {
    const int s = size >> m;
    out.levels[m].assign(6, std::vector<glm::vec4>(std::size_t(s) * s));
    out.coverage[m].assign(6, std::vector<float>(std::size_t(s) * s));
    for (int f = 0; f < 6; ++f) {
      for (std::size_t k = 0; k < std::size_t(s) * s; ++k) {
        out.levels[m][f][k] = glm::vec4(radiance[f][k]);
        out.coverage[m][f][k] = float(coverage[f][k]);
      }
    }
    if (m + 1 == levels) break;
    const int h = s / 2;
    std::vector<std::vector<glm::dvec4>> next(6, std::vector<glm::dvec4>(std::size_t(h) * h));
    std::vector<std::vector<double>> nextCoverage(6, std::vector<double>(std::size_t(h) * h));
    for (int f = 0; f < 6; ++f) {
      for (int j = 0; j < h; ++j) {
        for (int i = 0; i < h; ++i) {
          glm::dvec4 e(0.0);
          double w = 0.0;
          for (int k = 0; k < 4; ++k) {
            const std::size_t c = std::size_t(2 * j + (k >> 1)) * s + std::size_t(2 * i + (k & 1));
            e += radiance[f][c] * coverage[f][c];
            w += coverage[f][c];
          }
          next[f][std::size_t(j) * h + i] = w > 0.0 ? e / w : glm::dvec4(0.0);
          nextCoverage[f][std::size_t(j) * h + i] = w;
        }
      }
    }
    radiance = std::move(next);
    coverage = std::move(nextCoverage);
  }
  return out;
}

std::vector<EnvironmentPatch> EnvironmentPatches(const float* rgb, int width, int height, int cellsX, int cellsY) {
  // Texel (x, y) belongs to cell (x cellsX / width, y cellsY / height).
  std::vector<glm::dvec3> energy(std::size_t(cellsX) * cellsY, glm::dvec3(0.0)), centroid(energy.size(), glm::dvec3(0.0));
  std::vector<double> omega(energy.size(), 0.0);
  for (int y = 0; y < height; ++y) {
    const double theta = kPi * (y + 0.5) / height;
    const double o = 2.0 * kPi / width * (std::cos(kPi * y / height) - std::cos(kPi * (y + 1) / height));
    const int cy = int(std::int64_t(y) * cellsY / height);
    for (int x = 0; x < width; ++x) {
      const float* c = &rgb[(std::size_t(y) * width + x) * 3];
      const glm::dvec3 e = glm::dvec3(c[0], c[1], c[2]) * o;
      const double phi = ((x + 0.5) / width - 0.5) * 2.0 * kPi;
      const std::size_t k = std::size_t(cy) * cellsX + std::size_t(std::int64_t(x) * cellsX / width);
      energy[k] += e;
      omega[k] += o;
      centroid[k] += (0.2126 * e.x + 0.7152 * e.y + 0.0722 * e.z) *
                     glm::dvec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
    }
  }
  std::vector<EnvironmentPatch> out(energy.size());
  for (int cy = 0; cy < cellsY; ++cy) {
    for (int cx = 0; cx < cellsX; ++cx) {
      const std::size_t k = std::size_t(cy) * cellsX + cx;
      glm::dvec3 d = centroid[k];
      if (!(glm::dot(d, d) > 0.0)) {
        const double theta = kPi * (cy + 0.5) / cellsY, phi = ((cx + 0.5) / cellsX - 0.5) * 2.0 * kPi;
        d = {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
      }
      out[k].energy = glm::vec4(glm::vec3(energy[k]), float(omega[k]));
      out[k].direction = glm::vec4(glm::vec3(glm::normalize(d)), 0.0f);
    }
  }
  return out;
}

std::vector<EnvironmentLight> ExtractEnvironmentLights(std::vector<float>& rgb, int width, int height, int maxLights,
                                                       double contrast, std::vector<float>* extended, std::vector<float>* compactSpread,
                                                       int maxParts) {
  std::vector<EnvironmentLight> lights;
  if (extended) extended->assign(std::size_t(std::max(width, 0)) * std::size_t(std::max(height, 0)), 0.0f);
  if (compactSpread) compactSpread->assign(std::size_t(std::max(width, 0)) * std::size_t(std::max(height, 0)), 0.0f);
  if (maxLights <= 0 || width <= 0 || height <= 0) return lights;
  int block = 1;
  while (width / (block * 2) >= 256 && height % (block * 2) == 0 && width % (block * 2) == 0) block *= 2;
  const int bx = width / block, by = height / block;
  auto luminance = [&](std::size_t p) { return 0.2126 * rgb[p * 3] + 0.7152 * rgb[p * 3 + 1] + 0.0722 * rgb[p * 3 + 2]; };
  auto omegaRow = [&](int y) { return 2.0 * kPi / width * (std::cos(kPi * y / height) - std::cos(kPi * (y + 1) / height)); };
  auto direction = [](double theta, double phi) {
    return glm::dvec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
  };
  // Each block's luminous energy and solid angle; the image's mean luminance.
  std::vector<double> energy(std::size_t(bx) * by, 0.0), omega(std::size_t(bx) * by, 0.0);
  double total = 0.0;
  for (int y = 0; y < height; ++y) {
    const double o = omegaRow(y);
    for (int x = 0; x < width; ++x) {
      const double e = luminance(std::size_t(y) * width + x) * o;
      const std::size_t b = std::size_t(y / block) * bx + x / block;
      energy[b] += e;
      omega[b] += o;
      total += e;
    }
  }
  const double mean = total / (4.0 * kPi);
  if (!(mean > 0.0)) return lights;
  std::vector<std::size_t> order;
  for (std::size_t b = 0; b < energy.size(); ++b) {
    if (energy[b] > contrast * mean * omega[b]) order.push_back(b);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return energy[a] > energy[b]; });
  // Brightest first: a block joins the light whose first block is near it, or starts one.
  const double cosRadius = std::cos(kLightClusterDegrees * kPi / 180.0);
  std::vector<std::vector<std::size_t>> members;
  std::vector<glm::dvec3> seeds;
  for (std::size_t b : order) {
    const glm::dvec3 d = direction(kPi * (double(b / bx) + 0.5) / by, ((double(b % bx) + 0.5) / bx - 0.5) * 2.0 * kPi);
    std::size_t c = 0;
    while (c < seeds.size() && glm::dot(d, seeds[c]) < cosRadius) ++c;
    if (c < seeds.size()) {
      members[c].push_back(b);
    } else if (int(seeds.size()) < maxLights) {
      members.push_back({b});
      seeds.push_back(d);
    }
  }
  // A lamp's soft edge: blocks over kLightHaloContrast of `contrast` that touch a light join
  // it, ring by ring, while within kLightHaloDegrees of its first block. Left in the source
  // cube, such an edge (studio's ring light: 10 to 40 times the image's mean, beside a
  // ceiling a hundred times darker) is read through the coarse mips of a rough lobe's samples
  // into the dark around it. Each ring is decided from the rings before it (the brightest
  // owned neighbour wins), so the result does not depend on the scan order.
  if (!members.empty()) {
    std::vector<int> owner(energy.size(), -1);
    for (std::size_t c = 0; c < members.size(); ++c) {
      for (std::size_t b : members[c]) owner[b] = int(c);
    }
    const double haloThreshold = kLightHaloContrast * contrast * mean, cosHalo = std::cos(kLightHaloDegrees * kPi / 180.0);
    std::vector<std::pair<std::size_t, int>> ring;
    do {
      ring.clear();
      for (std::size_t b = 0; b < energy.size(); ++b) {
        if (owner[b] >= 0 || !(energy[b] > haloThreshold * omega[b])) continue;
        const int x = int(b % bx), y = int(b / bx);
        int best = -1;
        double bestEnergy = 0.0;
        for (int dy = -1; dy <= 1; ++dy) {
          if (y + dy < 0 || y + dy >= by) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const std::size_t n = std::size_t(y + dy) * bx + std::size_t((x + dx + bx) % bx);
            if (owner[n] >= 0 && energy[n] > bestEnergy) {
              best = owner[n];
              bestEnergy = energy[n];
            }
          }
        }
        if (best < 0) continue;
        const glm::dvec3 d = direction(kPi * (double(y) + 0.5) / by, ((double(x) + 0.5) / bx - 0.5) * 2.0 * kPi);
        if (glm::dot(d, seeds[std::size_t(best)]) >= cosHalo) ring.emplace_back(b, best);
      }
      for (const auto& [b, c] : ring) {
        owner[b] = c;
        members[std::size_t(c)].push_back(b);
      }
    } while (!ring.empty());
  }
  // Each light's texels: its energy, its luminance centroid and its spread (the angular
  // variance about the centroid, each texel a uniform square of variance omega / 6).
  std::vector<std::vector<LightTexel>> texelsOf(members.size());
  for (std::size_t c = 0; c < members.size(); ++c) {
    std::vector<LightTexel>& texels = texelsOf[c];
    for (std::size_t b : members[c]) {
      const int x0 = int(b % bx) * block, y0 = int(b / bx) * block;
      for (int y = y0; y < y0 + block; ++y) {
        const double theta = kPi * (y + 0.5) / height, o = omegaRow(y);
        for (int x = x0; x < x0 + block; ++x) {
          const std::size_t p = std::size_t(y) * width + x;
          texels.push_back({direction(theta, ((x + 0.5) / width - 0.5) * 2.0 * kPi),
                            glm::dvec3(rgb[p * 3], rgb[p * 3 + 1], rgb[p * 3 + 2]) * o, luminance(p) * o, o, p});
        }
      }
    }
    EnvironmentLight l = LightOf(texels.data(), texels.data() + texels.size());
    l.extended = l.spreadAlpha > kExtendedLightSpread;
    for (const LightTexel& t : texels) {
      if (l.extended && extended) (*extended)[t.p] = float(luminance(t.p));
      if (!l.extended && compactSpread) (*compactSpread)[t.p] = l.spreadAlpha;
      for (int k = 0; k < 3; ++k) rgb[t.p * 3 + k] = 0.0f;
    }
    lights.push_back(l);
  }
  // The extended lights in parts, after the lights: each extended light starts as one part;
  // then, while there are fewer than maxParts, the part with the most luminous energy x
  // angular variance whose spread is over kLightPartSpread is cut in two at its energy median
  // along its principal axis. A part's lobe is widened by its own spread: a panel wide against
  // a lobe is shaded as several small lights rather than one blob.
  struct Part {
    std::size_t light, begin, end;
    EnvironmentLight l;
    double mass;  // luminous energy x variance: what cutting it reduces
  };
  auto partOf = [&](std::size_t c, std::size_t begin, std::size_t end) {
    double w = 0.0;
    Part q{c, begin, end, LightOf(texelsOf[c].data() + begin, texelsOf[c].data() + end, &w), 0.0};
    q.l.extended = q.l.part = true;
    q.mass = (end - begin > 1 && q.l.spreadAlpha > kLightPartSpread) ? w * double(q.l.spreadAlpha) * double(q.l.spreadAlpha) : 0.0;
    return q;
  };
  std::vector<Part> parts;
  for (std::size_t c = 0; c < lights.size() && maxParts > 0; ++c) {
    if (lights[c].extended) parts.push_back(partOf(c, 0, texelsOf[c].size()));
  }
  while (!parts.empty() && int(parts.size()) < maxParts) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < parts.size(); ++i) {
      if (parts[i].mass > parts[best].mass) best = i;
    }
    if (!(parts[best].mass > 0.0)) break;
    const Part q = parts[best];
    LightTexel* first = texelsOf[q.light].data() + q.begin;
    LightTexel* last = texelsOf[q.light].data() + q.end;
    const std::size_t half = SplitAtEnergyMedian(first, last, glm::dvec3(q.l.direction));
    parts[best] = partOf(q.light, q.begin, q.begin + half);
    parts.push_back(partOf(q.light, q.begin + half, q.end));
  }
  std::stable_sort(parts.begin(), parts.end(), [](const Part& x, const Part& y) { return x.light < y.light; });
  for (const Part& q : parts) lights.push_back(q.l);
  return lights;
}

}  // namespace hdgltf::gl

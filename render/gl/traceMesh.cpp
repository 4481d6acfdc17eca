#include "traceMesh.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/common.hpp>

namespace hdgltf::gl {

namespace {

constexpr int kLeafSize = 4;

struct Prim {
  glm::vec3 lo, hi, centroid;
  std::uint32_t source;  // triangle index in the source list
};

glm::ivec3 Bits(const glm::vec3& v) { return glm::floatBitsToInt(v); }

struct Builder {
  std::vector<Prim>& prims;
  std::vector<glm::ivec4>& nodes;

  // The subtree over prims [begin, end) from the next node on, in depth-first order.
  void Build(std::size_t begin, std::size_t end) {
    glm::vec3 lo(INFINITY), hi(-INFINITY), clo(INFINITY), chi(-INFINITY);
    for (std::size_t i = begin; i < end; ++i) {
      lo = glm::min(lo, prims[i].lo);
      hi = glm::max(hi, prims[i].hi);
      clo = glm::min(clo, prims[i].centroid);
      chi = glm::max(chi, prims[i].centroid);
    }
    const std::size_t index = nodes.size() / 2;
    nodes.resize(nodes.size() + 2);
    if (end - begin <= std::size_t(kLeafSize)) {
      nodes[2 * index] = glm::ivec4(Bits(lo), int(index + 1));
      nodes[2 * index + 1] = glm::ivec4(Bits(hi), int(begin * 8 + (end - begin)));
      return;
    }
    // (Coincident centroids split by position: leaves stay at kLeafSize.)
    const glm::vec3 extent = chi - clo;
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(prims.begin() + std::ptrdiff_t(begin), prims.begin() + std::ptrdiff_t(mid), prims.begin() + std::ptrdiff_t(end),
                     [axis](const Prim& a, const Prim& b) { return a.centroid[axis] < b.centroid[axis]; });
    Build(begin, mid);
    Build(mid, end);
    nodes[2 * index] = glm::ivec4(Bits(lo), int(nodes.size() / 2));
    nodes[2 * index + 1] = glm::ivec4(Bits(hi), -1);
  }
};

// Moller-Trumbore: t in (0, best) and the barycentrics of p1, p2.
bool HitTriangle(const glm::vec3& o, const glm::vec3& d, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, float best, float& t,
                 float& u, float& v) {
  const glm::vec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
  const float det = glm::dot(e1, pv);
  if (std::abs(det) < 1e-30f) return false;
  const float inv = 1.0f / det;
  const glm::vec3 tv = o - p0;
  u = glm::dot(tv, pv) * inv;
  if (u < 0.0f || u > 1.0f) return false;
  const glm::vec3 qv = glm::cross(tv, e1);
  v = glm::dot(d, qv) * inv;
  if (v < 0.0f || u + v > 1.0f) return false;
  t = glm::dot(e2, qv) * inv;
  return t > 0.0f && t < best;
}

}  // namespace

TraceMesh BuildTraceMesh(const glm::vec3* points, std::size_t pointCount, const glm::vec3* normals, const std::uint32_t* indices,
                         std::size_t indexCount) {
  TraceMesh mesh;
  const std::size_t count = indexCount / 3;
  if (!points || !indices || count == 0 || count > kMaxTraceTriangles) return mesh;
  std::vector<Prim> prims;
  prims.reserve(count);
  for (std::size_t j = 0; j < count; ++j) {
    const std::uint32_t a = indices[3 * j], b = indices[3 * j + 1], c = indices[3 * j + 2];
    if (a >= pointCount || b >= pointCount || c >= pointCount) continue;
    const glm::vec3 &p0 = points[a], &p1 = points[b], &p2 = points[c];
    const glm::vec3 area = glm::cross(p1 - p0, p2 - p0);
    if (!(glm::dot(area, area) > 0.0f) || !std::isfinite(glm::dot(area, area))) continue;
    prims.push_back({glm::min(p0, glm::min(p1, p2)), glm::max(p0, glm::max(p1, p2)), (p0 + p1 + p2) / 3.0f, std::uint32_t(j)});
  }
  if (prims.empty()) return mesh;
  mesh.nodes.reserve(4 * (prims.size() / kLeafSize + 1));
  Builder{prims, mesh.nodes}.Build(0, prims.size());
  mesh.triangles.resize(prims.size() * 6);
  for (std::size_t k = 0; k < prims.size(); ++k) {
    const std::uint32_t j = prims[k].source;
    const std::array<std::uint32_t, 3> v = {indices[3 * j], indices[3 * j + 1], indices[3 * j + 2]};
    const glm::vec3 face = glm::normalize(glm::cross(points[v[1]] - points[v[0]], points[v[2]] - points[v[0]]));
    for (int i = 0; i < 3; ++i) {
      mesh.triangles[6 * k + std::size_t(i)] = glm::vec4(points[v[std::size_t(i)]], i == 0 ? float(j) : 0.0f);
      glm::vec3 n = normals ? normals[v[std::size_t(i)]] : face;
      const float len = glm::length(n);
      n = len > 0.0f && std::isfinite(len) ? n / len : face;
      mesh.triangles[6 * k + 3 + std::size_t(i)] = glm::vec4(n, 0.0f);
    }
  }
  return mesh;
}

bool IntersectTraceMesh(const TraceMesh& mesh, const glm::vec3& origin, const glm::vec3& dir, std::uint32_t skip, TraceHit& hit) {
  if (mesh.nodes.empty()) return false;
  glm::vec3 inv;
  for (int a = 0; a < 3; ++a) inv[a] = 1.0f / (std::abs(dir[a]) > 1e-20f ? dir[a] : std::copysign(1e-20f, dir[a]));
  float best = INFINITY;
  std::size_t bestK = 0;
  float bu = 0.0f, bv = 0.0f;
  const std::size_t count = mesh.NodeCount();
  for (std::size_t node = 0; node < count;) {
    const glm::ivec4 a = mesh.nodes[2 * node], b = mesh.nodes[2 * node + 1];
    const glm::vec3 t0 = (glm::intBitsToFloat(glm::ivec3(a)) - origin) * inv, t1 = (glm::intBitsToFloat(glm::ivec3(b)) - origin) * inv;
    const glm::vec3 tn = glm::min(t0, t1), tf = glm::max(t0, t1);
    const float enter = std::max(std::max(tn.x, tn.y), std::max(tn.z, 0.0f));
    const float exit = std::min(std::min(tf.x, tf.y), std::min(tf.z, best));
    if (!(enter <= exit)) {
      node = std::size_t(a.w);
      continue;
    }
    if (b.w < 0) {
      ++node;
      continue;
    }
    for (std::size_t k = std::size_t(b.w / 8); k < std::size_t(b.w / 8 + b.w % 8); ++k) {
      if (std::uint32_t(mesh.triangles[6 * k].w) == skip) continue;
      float t, u, v;
      if (HitTriangle(origin, dir, glm::vec3(mesh.triangles[6 * k]), glm::vec3(mesh.triangles[6 * k + 1]), glm::vec3(mesh.triangles[6 * k + 2]),
                      best, t, u, v)) {
        best = t;
        bestK = k;
        bu = u;
        bv = v;
      }
    }
    node = std::size_t(a.w);
  }
  if (!std::isfinite(best)) return false;
  hit.t = best;
  hit.triangle = std::uint32_t(mesh.triangles[6 * bestK].w);
  hit.u = bu;
  hit.v = bv;
  const glm::vec3 n = (1.0f - bu - bv) * glm::vec3(mesh.triangles[6 * bestK + 3]) + bu * glm::vec3(mesh.triangles[6 * bestK + 4]) +
                      bv * glm::vec3(mesh.triangles[6 * bestK + 5]);
  const float len = glm::length(n);
  hit.normal = len > 0.0f ? n / len : glm::vec3(mesh.triangles[6 * bestK + 3]);
  return true;
}

}  // namespace hdgltf::gl

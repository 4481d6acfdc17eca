#include "tangents.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace hdgltf::gltf {
namespace {

glm::dvec3 ProjectOnPlane(const glm::dvec3& v, const glm::dvec3& n) { return v - n * glm::dot(n, v); }

glm::dvec3 SafeNormalize(const glm::dvec3& v, const glm::dvec3& fallback) {
  const double len = glm::length(v);
  return len > 1e-30 && std::isfinite(len) ? v / len : fallback;
}

// Any unit vector perpendicular to n (used when a group has no usable UV derivatives).
glm::dvec3 AnyPerpendicular(const glm::dvec3& n) {
  const glm::dvec3 axis = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return SafeNormalize(glm::cross(axis, n), glm::dvec3(1, 0, 0));
}

struct Group {
  glm::dvec3 t{0.0}, b{0.0};
  bool any = false;
};

}  // namespace

GeneratedTangents GenerateTangents(std::size_t vertexCount, const glm::vec3* positions, const glm::vec3* normals,
                                   const glm::vec2* uvs, const std::vector<int>& triangles) {
  const std::size_t faceCount = triangles.size() / 3;
  GeneratedTangents out;
  out.triangles = triangles;

  // Per face: tangent/bitangent from the UV derivatives (v flipped: the image's up is +v'),
  // and the UV orientation (sign of the signed UV area).
  std::vector<glm::dvec3> faceT(faceCount), faceB(faceCount);
  std::vector<int> faceSign(faceCount, 1);
  std::vector<bool> faceOk(faceCount, false);
  for (std::size_t f = 0; f < faceCount; ++f) {
    const int i0 = triangles[f * 3], i1 = triangles[f * 3 + 1], i2 = triangles[f * 3 + 2];
    const glm::dvec3 p0(positions[i0]), p1(positions[i1]), p2(positions[i2]);
    const glm::dvec2 t0(uvs[i0].x, -uvs[i0].y), t1(uvs[i1].x, -uvs[i1].y), t2(uvs[i2].x, -uvs[i2].y);
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::dvec2 d1 = t1 - t0, d2 = t2 - t0;
    const double area = d1.x * d2.y - d2.x * d1.y;
    faceSign[f] = area < 0.0 ? -1 : 1;
    if (!(std::abs(area) > 1e-20) || !std::isfinite(area)) continue;  // degenerate UVs
    faceT[f] = (e1 * d2.y - e2 * d1.y) / area;
    faceB[f] = (e2 * d1.x - e1 * d2.x) / area;
    faceOk[f] = std::isfinite(glm::dot(faceT[f], faceT[f])) && std::isfinite(glm::dot(faceB[f], faceB[f]));
  }

  // Accumulate per (vertex, orientation), weighted by the corner angle in the tangent plane.
  std::vector<Group> groups(vertexCount * 2);  // [v * 2 + (sign < 0)]
  std::vector<char> used(vertexCount * 2, 0);
  for (std::size_t f = 0; f < faceCount; ++f) {
    const int slot = faceSign[f] < 0 ? 1 : 0;
    for (int k = 0; k < 3; ++k) {
      const int v = triangles[f * 3 + k];
      used[std::size_t(v) * 2 + slot] = 1;
      if (!faceOk[f]) continue;
      const glm::dvec3 n = SafeNormalize(glm::dvec3(normals[v]), glm::dvec3(0, 0, 1));
      const glm::dvec3 p(positions[v]);
      const glm::dvec3 a = ProjectOnPlane(glm::dvec3(positions[triangles[f * 3 + (k + 1) % 3]]) - p, n);
      const glm::dvec3 c = ProjectOnPlane(glm::dvec3(positions[triangles[f * 3 + (k + 2) % 3]]) - p, n);
      const double la = glm::length(a), lc = glm::length(c);
      if (!(la > 0.0) || !(lc > 0.0)) continue;
      const double angle = std::acos(std::clamp(glm::dot(a, c) / (la * lc), -1.0, 1.0));
      Group& g = groups[std::size_t(v) * 2 + slot];
      g.t += angle * SafeNormalize(ProjectOnPlane(faceT[f], n), glm::dvec3(0.0));
      g.b += angle * SafeNormalize(ProjectOnPlane(faceB[f], n), glm::dvec3(0.0));
      g.any = true;
    }
  }

  // One tangent per group; a vertex used by both orientations gets a copy for the second.
  out.tangents.assign(vertexCount, glm::vec4(1, 0, 0, 1));
  std::vector<std::int64_t> copyOf(vertexCount, -1);  // index of the negative-orientation copy
  auto finish = [&](std::size_t v, const Group& g, int sign) {
    const glm::dvec3 n = SafeNormalize(glm::dvec3(normals[v]), glm::dvec3(0, 0, 1));
    glm::dvec3 t = g.any ? ProjectOnPlane(g.t, n) : glm::dvec3(0.0);
    t = SafeNormalize(t, AnyPerpendicular(n));
    double w = sign;
    if (g.any && glm::length(g.b) > 1e-30) w = glm::dot(glm::cross(n, t), g.b) < 0.0 ? -1.0 : 1.0;
    return glm::vec4(glm::vec3(t), float(w));
  };
  for (std::size_t v = 0; v < vertexCount; ++v) {
    const bool pos = used[v * 2], neg = used[v * 2 + 1];
    if (pos || !neg) out.tangents[v] = finish(v, groups[v * 2], 1);
    if (neg && !pos) out.tangents[v] = finish(v, groups[v * 2 + 1], -1);
    if (neg && pos) {
      copyOf[v] = std::int64_t(vertexCount + out.splitSource.size());
      out.splitSource.push_back(std::uint32_t(v));
      out.tangents.push_back(finish(v, groups[v * 2 + 1], -1));
    }
  }
  if (!out.splitSource.empty()) {
    for (std::size_t f = 0; f < faceCount; ++f) {
      if (faceSign[f] >= 0) continue;
      for (int k = 0; k < 3; ++k) {
        int& idx = out.triangles[f * 3 + k];
        if (copyOf[idx] >= 0) idx = int(copyOf[idx]);
      }
    }
  }
  return out;
}

}  // namespace hdgltf::gltf

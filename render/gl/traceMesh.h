#pragma once
// TraceMesh: one mesh's triangles in a bounding volume hierarchy, laid out as the reference
// mode's GLSL traversal reads it (volumeTraceGlsl.cpp) from two buffer textures (RGBA32I
// nodes, RGBA32F triangles). The nodes are threaded, so the traversal needs no stack. The
// reference mode traces the light through a KHR_materials_volume draw's own closed mesh with
// it: refraction at the entry and exit points, total internal reflection, Beer-Lambert per
// chord (docs/rendering.md#transmission). Plain data, CPU only; built once per geometry, on
// first use by a traced draw.
//   TraceMesh m = BuildTraceMesh(points, pointCount, normals, indices, indexCount);
//   TraceHit hit;
//   if (IntersectTraceMesh(m, origin, dir, kNoTriangle, hit)) ...
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <glm/ext/vector_int4.hpp>

namespace hdgltf::gl {

struct TraceMesh {
  /// Node i is texels 2i and 2i + 1: (lo.xyz as float bits, skip), (hi.xyz as float bits,
  /// leaf). The nodes are in depth-first order: an inner node's first child follows it, and
  /// `skip` is the node after its subtree (the node count past the last). A leaf has leaf =
  /// first triangle * 8 + count (1..4 triangles), an inner node leaf = -1. Node 0 is the root.
  std::vector<glm::ivec4> nodes;
  /// Triangle j (in leaf order) is texels 6j..6j + 5: p0 (w: its index in the source index
  /// list, which is gl_PrimitiveID in a draw of that list, as a float: exact below 2^24), p1,
  /// p2, n0, n1, n2 (the vertices' normals, or the face normal three times where the mesh has
  /// none).
  std::vector<glm::vec4> triangles;
  std::size_t NodeCount() const { return nodes.size() / 2; }
  std::size_t TriangleCount() const { return triangles.size() / 6; }
};

/// The largest mesh traced (triangles): its indices must stay exact as floats.
constexpr std::size_t kMaxTraceTriangles = std::size_t(1) << 24;
constexpr std::uint32_t kNoTriangle = 0xFFFFFFFFu;

/// The hierarchy of the triangle list `indices` (three per triangle) over `points`; `normals`
/// is per point or null. Triangles with an index out of range or a zero area are left out.
/// Median splits along the longest axis of the centroids' bounds, at most 4 triangles a
/// leaf. Empty when no triangle remains or the mesh has more than kMaxTraceTriangles.
TraceMesh BuildTraceMesh(const glm::vec3* points, std::size_t pointCount, const glm::vec3* normals,
                         const std::uint32_t* indices, std::size_t indexCount);

struct TraceHit {
  float t = 0.0f;                          ///< distance along the ray, in units of |dir|
  std::uint32_t triangle = kNoTriangle;    ///< its index in the source index list
  float u = 0.0f, v = 0.0f;                ///< barycentrics of p1 and p2
  glm::vec3 normal{0.0f};                  ///< interpolated vertex normal, normalized
};

/// The nearest hit of the ray origin + t dir (t > 0) that is not triangle `skip`: the same
/// traversal as the GLSL's (the threaded order, Moller-Trumbore), for tests and tools.
bool IntersectTraceMesh(const TraceMesh& mesh, const glm::vec3& origin, const glm::vec3& dir, std::uint32_t skip, TraceHit& hit);

}  // namespace hdgltf::gl

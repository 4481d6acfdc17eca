// TraceMesh (traceMesh.h): the hierarchy's nearest hits are the brute-force nearest hits.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "traceMesh.h"

namespace hdgltf::gl {
namespace {

// A UV sphere of radius 1: (rings + 1) x (segments + 1) points, smooth normals.
void UvSphere(int rings, int segments, std::vector<glm::vec3>& points, std::vector<glm::vec3>& normals, std::vector<std::uint32_t>& indices) {
  for (int r = 0; r <= rings; ++r) {
    for (int s = 0; s <= segments; ++s) {
      const float theta = 3.14159265f * float(r) / float(rings), phi = 6.28318531f * float(s) / float(segments);
      points.emplace_back(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      normals.push_back(points.back());
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = std::uint32_t(r * (segments + 1) + s), b = a + std::uint32_t(segments + 1);
      for (std::uint32_t i : {a, b, a + 1, a + 1, b, b + 1}) indices.push_back(i);
    }
  }
}

TEST(TraceMesh, NearestHitsAreTheBruteForceNearestHits) {
  std::vector<glm::vec3> points, normals;
  std::vector<std::uint32_t> indices;
  UvSphere(24, 48, points, normals, indices);
  const TraceMesh mesh = BuildTraceMesh(points.data(), points.size(), normals.data(), indices.data(), indices.size());
  ASSERT_GT(mesh.NodeCount(), 1u);
  // Threaded and complete: each node's skip lies past it, and the leaves hold every
  // triangle once, 1 to 4 each, in order.
  std::size_t leafEnd = 0;
  for (std::size_t i = 0; i < mesh.NodeCount(); ++i) {
    const glm::ivec4 a = mesh.nodes[2 * i], b = mesh.nodes[2 * i + 1];
    EXPECT_GT(std::size_t(a.w), i);
    EXPECT_LE(std::size_t(a.w), mesh.NodeCount());
    if (b.w < 0) continue;
    EXPECT_EQ(std::size_t(b.w / 8), leafEnd);
    EXPECT_GE(b.w % 8, 1);
    EXPECT_LE(b.w % 8, 4);
    leafEnd += std::size_t(b.w % 8);
  }
  EXPECT_EQ(leafEnd, mesh.TriangleCount());
  // The north pole's zero-area triangles (sin 0 is exactly 0 there) are left out.
  EXPECT_EQ(mesh.TriangleCount(), indices.size() / 3 - 48);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    // From inside (as a refracted ray) and from outside.
    const glm::vec3 o = i % 2 ? glm::vec3(u(rng), u(rng), u(rng)) * 0.5f : glm::vec3(u(rng), u(rng), u(rng)) * 3.0f;
    const glm::vec3 d = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
    float best = INFINITY;
    std::uint32_t bestTri = kNoTriangle;
    for (std::size_t k = 0; k < mesh.TriangleCount(); ++k) {
      TraceMesh one;
      one.nodes = {glm::ivec4(glm::floatBitsToInt(glm::vec3(-2.0f)), 1), glm::ivec4(glm::floatBitsToInt(glm::vec3(2.0f)), 1)};
      one.triangles.assign(mesh.triangles.begin() + std::ptrdiff_t(6 * k), mesh.triangles.begin() + std::ptrdiff_t(6 * k + 6));
      TraceHit h;
      if (IntersectTraceMesh(one, o, d, kNoTriangle, h) && h.t < best) best = h.t, bestTri = h.triangle;
    }
    TraceHit hit;
    const bool found = IntersectTraceMesh(mesh, o, d, kNoTriangle, hit);
    ASSERT_EQ(found, std::isfinite(best)) << i;
    if (!found) continue;
    ++hits;
    EXPECT_EQ(hit.triangle, bestTri) << i;
    EXPECT_FLOAT_EQ(hit.t, best) << i;
    // The interpolated normal of a point on the sphere is close to the point's direction.
    EXPECT_GT(glm::dot(hit.normal, glm::normalize(o + hit.t * d)), 0.995f) << i;
    // Skipping the triangle hit finds the next surface, not the same one.
    TraceHit next;
    if (IntersectTraceMesh(mesh, o, d, hit.triangle, next)) {
      EXPECT_NE(next.triangle, hit.triangle);
    }
  }
  EXPECT_GT(hits, 1000);
}

TEST(TraceMesh, RejectsWhatCannotBeTraced) {
  const std::vector<glm::vec3> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<std::uint32_t> outOfRange = {0, 1, 3}, degenerate = {0, 1, 1};
  EXPECT_TRUE(BuildTraceMesh(points.data(), points.size(), nullptr, outOfRange.data(), 3).nodes.empty());
  EXPECT_TRUE(BuildTraceMesh(points.data(), points.size(), nullptr, degenerate.data(), 3).nodes.empty());
  const std::vector<std::uint32_t> one = {0, 1, 2};
  const TraceMesh m = BuildTraceMesh(points.data(), points.size(), nullptr, one.data(), 3);
  ASSERT_EQ(m.TriangleCount(), 1u);
  TraceHit hit;
  ASSERT_TRUE(IntersectTraceMesh(m, {0.25f, 0.25f, 1.0f}, {0.0f, 0.0f, -1.0f}, kNoTriangle, hit));
  EXPECT_FLOAT_EQ(hit.t, 1.0f);
  EXPECT_NEAR(hit.normal.z, 1.0f, 1e-6f);  // the face normal where the mesh has none
  EXPECT_FALSE(IntersectTraceMesh(m, {0.25f, 0.25f, 1.0f}, {0.0f, 0.0f, -1.0f}, 0, hit));
}

}  // namespace
}  // namespace hdgltf::gl

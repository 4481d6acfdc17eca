#include "subdivision.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gltfWriter.h"

using namespace hdgltf;
using namespace hdgltf::osd;

namespace {

// The generated cube as a Catmull-Clark control mesh of 6 quads over 24 split vertices.
SubdivInput Cube(int level) {
  const scenegen::MeshData m = scenegen::MakeCube(1.2f);
  SubdivInput in;
  in.topology.scheme = SubdivisionScheme::CatmullClark;
  for (int f = 0; f < 6; ++f) {
    in.topology.faceVertexCounts.push_back(4);
    for (int k = 0; k < 4; ++k) in.topology.faceVertexIndices.push_back(4 * f + k);
  }
  in.level = level;
  in.points = ValueArray<glm::vec3>(m.positions);
  in.st = {ValueArray<glm::vec2>(m.uvs)};
  return in;
}

bool Finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool AllFinite(const SubdivResult& r) {
  return std::all_of(r.points.begin(), r.points.end(), Finite) && std::all_of(r.normals.begin(), r.normals.end(), Finite);
}

}  // namespace

TEST(Subdivision, ErrorAgainstTheLimitFallsWithLevel) {
  SubdivisionCache cache;
  double lastMax = 1e9, lastMean = 1e9, lastNormal = 1e9;
  for (int level = 1; level <= 5; ++level) {
    auto r = Refine(Cube(level), cache);
    ASSERT_TRUE(r) << r.error().ToString();
    const LimitError e = MeasureLimitError(*r);
    std::printf("level %d: %zu triangles, max %.3e mean %.3e (of the diagonal), normals max %.2f mean %.3f deg\n", level,
                r->triangles.size() / 3, e.maxDistance, e.meanDistance, e.maxNormalDegrees, e.meanNormalDegrees);
    EXPECT_LT(e.maxDistance, lastMax) << level;
    EXPECT_LT(e.meanDistance, lastMean) << level;
    EXPECT_LT(e.meanNormalDegrees, lastNormal) << level;
    // Uniform refinement converges about 4x per level; demand at least 2x.
    if (level > 1) {
      EXPECT_LT(e.maxDistance, lastMax / 2.0) << level;
    }
    lastMax = e.maxDistance;
    lastMean = e.meanDistance;
    lastNormal = e.meanNormalDegrees;
  }
}

TEST(Subdivision, WeldsSeamsAndKeepsUvsFaceVarying) {
  SubdivisionCache cache;
  auto r = Refine(Cube(2), cache);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->triangles.size() / 3, 6u * 16u * 2u);  // 16 quads per face at level 2
  ASSERT_EQ(r->st.size(), 1u);
  // Each face keeps its own UV square: every UV stays inside [0, 1].
  for (const auto& uv : r->st[0]) {
    EXPECT_GE(uv.x, -1e-6f);
    EXPECT_LE(uv.x, 1.0f + 1e-6f);
  }
  // Welded: the surface is closed, so the limit shape is smaller than the cube everywhere.
  float maxY = -1e9f;
  for (const auto& p : r->points) maxY = std::max(maxY, p.y);
  EXPECT_LT(maxY, 0.6f);
  EXPECT_TRUE(AllFinite(*r));
}

TEST(Subdivision, SharpCreaseKeepsTheEdge) {
  SubdivisionCache cache;
  SubdivInput in = Cube(3);
  in.topology.subdivTags.creaseIndices = {8, 9, 10, 11, 8};  // the top face's boundary
  in.topology.subdivTags.creaseLengths = {5};
  in.topology.subdivTags.creaseWeights = {10.0f};
  auto r = Refine(in, cache);
  ASSERT_TRUE(r);
  float maxY = -1e9f;
  for (const auto& p : r->points) maxY = std::max(maxY, p.y);
  EXPECT_NEAR(maxY, 0.6f, 1e-5f);  // the creased top stays in its plane
}

TEST(Subdivision, MovingPointsReusesTheRefinerAndStencils) {
  SubdivisionCache cache;
  SubdivInput in = Cube(3);
  ASSERT_TRUE(Refine(in, cache));
  EXPECT_EQ(cache.GetRefinerBuildCount(), 1u);
  std::vector<glm::vec3> moved(in.points.begin(), in.points.end());
  for (auto& p : moved) p *= 2.0f;
  in.points = ValueArray<glm::vec3>(moved);
  auto r = Refine(in, cache);
  ASSERT_TRUE(r);
  EXPECT_EQ(cache.GetRefinerBuildCount(), 1u);  // same topology: no rebuild
  float maxY = -1e9f;
  for (const auto& p : r->points) maxY = std::max(maxY, p.y);
  EXPECT_GT(maxY, 0.6f);  // the new points were used
  ASSERT_TRUE(Refine(Cube(2), cache));
  EXPECT_EQ(cache.GetRefinerBuildCount(), 2u);  // another level is another refiner
  EXPECT_EQ(cache.GetEntryCount(), 2u);
}

TEST(Subdivision, LoopNeedsTriangles) {
  SubdivisionCache cache;
  SubdivInput in = Cube(1);
  in.topology.scheme = SubdivisionScheme::Loop;
  EXPECT_FALSE(Refine(in, cache));
  // The same cube as triangles refines with Loop.
  MeshTopology tris;
  tris.scheme = SubdivisionScheme::Loop;
  for (int f = 0; f < 6; ++f) {
    for (int k : {0, 1, 2, 0, 2, 3}) tris.faceVertexIndices.push_back(4 * f + k);
    tris.faceVertexCounts.insert(tris.faceVertexCounts.end(), {3, 3});
  }
  in.topology = tris;
  auto r = Refine(in, cache);
  ASSERT_TRUE(r) << r.error().ToString();
  EXPECT_EQ(r->triangles.size() / 3, 12u * 4u);
}

TEST(Subdivision, DegenerateMeshesNeverCrashOrProduceNaN) {
  SubdivisionCache cache;
  // A fan of 40 triangles around one vertex (valence 40), a zero-area triangle, an isolated
  // vertex and a non-manifold edge shared by three triangles.
  std::vector<glm::vec3> pts = {{0, 0, 0}};
  MeshTopology t;
  t.scheme = SubdivisionScheme::Loop;
  for (int i = 0; i < 40; ++i) {
    const double a = i * 6.283185307179586 / 40;
    pts.push_back({float(std::cos(a)), float(std::sin(a)), 0.0f});
  }
  for (int i = 0; i < 40; ++i) t.faceVertexIndices.insert(t.faceVertexIndices.end(), {0, 1 + i, 1 + (i + 1) % 40});
  const int base = int(pts.size());
  pts.insert(pts.end(), {{5, 0, 0}, {5, 0, 0}, {5, 0, 0}});                     // zero area
  t.faceVertexIndices.insert(t.faceVertexIndices.end(), {base, base + 1, base + 2});
  pts.push_back({9, 9, 9});                                                     // isolated
  const int nm = int(pts.size());
  pts.insert(pts.end(), {{0, 0, 3}, {1, 0, 3}, {0, 1, 3}, {0, -1, 3}, {0, 0, 4}});  // 3 faces on one edge
  t.faceVertexIndices.insert(t.faceVertexIndices.end(), {nm, nm + 1, nm + 2, nm + 1, nm, nm + 3, nm, nm + 1, nm + 4});
  t.faceVertexCounts.assign(t.faceVertexIndices.size() / 3, 3);
  SubdivInput in;
  in.topology = t;
  in.level = 2;
  in.points = ValueArray<glm::vec3>(pts);
  auto r = Refine(in, cache);
  if (r) {
    EXPECT_TRUE(AllFinite(*r));
    const LimitError e = MeasureLimitError(*r);
    EXPECT_TRUE(std::isfinite(e.maxDistance) && std::isfinite(e.maxNormalDegrees));
  } else {
    EXPECT_FALSE(r.error().message.empty());  // a clear reason; the caller draws it unrefined
  }
  // Very large and very small coordinates.
  for (float scale : {1e6f, 1e-6f}) {
    SubdivInput c = Cube(2);
    std::vector<glm::vec3> s(c.points.begin(), c.points.end());
    for (auto& p : s) p = p * scale + glm::vec3(scale * 3.0f);
    c.points = ValueArray<glm::vec3>(s);
    auto rc = Refine(c, cache);
    ASSERT_TRUE(rc);
    EXPECT_TRUE(AllFinite(*rc)) << scale;
    EXPECT_LT(MeasureLimitError(*rc).maxDistance, 0.1) << scale;  // relative: scale-free
  }
  // Non-finite input is refused, not propagated.
  SubdivInput bad = Cube(1);
  std::vector<glm::vec3> nanPts(bad.points.begin(), bad.points.end());
  nanPts[3].x = std::nanf("");
  bad.points = ValueArray<glm::vec3>(nanPts);
  EXPECT_FALSE(Refine(bad, cache));
}

TEST(Subdivision, UniformAndAdaptiveErrorsAtTriangleCentroidsFallWithLevel) {
  SubdivisionCache cache;
  double lastUniform = 1e9, lastAdaptive = 1e9;
  for (int level = 1; level <= 4; ++level) {
    SubdivInput in = Cube(level);
    in.computeParams = true;
    auto u = Refine(in, cache);
    auto a = RefineAdaptive(in, cache);
    ASSERT_TRUE(u && a);
    auto eu = MeasureSurfaceError(Cube(level), *u, cache);
    auto ea = MeasureSurfaceError(Cube(level), *a, cache);
    ASSERT_TRUE(eu) << eu.error().ToString();
    ASSERT_TRUE(ea) << ea.error().ToString();
    std::printf("level %d: uniform %zu tris max %.3e mean %.3e normal %.2f deg | adaptive %zu tris max %.3e mean %.3e normal %.2f deg\n",
                level, u->triangles.size() / 3, eu->maxDistance, eu->meanDistance, eu->meanNormalDegrees,
                a->triangles.size() / 3, ea->maxDistance, ea->meanDistance, ea->meanNormalDegrees);
    // Both converge; which is closer at a level depends on the shape (chords of points on the
    // limit cut inside a convex surface, refined vertices sit outside it).
    EXPECT_LT(eu->meanDistance, lastUniform);
    EXPECT_LT(ea->meanDistance, lastAdaptive / 2.0);
    EXPECT_EQ(a->triangles.size(), u->triangles.size());  // same budget: 2^level segments per edge
    EXPECT_TRUE(AllFinite(*a));
    lastUniform = eu->meanDistance;
    lastAdaptive = ea->meanDistance;
  }
}

TEST(Subdivision, AdaptiveVerticesLieOnTheLimit) {
  SubdivisionCache cache;
  auto a = RefineAdaptive(Cube(2), cache);
  ASSERT_TRUE(a);
  EXPECT_LT(MeasureLimitError(*a).maxDistance, 1e-7);
  EXPECT_TRUE(a->cornerParams.empty());  // only recorded when asked for
  ASSERT_EQ(a->tangents.size(), a->points.size());
  for (std::size_t i = 0; i < a->points.size(); ++i) {
    EXPECT_NEAR(glm::dot(glm::vec3(a->tangents[i]), a->normals[i]), 0.0f, 1e-4f);  // tangent frame from the limit
    EXPECT_NEAR(glm::length(glm::vec3(a->tangents[i])), 1.0f, 1e-4f);
  }
  ASSERT_EQ(a->st.size(), 1u);
  ASSERT_EQ(a->st[0].size(), a->points.size());
  // UVs come from the face-varying surface: they span each face's [0, 1] square.
  glm::vec2 lo(1e9f), hi(-1e9f);
  for (const auto& uv : a->st[0]) {
    lo = glm::min(lo, uv);
    hi = glm::max(hi, uv);
  }
  EXPECT_NEAR(lo.x, 0.0f, 1e-5f);
  EXPECT_NEAR(hi.x, 1.0f, 1e-5f);
  EXPECT_NEAR(hi.y, 1.0f, 1e-5f);
}

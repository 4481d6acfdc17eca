#pragma once
// Mesh refinement with OpenSubdiv (Far), the way Hydra's Storm does it: uniform refinement
// to a level, stencil tables for vertex data and one face-varying channel, normals from the
// limit surface. glTF splits vertices at UV seams; positions are welded here so the surface
// stays closed, and every other primvar (UVs, colors) interpolates face-varying, so seams
// stay where they were.
// Refiners and stencil tables are shared by every prim with the same (welded) topology,
// scheme, tags and level (SubdivisionCache); moving points reuses them.
// Thread safety: Refine and the cache may be used from many threads.
//   SubdivisionCache cache;
//   auto r = Refine(input, cache);   // r->triangles index r->points / r->normals / r->st[k]
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hdgltf/schema/meshTopology.h"
#include "hdgltf/schema/result.h"
#include "hdgltf/schema/value.h"

namespace hdgltf::osd {

struct SubdivInput {
  MeshTopology topology;                 ///< faces over the original (unwelded) vertices
  int level = 0;                         ///< 0..8
  ValueArray<glm::vec3> points;          ///< one per original vertex
  std::vector<ValueArray<glm::vec2>> st; ///< per original vertex; interpolated face-varying
  ValueArray<glm::vec4> color0;          ///< per original vertex (may be empty)
  bool computeParams = false;            ///< fill SubdivResult::cornerParams (error measurement)
};

/// The refined mesh, ready to draw: one output vertex per refined face-varying value.
struct SubdivResult {
  std::vector<glm::vec3> points;         ///< refined positions (level N, not projected to the limit)
  std::vector<glm::vec3> normals;        ///< limit-surface normals at the refined vertices
  std::vector<glm::vec4> tangents;       ///< limit dP/du, orthogonal to the normal; w = +1
  std::vector<glm::vec3> limitPoints;    ///< limit positions of the refined vertices
  std::vector<std::vector<glm::vec2>> st;
  std::vector<glm::vec4> color0;
  std::vector<std::uint32_t> triangles;
  int level = 0;
  bool adaptive = false;
  /// Per triangle corner: the base face and its (u, v) in Bfr's parameterization of that
  /// face, when known (all-quad Catmull-Clark meshes, and every adaptive result).
  struct Param {
    int face;
    float u, v;
  };
  std::vector<Param> cornerParams;
};

class SubdivisionCache {
 public:
  struct Entry;
  /// The shared refiner + stencils for a welded topology; builds it on first use.
  Expected<std::shared_ptr<const Entry>> Get(const MeshTopology& welded, int originalVertexCount,
                                             const std::vector<int>& fvarIndices, int level);
  /// How many refiners were built (tests check that moving points builds none).
  std::uint64_t GetRefinerBuildCount() const;
  std::size_t GetEntryCount() const;
  /// Forgets every entry (meshes that hold one keep it alive until they drop it).
  void Clear();

 private:
  mutable std::mutex _mutex;
  std::unordered_map<std::uint64_t, std::shared_ptr<const Entry>> _entries;
  std::uint64_t _builds = 0;
};

/// Refines `in` uniformly with OpenSubdiv Far (stencil tables). Errors (OpenSubdiv cannot
/// build the topology) leave the caller to draw the unrefined mesh; degenerate data never
/// produces NaN in the result.
Expected<SubdivResult> Refine(const SubdivInput& in, SubdivisionCache& cache);
/// Adaptive alternative: every base face is evaluated on the exact limit surface (OpenSubdiv
/// Bfr, which builds feature-adaptive patches) at 2^level segments per edge, so vertices lie
/// on the limit and normals are exact; UVs and colors come from the face-varying surfaces.
Expected<SubdivResult> RefineAdaptive(const SubdivInput& in, SubdivisionCache& cache);

/// OpenSubdiv's own work for the outputs Refine produces, nothing of ours around it: build
/// the refiner, refine uniformly, build the vertex and face-varying stencil tables, apply
/// them (points, UV sets) and evaluate the limit tangents (PrimvarRefiner::Limit). The floor
/// our Refine is measured against in `hdgltf bench subdivision`. Returns the refined vertex count.
Expected<std::size_t> RefineFloor(const SubdivInput& in);

/// Distance of the refined surface from the exact limit surface, measured at the refined
/// vertices (each against its own limit point, from OpenSubdiv's limit evaluation), relative
/// to the bounding-box diagonal; and the angle between refined face normals and the limit
/// normals at their corners.
struct LimitError {
  double maxDistance = 0, meanDistance = 0;  ///< / bbox diagonal
  double maxNormalDegrees = 0, meanNormalDegrees = 0;
};
LimitError MeasureLimitError(const SubdivResult& r);
/// The same quantities measured where both refinement modes can be compared: at every
/// output triangle's centroid against the exact limit point (Bfr) at the centroid's
/// parameter, normals against the limit normal there. Needs `r.cornerParams`.
Expected<LimitError> MeasureSurfaceError(const SubdivInput& in, const SubdivResult& r, SubdivisionCache& cache);

}  // namespace hdgltf::osd

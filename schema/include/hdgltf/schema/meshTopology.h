#pragma once
// MeshTopology: faces of a mesh as counts + vertex indices (Hydra's HdMeshTopology), with
// subdivision scheme, winding orientation, holes and subdivision tags.
//   MeshTopology t; t.faceVertexCounts = {3, 3}; t.faceVertexIndices = {0,1,2, 0,2,3};
//   if (auto ok = t.Validate(4); !ok) { ... ok.error().message ... }
#include <cstdint>
#include <vector>

#include "hdgltf/schema/result.h"

namespace hdgltf {

enum class SubdivisionScheme { None, CatmullClark, Loop, Bilinear };
enum class Orientation { RightHanded, LeftHanded };  ///< RightHanded = counter-clockwise front faces

HDGLTF_API const char* SubdivisionSchemeName(SubdivisionScheme s);

/// Subdivision tags (Hydra's PxOsdSubdivTags). Sharpness values are OpenSubdiv's (0 = smooth).
struct SubdivTags {
  enum class VertexBoundary { None, EdgeOnly, EdgeAndCorner };
  enum class FaceVaryingBoundary { None, CornersOnly, CornersPlus1, CornersPlus2, Boundaries, All };
  VertexBoundary vertexInterpolation = VertexBoundary::EdgeAndCorner;
  FaceVaryingBoundary faceVaryingInterpolation = FaceVaryingBoundary::CornersPlus1;
  std::vector<int> creaseIndices;   ///< concatenated vertex chains
  std::vector<int> creaseLengths;   ///< vertices per chain
  std::vector<float> creaseWeights; ///< one per chain or one per edge
  std::vector<int> cornerIndices;
  std::vector<float> cornerWeights;
};

struct HDGLTF_API MeshTopology {
  SubdivisionScheme scheme = SubdivisionScheme::None;
  Orientation orientation = Orientation::RightHanded;
  std::vector<int> faceVertexCounts;
  std::vector<int> faceVertexIndices;
  std::vector<int> holeIndices;  ///< faces not rendered
  SubdivTags subdivTags;

  std::size_t GetFaceCount() const { return faceVertexCounts.size(); }
  /// Checks counts >= 3, sum(counts) == indices.size(), 0 <= index < pointCount, holes in range.
  Expected<void> Validate(std::size_t pointCount) const;
  /// Triangle fan of every non-hole face, as index triples into the points.
  std::vector<std::uint32_t> Triangulate() const;
  /// 64-bit content hash (counts, indices, scheme, orientation, holes, tags), for sharing.
  std::uint64_t ComputeHash() const;
  bool operator==(const MeshTopology& o) const;
};

/// Linear curves (Hydra's HdBasisCurvesTopology with type linear): glTF LINES are
/// "segmented" (pairs), LINE_STRIP "nonperiodic", LINE_LOOP "periodic" (closed).
struct HDGLTF_API BasisCurvesTopology {
  enum class Wrap { Segmented, Nonperiodic, Periodic };
  Wrap wrap = Wrap::Nonperiodic;
  std::vector<int> curveVertexCounts;  ///< vertices per curve (segmented: 2 each)
  std::vector<int> curveIndices;       ///< into the points; empty = 0, 1, 2, ...
  /// Index pairs of every segment (GL_LINES); indices >= pointCount are dropped.
  std::vector<std::uint32_t> LineSegments(std::size_t pointCount) const;
};

}  // namespace hdgltf

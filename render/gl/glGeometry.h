#pragma once
// GlGeometry: the GPU vertex and index buffers of one mesh content, shared by every rprim
// whose arrays are the same (a glTF mesh placed by many nodes is uploaded once), like
// Hydra's instance registry for topology and primvar buffers. Identity is exact: the same
// source arrays (by storage, kept alive by the entry so no address is reused), the same
// triangulated indices (hashed, then compared) and the same uploaded attribute set.
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "glResources.h"
#include "shaderGen.h"
#include "hdgltf/schema/value.h"

namespace hdgltf::gl {

/// What a mesh uploads: its arrays and the attribute set its material reads.
struct GeometrySource {
  PrimitiveKind kind = PrimitiveKind::Triangles;
  ValueArray<glm::vec3> points, normals;
  ValueArray<glm::vec4> tangents, color0;
  ValueArray<glm::vec2> st[4];
  const std::vector<std::uint32_t>* indices = nullptr;
  PrimFeatures features;  // EffectiveFeatures of the material and the mesh
};

struct GlGeometry {
  VertexArrayHandle vao;
  BufferHandle positions, normals, color0, st[4], tangents, indices;
  GLsizei indexCount = 0;
  PrimitiveKind kind = PrimitiveKind::Triangles;
  std::uint32_t bits = 0;
  // The reference mode's ray-tracing copy of the triangles (traceMesh.h), made on the first
  // traced draw of a volume (glVolumeTrace.cpp): two buffer textures, nodes and triangles.
  BufferHandle traceNodes, traceTriangles;
  TextureHandle traceNodeTexture, traceTriangleTexture;
  int traceNodeCount = -1;  // -1: not built; 0: nothing to trace
  // The identity (and owners of the source arrays, so their addresses stay unique).
  ValueArray<glm::vec3> srcPoints, srcNormals;
  ValueArray<glm::vec4> srcTangents, srcColor0;
  ValueArray<glm::vec2> srcSt[4];
  std::vector<std::uint32_t> srcIndices;
};

class GlGeometryCache {
 public:
  /// The shared geometry of `src`; uploads it when no live entry matches (`uploaded` set).
  /// GL thread only.
  std::shared_ptr<GlGeometry> Acquire(const GeometrySource& src, bool& uploaded);
  /// Forgets entries no mesh holds any more (their GPU buffers are already freed).
  void Purge();
  std::size_t LiveCount() const;

 private:
  std::unordered_multimap<std::uint64_t, std::weak_ptr<GlGeometry>> _entries;
};

}  // namespace hdgltf::gl

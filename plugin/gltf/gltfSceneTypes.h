#pragma once
// The scene delegate's private records (one contract: what a translated glTF scene holds
// per node, rprim, instancer and texture). Included only by the delegate's own sources.
#include <memory>
#include <mutex>
#include <vector>

#include <glm/mat4x4.hpp>

#include "gltfSceneDelegate.h"
#include "imageDecoder.h"

namespace hdgltf::gltf {

// One rprim: a primitive of a mesh placed by a node. Arrays are shared between every
// instance of the same glTF primitive (a mesh used by several nodes has one topology).
struct GltfSceneDelegate::Mesh {
  int nodeIndex = -1;
  int meshIndex = -1, primIndex = -1;
  PrimPath instancerId;  // EXT_mesh_gpu_instancing: the node's instancer
  bool skinned = false;  // points are posed in world space; the node transform is ignored (§3.7.3.3)
  Token type;  // mesh, basisCurves (lines) or points
  // Shared with every instance of the glTF primitive until one needs its own (copy on write);
  // set where the record is made (TranslatePrimitives), so no empty one is made per prim first.
  std::shared_ptr<const MeshTopology> topology;
  Orientation orientation = Orientation::RightHanded;
  MeshTopology& MutableTopology() {
    if (topology.use_count() != 1) topology = std::make_shared<MeshTopology>(*topology);
    return const_cast<MeshTopology&>(*topology);
  }
  BasisCurvesTopology curves;
  ValueArray<glm::vec3> points, normals;
  ValueArray<glm::vec4> tangents;
  std::vector<ValueArray<glm::vec2>> texcoords;  // TEXCOORD_n
  ValueArray<glm::vec4> color0;
  PrimPath materialId;
  bool doubleSided = false;
  int defaultMaterial = -1;  // the primitive's own material (-1: the default); variants: _variantMeshes
  Range3d extent;
  int primId = 0;
  int refineLevel = 0;  // from extras.subdivision.level (docs/subdivision.md)
  bool adaptive = false;
};

// EXT_mesh_gpu_instancing on a node: per-instance TRS; the node's world places them all.
struct GltfSceneDelegate::Instancer {
  int nodeIndex = -1;
  ValueArray<glm::vec3> translations, scales;
  ValueArray<glm::vec4> rotations;
};

struct GltfSceneDelegate::Texture {
  int imageIndex = -1;
  Token colorSpace;
  std::once_flag once;
  std::shared_ptr<const ImageData> image;
};

struct GltfSceneDelegate::Node {
  int index = -1;
  int parent = -1;
  PrimPath path;
  glm::dmat4 local{1.0};
  glm::dmat4 world{1.0};
  bool visibleSelf = true;
  bool visible = true;
  std::vector<PrimPath> rprims;
  PrimPath camera, light;
};

// Shared arrays of one glTF primitive, converted once.
struct GltfSceneDelegate::PrimitiveArrays {
  Token type;
  std::shared_ptr<MeshTopology> topology = std::make_shared<MeshTopology>();  // orientation set per instance
  BasisCurvesTopology curves;
  ValueArray<glm::vec3> points, normals;
  ValueArray<glm::vec4> tangents;
  std::vector<ValueArray<glm::vec2>> texcoords;
  ValueArray<glm::vec4> color0;
  Range3d extent;
};

}  // namespace hdgltf::gltf

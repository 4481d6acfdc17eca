#pragma once
// Posing on the CPU, once at load: animation sampling (glTF 2.0 §3.11, Appendix C), morph
// targets (§3.7.2.2) and skins (§3.7.3). The render index receives posed points, normals
// and tangents, so every render delegate and writer sees the same pose.
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hdgltf/schema/result.h"

namespace tinygltf {
class Model;
class Node;
}

namespace hdgltf::gltf {

/// A node's local transform: its matrix, else T * R * S (§3.5.3).
glm::dmat4 NodeLocalTransform(const tinygltf::Node& node);

/// Samples every channel of every animation at `time` (seconds, clamped to each sampler's
/// keys) and writes the result into the nodes' translation/rotation/scale/weights.
/// LINEAR (slerp for rotations), STEP and CUBICSPLINE are supported. Returns how many
/// channels were applied; errors name the accessor or channel pointer.
Expected<int> ApplyAnimations(tinygltf::Model& model, double time, const std::string& file);

/// Global (world) transform of every node of the model, whether or not a scene uses it;
/// a node reached twice keeps its first transform (cycles are reported elsewhere).
std::vector<glm::dmat4> ComputeGlobalTransforms(const tinygltf::Model& model);

/// Vertex arrays of one primitive to pose in place (sizes are the primitive's vertex count).
struct DeformArrays {
  std::vector<glm::vec3> points, normals;
  std::vector<glm::vec4> tangents;  // empty when absent
};

/// Morph target weights of a node's mesh: node.weights, else mesh.weights, else zeros.
std::vector<double> MorphWeights(const tinygltf::Model& model, int nodeIndex);

/// Adds the weighted morph targets of primitive (mesh, prim). No-op with all-zero weights.
Expected<void> ApplyMorphTargets(const tinygltf::Model& model, int meshIndex, int primIndex, const std::vector<double>& weights,
                                 DeformArrays& arrays, const std::string& file);

/// Skins the primitive with the node's skin: points end in world space (the skinned mesh
/// node's own transform is ignored, §3.7.3.3). `globals` from ComputeGlobalTransforms.
Expected<void> ApplySkin(const tinygltf::Model& model, int nodeIndex, int meshIndex, int primIndex,
                         const std::vector<glm::dmat4>& globals, DeformArrays& arrays, const std::string& file);

}  // namespace hdgltf::gltf

#pragma once
// Tangent generation for normal-mapped primitives without TANGENT (glTF 2.0 §3.7.2.1:
// "When tangents are not specified, client implementations SHOULD calculate tangents
// using default MikkTSpace algorithms with the specified vertex positions, normals, and
// texture coordinates associated with the normal texture").
//
// Our own implementation of the published MikkTSpace method (M. Mikkelsen, "Simulation of
// Wrinkled Surfaces Revisited", 2008): per-face tangents from position/UV derivatives,
// projected onto each vertex's tangent plane, weighted by the corner angle, accumulated per
// (vertex, UV orientation) group, orthonormalized against the normal; the sign w comes from
// the accumulated bitangent. A vertex whose faces have opposite UV orientation (mirrored
// UVs) is split into one vertex per orientation, as MikkTSpace does. Debian has no
// MikkTSpace package; docs/architecture.md lists this among what we wrote ourselves.
//
// Convention: glTF's v points down the image, so the bitangent is -dP/dv; with it,
// bitangent = cross(normal, tangent.xyz) * w as §3.7.2.1 defines.
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace hdgltf::gltf {

struct GeneratedTangents {
  std::vector<glm::vec4> tangents;        ///< per vertex, original vertices then split copies
  std::vector<std::uint32_t> splitSource; ///< for each appended vertex: the vertex it copies
  std::vector<int> triangles;             ///< the triangle indices, remapped to the copies
};

/// `vertexCount` positions, normals and UVs; `triangles` holds three vertex indices per face
/// (all < vertexCount).
GeneratedTangents GenerateTangents(std::size_t vertexCount, const glm::vec3* positions, const glm::vec3* normals,
                                   const glm::vec2* uvs, const std::vector<int>& triangles);

}  // namespace hdgltf::gltf

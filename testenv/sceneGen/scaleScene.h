#pragma once
// Generated scenes for the large-scene benchmarks and tests: many nodes placing one-triangle
// meshes on a grid, in a flat, chain or balanced-tree hierarchy. Written as .gltf text with
// an embedded buffer, directly (no JSON DOM), so 10^6 nodes write in about a second.
#include <cstdint>
#include <string>

namespace hdgltf::scenegen {

enum class Hierarchy { Flat, Chain, Tree };

struct ScaleSceneSpec {
  Hierarchy hierarchy = Hierarchy::Flat;
  std::int64_t nodes = 1000;
  int meshes = 1;     ///< distinct geometries (each its own vertex data)
  int materials = 1;  ///< distinct materials (a mesh per geometry-material pair in use)
  int branching = 8;  ///< Tree: children per node
};

/// The hierarchy's name for tables: "flat", "chain", "tree".
const char* HierarchyName(Hierarchy h);
/// Parses "flat", "chain" or "tree"; false otherwise.
bool ParseHierarchy(const std::string& text, Hierarchy& out);

/// Node k is named "n<k>" and sits at grid cell k (row-major, side ceil(sqrt(nodes))) whatever the hierarchy:
/// locals are the differences to the parent's cell. Node k uses glTF mesh k % max(meshes,
/// materials); glTF mesh m reads geometry m % meshes and material m % materials.
std::string BuildScaleSceneText(const ScaleSceneSpec& spec);
bool WriteScaleScene(const ScaleSceneSpec& spec, const std::string& path);

}  // namespace hdgltf::scenegen

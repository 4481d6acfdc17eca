#pragma once
// Reads glTF accessors into float or integer arrays, with every bound checked (glTF 2.0
// §3.6.2, §3.6.2.3 sparse): any component type, normalized integers (§3.11 formulas),
// byteStride/interleaving, accessors without a bufferView (zeros) and sparse substitution.
// Errors name the JSON pointer ("/accessors/3/sparse/indices").
#include <cstdint>
#include <string>
#include <vector>

#include "hdgltf/schema/result.h"

namespace tinygltf {
class Model;
}

namespace hdgltf::gltf {

/// Reads accessor `index` as floats, `components` per element (1..16). Integer components
/// are converted with the normalization rule when `normalized` is set, else by value.
/// `expectedComponents` of 0 accepts the accessor's own count.
Expected<std::vector<float>> ReadAccessorFloats(const tinygltf::Model& model, int index, int expectedComponents,
                                                const std::string& file);
/// Reads a scalar integer accessor (indices); every value must be < `limit` (0 = no limit).
Expected<std::vector<std::uint32_t>> ReadAccessorIndices(const tinygltf::Model& model, int index, std::uint64_t limit,
                                                         const std::string& file);
/// Components of an accessor type (SCALAR 1 ... MAT4 16); 0 if unknown.
int AccessorComponents(int type);

}  // namespace hdgltf::gltf

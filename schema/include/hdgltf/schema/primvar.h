#pragma once
// Primvar descriptors: which named attributes a prim has, how they interpolate over the
// surface, and what role their values play (Hydra's HdPrimvarDescriptor).
#include <vector>

#include "hdgltf/schema/token.h"

namespace hdgltf {

enum class Interpolation { Constant, Uniform, Varying, Vertex, FaceVarying, Instance };
enum class PrimvarRole { None, Point, Normal, Vector, Color, TextureCoordinate };

HDGLTF_API const char* InterpolationName(Interpolation i);
HDGLTF_API const char* PrimvarRoleName(PrimvarRole r);

struct PrimvarDescriptor {
  Token name;                      ///< "points", "normals", "st0", "displayColor", ...
  Interpolation interpolation = Interpolation::Vertex;
  PrimvarRole role = PrimvarRole::None;
  bool indexed = false;            ///< values come with an index array
  bool operator==(const PrimvarDescriptor& o) const {
    return name == o.name && interpolation == o.interpolation && role == o.role &&
           indexed == o.indexed;
  }
};
using PrimvarDescriptorVector = std::vector<PrimvarDescriptor>;

}  // namespace hdgltf

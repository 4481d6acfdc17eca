#include "hdgltf/schema/value.h"

#include <type_traits>

#include "hdgltf/schema/primvar.h"

namespace hdgltf {

const char* ValueTypeName(const Value& v) {
  return std::visit(
      [](const auto& x) -> const char* {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::monostate>) return "empty";
        else if constexpr (std::is_same_v<T, bool>) return "bool";
        else if constexpr (std::is_same_v<T, int>) return "int";
        else if constexpr (std::is_same_v<T, float>) return "float";
        else if constexpr (std::is_same_v<T, double>) return "double";
        else if constexpr (std::is_same_v<T, std::string>) return "string";
        else if constexpr (std::is_same_v<T, Token>) return "token";
        else if constexpr (std::is_same_v<T, PrimPath>) return "path";
        else if constexpr (std::is_same_v<T, glm::vec2>) return "vec2";
        else if constexpr (std::is_same_v<T, glm::vec3>) return "vec3";
        else if constexpr (std::is_same_v<T, glm::vec4>) return "vec4";
        else if constexpr (std::is_same_v<T, glm::mat3>) return "mat3";
        else if constexpr (std::is_same_v<T, glm::mat4>) return "mat4";
        else if constexpr (std::is_same_v<T, glm::dmat4>) return "dmat4";
        else if constexpr (std::is_same_v<T, ValueArray<int>>) return "int[]";
        else if constexpr (std::is_same_v<T, ValueArray<float>>) return "float[]";
        else if constexpr (std::is_same_v<T, ValueArray<glm::vec2>>) return "vec2[]";
        else if constexpr (std::is_same_v<T, ValueArray<glm::vec3>>) return "vec3[]";
        else if constexpr (std::is_same_v<T, ValueArray<glm::vec4>>) return "vec4[]";
        else return "image";
      },
      v);
}

const char* InterpolationName(Interpolation i) {
  switch (i) {
    case Interpolation::Constant: return "constant";
    case Interpolation::Uniform: return "uniform";
    case Interpolation::Varying: return "varying";
    case Interpolation::Vertex: return "vertex";
    case Interpolation::FaceVarying: return "faceVarying";
    case Interpolation::Instance: return "instance";
  }
  return "?";
}

const char* PrimvarRoleName(PrimvarRole r) {
  switch (r) {
    case PrimvarRole::None: return "";
    case PrimvarRole::Point: return "point";
    case PrimvarRole::Normal: return "normal";
    case PrimvarRole::Vector: return "vector";
    case PrimvarRole::Color: return "color";
    case PrimvarRole::TextureCoordinate: return "textureCoordinate";
  }
  return "?";
}

}  // namespace hdgltf

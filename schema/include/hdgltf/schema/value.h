#pragma once
// Value: the variant of everything a scene delegate hands over through Get(id, key) and
// material parameters. Arrays are shared and immutable (copying a Value never copies data).
// Units and spaces are those of the key that produced the value (documented per key).
//   Value v = glm::vec3(1, 0, 0);  if (auto* c = v.Get<glm::vec3>()) { ... }
#include <cstdint>
#include <algorithm>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hdgltf/schema/primPath.h"
#include "hdgltf/schema/token.h"

namespace hdgltf {

/// Shared immutable array (Hydra's VtArray role). Cheap to copy; never mutated once made.
template <class T>
class ValueArray {
 public:
  ValueArray() = default;
  explicit ValueArray(std::vector<T> data) {
    auto owned = std::make_shared<const std::vector<T>>(std::move(data));
    _data = owned->data();
    _size = owned->size();
    _owner = std::move(owned);
  }
  /// A view of `size` elements at `data` with no copy; `owner` keeps the memory alive
  /// (e.g. a scene delegate's parsed buffer when an accessor's layout matches T).
  ValueArray(std::shared_ptr<const void> owner, const T* data, std::size_t size)
      : _owner(std::move(owner)), _data(size ? data : nullptr), _size(data ? size : 0) {}
  std::size_t size() const { return _size; }
  bool empty() const { return _size == 0; }
  const T* data() const { return _data; }
  const T& operator[](std::size_t i) const { return _data[i]; }
  const T* begin() const { return _data; }
  const T* end() const { return _data + _size; }
  /// A copy of the elements.
  std::vector<T> vector() const { return std::vector<T>(begin(), end()); }
  bool operator==(const ValueArray& o) const {
    return (_data == o._data && _size == o._size) || (_size == o._size && std::equal(begin(), end(), o.begin()));
  }

 private:
  std::shared_ptr<const void> _owner;
  const T* _data = nullptr;
  std::size_t _size = 0;
};

/// Decoded pixels handed from a scene delegate to a render delegate (texture bprims).
/// Channel values are in the image's own encoding; `colorSpace` says which (never guessed).
struct ImageData {
  enum class Format { UInt8, UInt16, Float32 };
  int width = 0;
  int height = 0;
  int channels = 0;          ///< 1..4
  Format format = Format::UInt8;
  Token colorSpace;          ///< e.g. "srgb_texture" or "raw"
  std::vector<std::uint8_t> pixels;  ///< rows top to bottom, tightly packed
};

using Value = std::variant<std::monostate, bool, int, float, double, std::string, Token, PrimPath,
                           glm::vec2, glm::vec3, glm::vec4, glm::mat3, glm::mat4, glm::dmat4,
                           ValueArray<int>, ValueArray<float>, ValueArray<glm::vec2>,
                           ValueArray<glm::vec3>, ValueArray<glm::vec4>,
                           std::shared_ptr<const ImageData>>;

/// Pointer to the held T, or nullptr when the value holds another type.
template <class T>
const T* ValueGet(const Value& v) {
  return std::get_if<T>(&v);
}

/// The held T, or `fallback` when the value holds another type.
template <class T>
T ValueGetOr(const Value& v, T fallback) {
  const T* p = std::get_if<T>(&v);
  return p ? *p : fallback;
}

inline bool ValueIsEmpty(const Value& v) { return std::holds_alternative<std::monostate>(v); }

/// Human-readable type name of the held alternative ("vec3", "float[]", "empty").
HDGLTF_API const char* ValueTypeName(const Value& v);

}  // namespace hdgltf

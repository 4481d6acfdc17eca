#pragma once
// Token: an interned, immutable string. Equality and hashing are pointer operations.
// Thread safety: construction from a string is safe from any thread; tokens are never freed.
//   Token t("surface");  if (t == Token("surface")) { ... }  t.GetString() == "surface"
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

#include "hdgltf/schema/api.h"

namespace hdgltf {

class HDGLTF_API Token {
 public:
  Token() = default;  ///< the empty token
  explicit Token(std::string_view s);
  Token(const char* s) : Token(std::string_view(s)) {}  // NOLINT: literals read naturally

  const std::string& GetString() const { return _rep ? *_rep : EmptyString(); }
  const char* GetText() const { return GetString().c_str(); }
  bool IsEmpty() const { return _rep == nullptr; }
  std::size_t Hash() const { return std::hash<const void*>()(_rep); }

  bool operator==(const Token& o) const { return _rep == o._rep; }
  bool operator!=(const Token& o) const { return _rep != o._rep; }
  /// Lexicographic order of the strings (stable across runs, unlike pointer order).
  bool operator<(const Token& o) const { return GetString() < o.GetString(); }

  /// Number of distinct tokens interned so far (for tests and statistics).
  static std::size_t InternedCount();
  /// Makes room for `count` more distinct tokens at once (see PrimPath::ReserveInterned).
  static void ReserveInterned(std::size_t count);

 private:
  static const std::string& EmptyString();
  const std::string* _rep = nullptr;
};

HDGLTF_API std::ostream& operator<<(std::ostream& os, const Token& t);

}  // namespace hdgltf

template <>
struct std::hash<hdgltf::Token> {
  std::size_t operator()(const hdgltf::Token& t) const noexcept { return t.Hash(); }
};

#pragma once
// PrimPath: an interned, absolute, hierarchical prim path ("/Scene/Helmet/mesh0").
// Each path element is a Token; a path is one interned node (parent, name), so paths share
// their prefixes as Hydra's SdfPath does: memory per path is constant, whatever its depth.
// Equality and hashing are pointer operations; ordering (the string order) costs
// O(log² depth) at most, through skip links; the string form is built on first request.
// Thread safe.
//   PrimPath p = PrimPath::Parse("/World/Box").value();
//   p.GetParent() == PrimPath::Parse("/World").value();  p.AppendChild("mesh0");
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "hdgltf/schema/result.h"
#include "hdgltf/schema/token.h"

namespace hdgltf {

class HDGLTF_API PrimPath {
 public:
  PrimPath() = default;  ///< the empty (invalid) path
  /// The absolute root path "/".
  static PrimPath AbsoluteRoot();
  /// Parses "/a/b"; each element must match [A-Za-z_][A-Za-z0-9_]*. "/" is the root.
  static Expected<PrimPath> Parse(std::string_view text);
  /// Turns arbitrary text (a glTF name) into a valid element: other characters become '_',
  /// a leading digit gets a '_' prefix, empty text becomes `fallback`.
  static std::string MakeValidName(std::string_view text, std::string_view fallback = "prim");
  static bool IsValidName(std::string_view name);

  /// Child path; precondition: IsValidName(name) and !IsEmpty().
  PrimPath AppendChild(const Token& name) const;
  PrimPath AppendChild(std::string_view name) const { return AppendChild(Token(name)); }
  PrimPath AppendChild(const char* name) const { return AppendChild(Token(name)); }
  PrimPath AppendChild(const std::string& name) const { return AppendChild(Token(name)); }

  PrimPath GetParent() const;     ///< root's parent is empty
  const Token& GetName() const;   ///< last element; empty for the root
  /// The text form ("/a/b"), built on the first call and kept (O(depth) characters):
  /// meant for messages and output, not for walking deep hierarchies.
  const std::string& GetString() const;
  /// Writes the text form without keeping it.
  void AppendString(std::string& out) const;
  std::size_t GetElementCount() const;  ///< 0 for root
  bool IsEmpty() const { return _node == nullptr; }
  bool IsRoot() const;
  bool HasPrefix(const PrimPath& prefix) const;  ///< true if prefix is this path or an ancestor, O(log² depth)
  /// The ancestor with `elementCount` elements (this path when equal; empty when larger).
  PrimPath GetAncestor(std::size_t elementCount) const;

  bool operator==(const PrimPath& o) const { return _node == o._node; }
  bool operator!=(const PrimPath& o) const { return _node != o._node; }
  /// The order of GetString(), without building strings: an ancestor sorts before its
  /// descendants, siblings by name.
  bool operator<(const PrimPath& o) const { return Compare(*this, o) < 0; }
  static int Compare(const PrimPath& a, const PrimPath& b);
  /// Sorts `paths` into operator< order in time linear in the distinct nodes of their
  /// ancestor trees (plus sorting each node's children by name): the way to order many
  /// paths of a deep hierarchy, where pairwise comparisons walk ancestors.
  static void Sort(std::vector<PrimPath>& paths);
  /// Number of distinct paths interned so far (statistics, tests).
  static std::size_t InternedCount();
  /// Makes room for `count` more interned paths at once (a loader about to create many),
  /// so the table does not grow, rehashing every path so far, while they are added.
  static void ReserveInterned(std::size_t count);
  std::size_t Hash() const { return std::hash<const void*>()(_node); }

  struct Node;

 private:
  explicit PrimPath(const Node* n) : _node(n) {}
  const Node* _node = nullptr;
};

HDGLTF_API std::ostream& operator<<(std::ostream& os, const PrimPath& p);

}  // namespace hdgltf

template <>
struct std::hash<hdgltf::PrimPath> {
  std::size_t operator()(const hdgltf::PrimPath& p) const noexcept { return p.Hash(); }
};

#include "hdgltf/schema/primPath.h"

#include <map>
#include <mutex>
#include <ostream>
#include <shared_mutex>

namespace hdgltf {

struct PrimPath::Node {
  const Node* parent = nullptr;
  Token name;
  std::string text;
  std::size_t depth = 0;
};

namespace {

struct PathTable {
  std::shared_mutex mutex;
  // Keyed by (parent, name); std::map nodes never move, so Node addresses are stable.
  std::map<std::pair<const void*, const void*>, PrimPath::Node> nodes;
  PrimPath::Node root;
  PathTable() { root.text = "/"; }
};

PathTable& Table() {
  static PathTable* table = new PathTable();  // never destroyed: paths outlive statics
  return *table;
}

}  // namespace

PrimPath PrimPath::AbsoluteRoot() { return PrimPath(&Table().root); }

bool PrimPath::IsValidName(std::string_view name) {
  if (name.empty()) return false;
  auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!alpha(name[0])) return false;
  for (char c : name) {
    if (!alpha(c) && !digit(c)) return false;
  }
  return true;
}

std::string PrimPath::MakeValidName(std::string_view text, std::string_view fallback) {
  std::string out;
  out.reserve(text.size() + 1);
  for (char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    out.push_back(ok ? c : '_');
  }
  if (out.empty()) out = std::string(fallback);
  if (out[0] >= '0' && out[0] <= '9') out.insert(out.begin(), '_');
  return out;
}

Expected<PrimPath> PrimPath::Parse(std::string_view text) {
  if (text.empty() || text[0] != '/') {
    return MakeError(ErrorCode::InvalidValue, "prim path must be absolute: '" + std::string(text) + "'");
  }
  PrimPath p = AbsoluteRoot();
  std::size_t i = 1;
  while (i < text.size()) {
    std::size_t j = text.find('/', i);
    if (j == std::string_view::npos) j = text.size();
    std::string_view elem = text.substr(i, j - i);
    if (!IsValidName(elem)) {
      return MakeError(ErrorCode::InvalidValue,
                       "invalid prim path element '" + std::string(elem) + "' in '" + std::string(text) + "'");
    }
    p = p.AppendChild(Token(elem));
    i = j + 1;
    if (j + 1 == text.size()) {
      return MakeError(ErrorCode::InvalidValue, "prim path has a trailing '/': '" + std::string(text) + "'");
    }
  }
  return p;
}

PrimPath PrimPath::AppendChild(const Token& name) const {
  assert(_node && IsValidName(name.GetString()));
  PathTable& t = Table();
  const auto key = std::make_pair(static_cast<const void*>(_node), static_cast<const void*>(&name.GetString()));
  {
    std::shared_lock lock(t.mutex);
    auto it = t.nodes.find(key);
    if (it != t.nodes.end()) return PrimPath(&it->second);
  }
  std::unique_lock lock(t.mutex);
  auto [it, inserted] = t.nodes.try_emplace(key);
  if (inserted) {
    Node& n = it->second;
    n.parent = _node;
    n.name = name;
    n.depth = _node->depth + 1;
    n.text = (_node->parent == nullptr ? std::string("/") : _node->text + "/") + name.GetString();
  }
  return PrimPath(&it->second);
}

PrimPath PrimPath::GetParent() const { return _node ? PrimPath(_node->parent) : PrimPath(); }

const Token& PrimPath::GetName() const {
  static const Token kEmpty;
  return _node ? _node->name : kEmpty;
}

const std::string& PrimPath::GetString() const {
  static const std::string kEmpty;
  return _node ? _node->text : kEmpty;
}

std::size_t PrimPath::GetElementCount() const { return _node ? _node->depth : 0; }

bool PrimPath::IsRoot() const { return _node && _node->parent == nullptr; }

bool PrimPath::HasPrefix(const PrimPath& prefix) const {
  if (!_node || !prefix._node || prefix._node->depth > _node->depth) return false;
  const Node* n = _node;
  while (n && n->depth > prefix._node->depth) n = n->parent;
  return n == prefix._node;
}

std::ostream& operator<<(std::ostream& os, const PrimPath& p) { return os << p.GetString(); }

}  // namespace hdgltf

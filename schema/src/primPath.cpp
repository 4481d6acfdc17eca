#include "hdgltf/schema/primPath.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cstdint>
#include <memory>
#include <mutex>
#include <ostream>
#include <shared_mutex>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "internTable.h"

namespace hdgltf {

// One interned path: its parent, its last element and a skip link to an ancestor higher
// up (at SkipDepth(depth)), which makes ancestor queries O(log depth) instead of O(depth).
struct PrimPath::Node {
  const Node* parent = nullptr;
  const Node* skip = nullptr;
  Token name;
  std::size_t depth = 0;
  mutable std::atomic<const std::string*> text{nullptr};  // built on demand, never freed
};

namespace {

struct Key {
  const void* parent;
  const void* name;
};
struct KeyEq {
  bool operator()(const Key& a, const Key& b) const { return a.parent == b.parent && a.name == b.name; }
};
std::size_t HashOf(const Key& k) {
  const auto a = std::uint64_t(reinterpret_cast<std::uintptr_t>(k.parent)), b = std::uint64_t(reinterpret_cast<std::uintptr_t>(k.name));
  return detail::MixBits(a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2)));
}

struct PathTable {
  std::shared_mutex mutex;
  detail::InternTable<Key, PrimPath::Node, KeyEq> index;
  // The nodes, in blocks that never move (a PrimPath is a Node*).
  static constexpr std::size_t kBlock = 4096;
  std::vector<std::unique_ptr<PrimPath::Node[]>> blocks;
  std::size_t used = kBlock;  // in the last block
  PrimPath::Node root;
  PathTable() { root.text.store(new std::string("/")); }
  PrimPath::Node* NewNode() {
    if (used == kBlock) {
      blocks.push_back(std::make_unique<PrimPath::Node[]>(kBlock));
      used = 0;
    }
    return &blocks.back()[used++];
  }
};

PathTable& Table() {
  static PathTable* table = new PathTable();  // never destroyed: paths outlive statics
  return *table;
}

// Skip depths of a deterministic skip list over the ancestor chain: an even depth skips to
// itself with its lowest set bit cleared, an odd one to just above the depth its
// predecessor's skip would reach. Together with the walk below, any ancestor is reached in
// O(log depth) steps (the skip-list scheme of Myers' "An applicative random-access stack").
std::size_t ClearLowestBit(std::size_t n) { return n & (n - 1); }
std::size_t SkipDepth(std::size_t depth) {
  if (depth < 2) return 0;
  return (depth & 1) ? ClearLowestBit(ClearLowestBit(depth - 1)) + 1 : ClearLowestBit(depth);
}

// The ancestor of n at `target` (<= n->depth).
const PrimPath::Node* AncestorAt(const PrimPath::Node* n, std::size_t target) {
  while (n && n->depth > target) {
    const std::size_t skip = SkipDepth(n->depth), skipOfParent = SkipDepth(n->depth - 1);
    // Take the skip unless it overshoots, or the parent's skip gets further without overshooting.
    const bool take = n->skip && (skip == target || (skip > target && !(skipOfParent + 2 < skip && skipOfParent >= target)));
    n = take ? n->skip : n->parent;
  }
  return n;
}

}  // namespace

PrimPath PrimPath::AbsoluteRoot() { return PrimPath(&Table().root); }

std::size_t PrimPath::InternedCount() {
  PathTable& t = Table();
  std::shared_lock lock(t.mutex);
  return t.index.Size() + 1;
}

void PrimPath::ReserveInterned(std::size_t count) {
  PathTable& t = Table();
  std::unique_lock lock(t.mutex);
  t.index.Reserve(count);
}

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
  const Key key{_node, &name.GetString()};
  const std::size_t hash = HashOf(key);
  {
    std::shared_lock lock(t.mutex);
    if (Node* n = t.index.Find(key, hash)) return PrimPath(n);
  }
  std::unique_lock lock(t.mutex);
  if (Node* n = t.index.Find(key, hash)) return PrimPath(n);  // added meanwhile
  Node* n = t.NewNode();
  n->parent = _node;
  n->name = name;
  n->depth = _node->depth + 1;
  n->skip = AncestorAt(_node, SkipDepth(n->depth));
  t.index.Insert(key, hash, n);
  return PrimPath(n);
}

PrimPath PrimPath::GetParent() const { return _node ? PrimPath(_node->parent) : PrimPath(); }

PrimPath PrimPath::GetAncestor(std::size_t elementCount) const {
  if (!_node || elementCount > _node->depth) return PrimPath();
  return PrimPath(AncestorAt(_node, elementCount));
}

const Token& PrimPath::GetName() const {
  static const Token kEmpty;
  return _node ? _node->name : kEmpty;
}

void PrimPath::AppendString(std::string& out) const {
  if (!_node) return;
  if (const std::string* cached = _node->text.load(std::memory_order_acquire)) {
    out += *cached;
    return;
  }
  // Two walks up the chain: the length, then the elements written back to front.
  std::size_t length = 0;
  for (const Node* n = _node; n && n->parent; n = n->parent) length += 1 + n->name.GetString().size();
  std::size_t at = out.size() + length;
  out.resize(at);
  for (const Node* n = _node; n && n->parent; n = n->parent) {
    const std::string& name = n->name.GetString();
    at -= name.size();
    out.replace(at, name.size(), name);
    out[--at] = '/';
  }
}

const std::string& PrimPath::GetString() const {
  static const std::string kEmpty;
  if (!_node) return kEmpty;
  if (const std::string* cached = _node->text.load(std::memory_order_acquire)) return *cached;
  auto* built = new std::string();
  AppendString(*built);
  const std::string* expected = nullptr;
  if (!_node->text.compare_exchange_strong(expected, built, std::memory_order_acq_rel)) {
    delete built;  // another thread built it first
    return *expected;
  }
  return *built;
}

std::size_t PrimPath::GetElementCount() const { return _node ? _node->depth : 0; }

bool PrimPath::IsRoot() const { return _node && _node->parent == nullptr; }

bool PrimPath::HasPrefix(const PrimPath& prefix) const {
  if (!_node || !prefix._node || prefix._node->depth > _node->depth) return false;
  return AncestorAt(_node, prefix._node->depth) == prefix._node;
}

int PrimPath::Compare(const PrimPath& a, const PrimPath& b) {
  const Node* x = a._node;
  const Node* y = b._node;
  if (x == y) return 0;
  if (!x) return -1;  // the empty path sorts first, as its empty string does
  if (!y) return 1;
  // '/' sorts below every name character, so the string order is the element-wise order
  // with an ancestor before its descendants.
  if (x->depth > y->depth) {
    x = AncestorAt(x, y->depth);
    if (x == y) return 1;
  } else if (y->depth > x->depth) {
    y = AncestorAt(y, x->depth);
    if (x == y) return -1;
  }
  // Same depth, different nodes: climb to the children of the common ancestor.
  while (x->parent != y->parent) {
    if (x->skip != y->skip) {
      x = x->skip;
      y = y->skip;
    } else {
      x = x->parent;
      y = y->parent;
    }
  }
  return x->name.GetString() < y->name.GetString() ? -1 : 1;
}

void PrimPath::Sort(std::vector<PrimPath>& paths) {
  // Shallow paths compare in a few steps: a plain sort is fastest.
  std::size_t deepest = 0;
  for (const PrimPath& p : paths) deepest = std::max(deepest, p.GetElementCount());
  if (paths.size() < 256) {
    std::sort(paths.begin(), paths.end());
    return;
  }
  if (deepest <= 48) {
    // Shallow paths: sort their strings, written once into one buffer (operator< is the
    // string order). Pairwise Compare would chase ancestor links at every step.
    std::string text;
    std::vector<std::pair<std::size_t, std::size_t>> spans;  // offset, length
    spans.reserve(paths.size());
    for (const PrimPath& p : paths) {
      const std::size_t at = text.size();
      p.AppendString(text);
      spans.push_back({at, text.size() - at});
    }
    // Past the prefix every string shares, the next 8 bytes (big-endian, zero-padded: a
    // shorter string sorts first) decide most comparisons without reading the buffer.
    const std::string_view all(text);
    const std::string_view first = all.substr(spans[0].first, spans[0].second);
    std::size_t common = first.size();
    for (const auto& [at, length] : spans) {
      const std::string_view v = all.substr(at, length);
      std::size_t k = 0;
      while (k < common && k < v.size() && v[k] == first[k]) ++k;
      common = k;
    }
    struct Keyed {
      std::uint64_t head;
      std::string_view tail;
      PrimPath path;
    };
    std::vector<Keyed> keyed;
    keyed.reserve(paths.size());
    for (std::size_t i = 0; i < paths.size(); ++i) {
      const std::string_view v = all.substr(spans[i].first + common, spans[i].second - common);
      std::uint64_t head = 0;
      for (std::size_t k = 0; k < 8; ++k) head = (head << 8) | (k < v.size() ? std::uint8_t(v[k]) : 0u);
      keyed.push_back({head, v.size() > 8 ? v.substr(8) : std::string_view(), paths[i]});
    }
    std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) { return a.head != b.head ? a.head < b.head : a.tail < b.tail; });
    for (std::size_t i = 0; i < paths.size(); ++i) paths[i] = keyed[i].path;
    return;
  }
  // The union of the paths' ancestor chains as a tree (each chain stops at the first node
  // already linked), numbered in depth-first order with children by name: that order is
  // operator<'s. Then the paths are sorted by their numbers.
  std::unordered_map<const Node*, std::vector<const Node*>> children;
  std::unordered_set<const Node*> linked;
  const Node* root = &Table().root;
  for (const PrimPath& p : paths) {
    for (const Node* n = p._node; n && n->parent; n = n->parent) {
      if (!linked.insert(n).second) break;
      children[n->parent].push_back(n);
    }
  }
  std::unordered_map<const Node*, std::size_t> rank;
  rank.reserve(linked.size() + 1);
  std::vector<const Node*> stack{root};
  std::size_t next = 1;  // 0: the empty path
  while (!stack.empty()) {
    const Node* n = stack.back();
    stack.pop_back();
    rank[n] = next++;
    auto it = children.find(n);
    if (it == children.end()) continue;
    std::vector<const Node*>& kids = it->second;
    std::sort(kids.begin(), kids.end(), [](const Node* a, const Node* b) { return a->name.GetString() > b->name.GetString(); });
    stack.insert(stack.end(), kids.begin(), kids.end());  // reversed: the smallest name pops first
  }
  std::vector<std::pair<std::size_t, PrimPath>> keyed;
  keyed.reserve(paths.size());
  for (const PrimPath& p : paths) keyed.push_back({p._node ? rank.at(p._node) : 0, p});
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < paths.size(); ++i) paths[i] = keyed[i].second;
}

std::ostream& operator<<(std::ostream& os, const PrimPath& p) {
  std::string s;
  p.AppendString(s);
  return os << s;
}

}  // namespace hdgltf

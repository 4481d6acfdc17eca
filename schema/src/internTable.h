#pragma once
// The table behind Token and PrimPath interning (private to schema/src): keys to stable
// pointers, open addressing with linear probing in one flat array. A probe reads one slot
// (key, hash and pointer side by side) instead of walking a bucket's chain of separately
// allocated nodes, and growing moves slots without rehashing their keys. On large scenes
// (10^5-10^6 names and paths) the node-based std::unordered_map spent half of interning in
// cache misses on its chains (docs/benchmarks.md#interning-names-and-paths-in-a-flat-table).
//
// Not thread safe: the callers hold their table's lock (shared for Find, exclusive for
// Insert and Reserve).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hdgltf::detail {

/// `Key` is compared with `Eq` after the stored hash matches; `Value*` is what the table
/// hands out (never null in a used slot: a null value marks an empty slot).
template <class Key, class Value, class Eq>
class InternTable {
 public:
  InternTable() { _slots.resize(kMinCapacity); }

  Value* Find(const Key& key, std::size_t hash) const {
    const std::size_t mask = _slots.size() - 1;
    for (std::size_t i = hash & mask;; i = (i + 1) & mask) {
      const Slot& s = _slots[i];
      if (!s.value) return nullptr;
      if (s.hash == hash && Eq()(s.key, key)) return s.value;
    }
  }

  /// Adds `key` (absent: the caller has just looked) with its value.
  void Insert(const Key& key, std::size_t hash, Value* value) {
    if ((_size + 1) * kLoadDen > _slots.size() * kLoadNum) Grow(_slots.size() * 2);
    Place(Slot{key, hash, value});
    ++_size;
  }

  /// Room for `count` more keys without growing.
  void Reserve(std::size_t count) {
    std::size_t want = _slots.size();
    while ((_size + count) * kLoadDen > want * kLoadNum) want *= 2;
    if (want != _slots.size()) Grow(want);
  }

  std::size_t Size() const { return _size; }

 private:
  struct Slot {
    Key key{};
    std::size_t hash = 0;
    Value* value = nullptr;
  };
  static constexpr std::size_t kMinCapacity = 1024;        // a power of two
  static constexpr std::size_t kLoadNum = 5, kLoadDen = 8;  // at most 5/8 full

  void Place(const Slot& slot) {
    const std::size_t mask = _slots.size() - 1;
    std::size_t i = slot.hash & mask;
    while (_slots[i].value) i = (i + 1) & mask;
    _slots[i] = slot;
  }

  void Grow(std::size_t capacity) {
    std::vector<Slot> old(capacity);
    old.swap(_slots);
    for (const Slot& s : old) {
      if (s.value) Place(s);
    }
  }

  std::vector<Slot> _slots;
  std::size_t _size = 0;
};

/// A 64-bit finalizer (splitmix64's): every input bit reaches the low bits a mask keeps.
inline std::size_t MixBits(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 31;
  return std::size_t(x);
}

}  // namespace hdgltf::detail

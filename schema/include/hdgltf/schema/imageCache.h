#pragma once
// ImageCache: decoded images kept between scene loads, so that jobs of one process that read
// the same image (a turntable's frames, assets sharing a texture library) decode it once.
// A least-recently-used map with a byte budget; thread safe. Keys are the scene delegate's
// (ours: a 128-bit hash of the encoded bytes, their size and the decode parameters), so
// the same bytes hit whatever file or buffer they came from.
//   auto cache = std::make_shared<hdgltf::ImageCache>(512u << 20);
//   SceneLoadOptions options;  options.imageCache = cache;   // on every Load
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "hdgltf/schema/api.h"
#include "hdgltf/schema/value.h"

namespace hdgltf {

class HDGLTF_API ImageCache {
 public:
  struct Stats {
    std::uint64_t hits = 0, misses = 0, evictions = 0;
    std::size_t bytes = 0;    ///< pixel bytes the cache holds
    std::size_t entries = 0;
  };
  /// `budgetBytes`: the most pixel bytes held; an image larger than the budget is not kept.
  explicit ImageCache(std::size_t budgetBytes) : _budget(budgetBytes) {}

  /// The image stored under `key`, or null (counted as a hit or a miss).
  std::shared_ptr<const ImageData> Find(const std::string& key);
  /// Stores `image` as the most recent entry, evicting the least recent ones past the budget.
  void Insert(const std::string& key, std::shared_ptr<const ImageData> image);
  Stats GetStats() const;
  std::size_t GetBudget() const { return _budget; }

 private:
  using Lru = std::list<std::pair<std::string, std::shared_ptr<const ImageData>>>;
  void EvictLocked();

  mutable std::mutex _mutex;
  std::size_t _budget;
  Lru _lru;  // most recent first
  std::unordered_map<std::string, Lru::iterator> _index;
  Stats _stats;
};

}  // namespace hdgltf

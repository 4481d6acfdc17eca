#include "hdgltf/schema/imageCache.h"

namespace hdgltf {

std::shared_ptr<const ImageData> ImageCache::Find(const std::string& key) {
  std::lock_guard lock(_mutex);
  auto it = _index.find(key);
  if (it == _index.end()) {
    ++_stats.misses;
    return nullptr;
  }
  ++_stats.hits;
  _lru.splice(_lru.begin(), _lru, it->second);
  return it->second->second;
}

void ImageCache::Insert(const std::string& key, std::shared_ptr<const ImageData> image) {
  if (!image) return;
  const std::size_t bytes = image->pixels.size();
  std::lock_guard lock(_mutex);
  if (bytes > _budget) return;
  if (auto it = _index.find(key); it != _index.end()) {
    _stats.bytes -= it->second->second->pixels.size();
    _lru.erase(it->second);
    _index.erase(it);
  }
  _lru.emplace_front(key, std::move(image));
  _index[key] = _lru.begin();
  _stats.bytes += bytes;
  EvictLocked();
}

void ImageCache::EvictLocked() {
  while (_stats.bytes > _budget && !_lru.empty()) {
    _stats.bytes -= _lru.back().second->pixels.size();
    _index.erase(_lru.back().first);
    _lru.pop_back();
    ++_stats.evictions;
  }
  _stats.entries = _lru.size();
}

ImageCache::Stats ImageCache::GetStats() const {
  std::lock_guard lock(_mutex);
  Stats s = _stats;
  s.entries = _lru.size();
  return s;
}

}  // namespace hdgltf

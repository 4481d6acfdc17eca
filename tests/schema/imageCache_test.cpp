#include "hdgltf/schema/imageCache.h"

#include <gtest/gtest.h>

namespace hdgltf {
namespace {

std::shared_ptr<const ImageData> Image(std::size_t bytes) {
  auto img = std::make_shared<ImageData>();
  img->width = int(bytes);
  img->height = 1;
  img->channels = 1;
  img->pixels.assign(bytes, 7);
  return img;
}

TEST(ImageCache, KeepsTheMostRecentWithinItsBudget) {
  ImageCache cache(100);
  cache.Insert("a", Image(40));
  cache.Insert("b", Image(40));
  ASSERT_TRUE(cache.Find("a"));  // a is now the most recent
  cache.Insert("c", Image(40));  // 120 > 100: b, the least recent, goes
  EXPECT_TRUE(cache.Find("a"));
  EXPECT_FALSE(cache.Find("b"));
  EXPECT_TRUE(cache.Find("c"));
  const ImageCache::Stats s = cache.GetStats();
  EXPECT_EQ(s.bytes, 80u);
  EXPECT_EQ(s.entries, 2u);
  EXPECT_EQ(s.evictions, 1u);
  EXPECT_EQ(s.hits, 3u);
  EXPECT_EQ(s.misses, 1u);
}

TEST(ImageCache, NeverHoldsMoreThanItsBudget) {
  ImageCache cache(1000);
  for (int i = 0; i < 200; ++i) {
    cache.Insert("k" + std::to_string(i % 37), Image(std::size_t(10 + (i * 53) % 300)));
    ASSERT_LE(cache.GetStats().bytes, 1000u);
  }
  cache.Insert("huge", Image(1001));  // larger than the budget: not kept, nothing evicted for it
  EXPECT_FALSE(cache.Find("huge"));
  EXPECT_GT(cache.GetStats().entries, 0u);
}

TEST(ImageCache, ReplacingAKeyCountsItsBytesOnce) {
  ImageCache cache(100);
  cache.Insert("a", Image(60));
  cache.Insert("a", Image(30));
  EXPECT_EQ(cache.GetStats().bytes, 30u);
  EXPECT_EQ(cache.Find("a")->pixels.size(), 30u);
}

}  // namespace
}  // namespace hdgltf

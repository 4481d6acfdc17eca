#include "hdgltf/schema/value.h"

#include <gtest/gtest.h>

using namespace hdgltf;

TEST(Value, HoldsAndReturnsTypedData) {
  Value v = glm::vec3(1, 2, 3);
  ASSERT_NE(ValueGet<glm::vec3>(v), nullptr);
  EXPECT_EQ(ValueGet<glm::vec3>(v)->y, 2.0f);
  EXPECT_EQ(ValueGet<float>(v), nullptr);
  EXPECT_STREQ(ValueTypeName(v), "vec3");
  EXPECT_EQ(ValueGetOr(v, 1.0f), 1.0f);
  EXPECT_TRUE(ValueIsEmpty(Value()));
}

TEST(Value, ArraysAreSharedNotCopied) {
  ValueArray<float> a(std::vector<float>{1, 2, 3});
  Value v = a;
  const auto* held = ValueGet<ValueArray<float>>(v);
  ASSERT_NE(held, nullptr);
  EXPECT_EQ(held->data(), a.data());  // same storage
  EXPECT_EQ(held->size(), 3u);
  EXPECT_STREQ(ValueTypeName(v), "float[]");
}

TEST(Value, EmptyArrayIsSafe) {
  ValueArray<glm::vec2> e;
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(e.size(), 0u);
  EXPECT_EQ(e.begin(), e.end());
}

#include "accessorReader.h"

#include <gtest/gtest.h>

#include <cstring>

#include <tiny_gltf.h>

using namespace hdgltf;
using namespace hdgltf::gltf;

namespace {
// A model with one buffer holding `bytes` and one view over all of it.
tinygltf::Model ModelWith(const std::vector<std::uint8_t>& bytes, std::size_t stride = 0) {
  tinygltf::Model m;
  tinygltf::Buffer b;
  b.data = bytes;
  m.buffers.push_back(b);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteLength = bytes.size();
  v.byteStride = stride;
  m.bufferViews.push_back(v);
  return m;
}

tinygltf::Accessor Acc(int componentType, int type, std::size_t count, bool normalized = false, std::size_t offset = 0) {
  tinygltf::Accessor a;
  a.bufferView = 0;
  a.componentType = componentType;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  a.byteOffset = offset;
  return a;
}
}  // namespace

TEST(AccessorReader, NormalizedIntegersFollowTheSpecFormulas) {
  auto m = ModelWith({0, 127, 129, 255});  // as signed bytes: 0, 127, -127, -1
  m.accessors.push_back(Acc(TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_TYPE_SCALAR, 4, true));
  m.accessors.push_back(Acc(TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_SCALAR, 4, true));
  auto s = ReadAccessorFloats(m, 0, 1, "f");
  ASSERT_TRUE(s);
  EXPECT_FLOAT_EQ((*s)[1], 1.0f);
  EXPECT_FLOAT_EQ((*s)[2], -1.0f);
  EXPECT_FLOAT_EQ((*s)[3], -1.0f / 127.0f);
  auto u = ReadAccessorFloats(m, 1, 1, "f");
  ASSERT_TRUE(u);
  EXPECT_FLOAT_EQ((*u)[3], 1.0f);
  EXPECT_FLOAT_EQ((*u)[1], 127.0f / 255.0f);
}

TEST(AccessorReader, ByteStrideReadsInterleavedData) {
  // Two VEC2 floats per 16-byte element: read the first pair only.
  std::vector<float> f = {1, 2, 99, 99, 3, 4, 99, 99};
  std::vector<std::uint8_t> bytes(f.size() * 4);
  std::memcpy(bytes.data(), f.data(), bytes.size());
  auto m = ModelWith(bytes, 16);
  m.accessors.push_back(Acc(TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 2));
  auto r = ReadAccessorFloats(m, 0, 2, "f");
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, (std::vector<float>{1, 2, 3, 4}));
}

TEST(AccessorReader, SparseValuesReplaceBaseValues) {
  // Base: 4 floats 0..3; sparse: index 2 -> 42. Indices (u8) at offset 16, values at 20.
  std::vector<std::uint8_t> bytes(24, 0);
  const float base[4] = {0, 1, 2, 3};
  std::memcpy(bytes.data(), base, 16);
  bytes[16] = 2;
  const float v = 42;
  std::memcpy(bytes.data() + 20, &v, 4);
  auto m = ModelWith(bytes);
  tinygltf::Accessor a = Acc(TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 4);
  a.sparse.isSparse = true;
  a.sparse.count = 1;
  a.sparse.indices.bufferView = 0;
  a.sparse.indices.byteOffset = 16;
  a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  a.sparse.values.bufferView = 0;
  a.sparse.values.byteOffset = 20;
  m.accessors.push_back(a);
  auto r = ReadAccessorFloats(m, 0, 1, "f");
  ASSERT_TRUE(r) << r.error().ToString();
  EXPECT_EQ(*r, (std::vector<float>{0, 1, 42, 3}));
}

TEST(AccessorReader, ReadingPastTheViewIsAnErrorNotACrash) {
  auto m = ModelWith(std::vector<std::uint8_t>(12, 0));
  m.accessors.push_back(Acc(TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 2));
  auto r = ReadAccessorFloats(m, 0, 3, "x.gltf");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::OutOfBounds);
  EXPECT_EQ(r.error().jsonPointer, "/accessors/0");
  EXPECT_EQ(r.error().file, "x.gltf");
}

TEST(AccessorReader, HugeCountIsRejectedBeforeAllocating) {
  auto m = ModelWith(std::vector<std::uint8_t>(12, 0));
  m.accessors.push_back(Acc(TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, std::size_t(1) << 40));
  auto r = ReadAccessorFloats(m, 0, 3, "f");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().jsonPointer, "/accessors/0/count");
}

TEST(AccessorReader, IndicesMustStayBelowTheVertexCount) {
  auto m = ModelWith({0, 1, 5, 0});
  m.accessors.push_back(Acc(TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_SCALAR, 3));
  EXPECT_TRUE(ReadAccessorIndices(m, 0, 6, "f"));
  auto r = ReadAccessorIndices(m, 0, 3, "f");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("index 5"), std::string::npos);
}

TEST(AccessorReader, WrongTypeIsReported) {
  auto m = ModelWith(std::vector<std::uint8_t>(24, 0));
  m.accessors.push_back(Acc(TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 3));
  auto r = ReadAccessorFloats(m, 0, 3, "f");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().jsonPointer, "/accessors/0/type");
}

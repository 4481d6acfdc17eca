#include "hdgltf/schema/meshTopology.h"

#include <gtest/gtest.h>

using namespace hdgltf;

namespace {
MeshTopology Quad() {
  MeshTopology t;
  t.faceVertexCounts = {4};
  t.faceVertexIndices = {0, 1, 2, 3};
  return t;
}
}  // namespace

TEST(MeshTopology, ValidTopologyValidates) { EXPECT_TRUE(Quad().Validate(4)); }

TEST(MeshTopology, IndexOutOfRangeIsAnError) {
  auto ok = Quad().Validate(3);
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::OutOfBounds);
  EXPECT_NE(ok.error().message.find("faceVertexIndices[3]"), std::string::npos);
}

TEST(MeshTopology, CountMismatchIsAnError) {
  MeshTopology t = Quad();
  t.faceVertexCounts = {3};
  EXPECT_FALSE(t.Validate(4));
  t.faceVertexCounts = {2, 2};
  EXPECT_FALSE(t.Validate(4));
}

TEST(MeshTopology, TriangulatesFansAndSkipsHoles) {
  MeshTopology t;
  t.faceVertexCounts = {4, 3};
  t.faceVertexIndices = {0, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(t.Triangulate(), (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 4, 5, 6}));
  t.holeIndices = {0};
  EXPECT_EQ(t.Triangulate(), (std::vector<std::uint32_t>{4, 5, 6}));
}

TEST(MeshTopology, HashSeparatesTopologies) {
  MeshTopology a = Quad(), b = Quad();
  EXPECT_EQ(a.ComputeHash(), b.ComputeHash());
  EXPECT_TRUE(a == b);
  b.orientation = Orientation::LeftHanded;
  EXPECT_NE(a.ComputeHash(), b.ComputeHash());
  b = Quad();
  b.scheme = SubdivisionScheme::CatmullClark;
  EXPECT_NE(a.ComputeHash(), b.ComputeHash());
  EXPECT_STREQ(SubdivisionSchemeName(b.scheme), "catmullClark");
}

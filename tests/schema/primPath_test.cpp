#include "hdgltf/schema/primPath.h"

#include <gtest/gtest.h>

using hdgltf::PrimPath;

TEST(PrimPath, ParsesAbsolutePaths) {
  auto p = PrimPath::Parse("/World/Box/mesh0");
  ASSERT_TRUE(p);
  EXPECT_EQ(p->GetString(), "/World/Box/mesh0");
  EXPECT_EQ(p->GetName().GetString(), "mesh0");
  EXPECT_EQ(p->GetElementCount(), 3u);
  EXPECT_EQ(p->GetParent().GetString(), "/World/Box");
  EXPECT_TRUE(PrimPath::Parse("/")->IsRoot());
}

TEST(PrimPath, RejectsInvalidPaths) {
  for (const char* bad : {"", "World", "/World/", "/9abc", "/a b", "/a//b", "/a-b"}) {
    auto p = PrimPath::Parse(bad);
    EXPECT_FALSE(p) << bad;
    if (!p) {
      EXPECT_FALSE(p.error().message.empty());
    }
  }
}

TEST(PrimPath, IsInternedSoEqualPathsCompareByIdentity) {
  const PrimPath a = PrimPath::Parse("/A/B").value();
  const PrimPath b = PrimPath::AbsoluteRoot().AppendChild("A").AppendChild("B");
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.Hash(), b.Hash());
  EXPECT_NE(a, PrimPath::Parse("/A/C").value());
}

TEST(PrimPath, HasPrefixFollowsTheHierarchy) {
  const PrimPath a = PrimPath::Parse("/A/B/C").value();
  EXPECT_TRUE(a.HasPrefix(PrimPath::Parse("/A").value()));
  EXPECT_TRUE(a.HasPrefix(a));
  EXPECT_TRUE(a.HasPrefix(PrimPath::AbsoluteRoot()));
  EXPECT_FALSE(a.HasPrefix(PrimPath::Parse("/A/C").value()));
  EXPECT_FALSE(PrimPath::Parse("/A").value().HasPrefix(a));
}

TEST(PrimPath, MakeValidNameSanitizesGltfNames) {
  EXPECT_EQ(PrimPath::MakeValidName("Damaged Helmet.001"), "Damaged_Helmet_001");
  EXPECT_EQ(PrimPath::MakeValidName("3d"), "_3d");
  EXPECT_EQ(PrimPath::MakeValidName("", "node"), "node");
  EXPECT_TRUE(PrimPath::IsValidName(PrimPath::MakeValidName("ü-ñ")));
}

TEST(PrimPath, EmptyPathIsNotRoot) {
  PrimPath e;
  EXPECT_TRUE(e.IsEmpty());
  EXPECT_FALSE(e.IsRoot());
  EXPECT_EQ(e.GetString(), "");
  EXPECT_TRUE(PrimPath::AbsoluteRoot().GetParent().IsEmpty());
}

#include "hdgltf/schema/changeTracker.h"

#include <gtest/gtest.h>

using namespace hdgltf;

TEST(ChangeTracker, DirtyBitsFollowHydraLayout) {
  // Hydra's HdChangeTracker::RprimDirtyBits positions (changeTracker.h).
  EXPECT_EQ(RprimDirtyBits::InitRepr, 1u << 0);
  EXPECT_EQ(RprimDirtyBits::Varying, 1u << 1);
  EXPECT_EQ(RprimDirtyBits::DirtyPoints, 1u << 5);
  EXPECT_EQ(RprimDirtyBits::DirtyTopology, 1u << 8);
  EXPECT_EQ(RprimDirtyBits::DirtyTransform, 1u << 9);
  EXPECT_EQ(RprimDirtyBits::DirtyInstanceIndex, 1u << 17);
  EXPECT_EQ(RprimDirtyBits::DirtyVolumeField, 1u << 22);
  EXPECT_EQ(RprimDirtyBits::AllDirty, ~DirtyBits(RprimDirtyBits::Varying));
  EXPECT_EQ(MaterialDirtyBits::DirtyParams, 1u << 2);
  EXPECT_EQ(MaterialDirtyBits::DirtyResource, 1u << 3);
}

TEST(ChangeTracker, MarkingSetsBitsAndBumpsVersion) {
  ChangeTracker t;
  const PrimPath a = PrimPath::Parse("/a").value();
  t.PrimInserted(PrimKind::Rprim, a, RprimDirtyBits::Clean);
  const auto v0 = t.GetVersion(PrimKind::Rprim, a);
  const auto s0 = t.GetSceneStateVersion();
  t.MarkRprimDirty(a, RprimDirtyBits::DirtyTransform);
  EXPECT_EQ(t.GetDirtyBits(PrimKind::Rprim, a), DirtyBits(RprimDirtyBits::DirtyTransform));
  EXPECT_GT(t.GetVersion(PrimKind::Rprim, a), v0);
  EXPECT_GT(t.GetSceneStateVersion(), s0);
  EXPECT_EQ(t.GetDirtyPrims(PrimKind::Rprim), std::vector<PrimPath>{a});
}

TEST(ChangeTracker, MarkCleanLeavesOnlyVaryingForRprims) {
  ChangeTracker t;
  const PrimPath a = PrimPath::Parse("/a").value();
  t.PrimInserted(PrimKind::Rprim, a, RprimDirtyBits::AllDirty);
  t.MarkClean(PrimKind::Rprim, a);
  EXPECT_EQ(t.GetDirtyBits(PrimKind::Rprim, a), DirtyBits(RprimDirtyBits::Varying));
  EXPECT_TRUE(t.GetDirtyPrims(PrimKind::Rprim).empty());
}

TEST(ChangeTracker, UnknownPrimsAreIgnored) {
  ChangeTracker t;
  t.MarkRprimDirty(PrimPath::Parse("/nope").value(), RprimDirtyBits::DirtyPoints);
  EXPECT_EQ(t.GetVersion(PrimKind::Rprim, PrimPath::Parse("/nope").value()), 0u);
  EXPECT_TRUE(t.GetDirtyPrims(PrimKind::Rprim).empty());
}

TEST(ChangeTracker, ToStringNamesBits) {
  EXPECT_EQ(RprimDirtyBits::ToString(RprimDirtyBits::DirtyPoints | RprimDirtyBits::DirtyTransform),
            "DirtyPoints|DirtyTransform");
  EXPECT_EQ(RprimDirtyBits::ToString(0), "Clean");
}

// The dirty list SyncAll walks: each dirty prim once, then forgotten until marked again;
// removed prims are skipped, and a prim cleaned with bits remaining stays listed.
TEST(ChangeTracker, TakeDirtyPrimsListsEachMarkedPrimOnce) {
  ChangeTracker t;
  const PrimPath a = PrimPath::Parse("/a").value(), b = PrimPath::Parse("/b").value(), c = PrimPath::Parse("/c").value();
  for (const PrimPath& p : {a, b, c}) t.PrimInserted(PrimKind::Rprim, p, RprimDirtyBits::AllDirty);
  t.MarkRprimDirty(a, RprimDirtyBits::DirtyPoints);  // already listed: not twice
  t.PrimRemoved(PrimKind::Rprim, c);
  auto sorted = [](std::vector<PrimPath> v) {
    PrimPath::Sort(v);
    return v;
  };
  EXPECT_EQ(sorted(t.TakeDirtyPrims(PrimKind::Rprim)), (std::vector<PrimPath>{a, b}));
  for (const PrimPath& p : {a, b}) t.MarkClean(PrimKind::Rprim, p, p == b ? DirtyBits(RprimDirtyBits::CustomBitsBegin) : 0);
  EXPECT_EQ(t.GetDirtyPrims(PrimKind::Rprim), std::vector<PrimPath>{b});
  EXPECT_EQ(t.TakeDirtyPrims(PrimKind::Rprim), std::vector<PrimPath>{b});
  t.MarkClean(PrimKind::Rprim, b);
  EXPECT_TRUE(t.TakeDirtyPrims(PrimKind::Rprim).empty());
  // Removed and inserted again before a take: listed twice, returned once.
  t.PrimInserted(PrimKind::Rprim, c, RprimDirtyBits::AllDirty);
  t.PrimRemoved(PrimKind::Rprim, c);
  t.PrimInserted(PrimKind::Rprim, c, RprimDirtyBits::AllDirty);
  EXPECT_EQ(t.TakeDirtyPrims(PrimKind::Rprim), std::vector<PrimPath>{c});
  t.MarkRprimDirty(a, RprimDirtyBits::DirtyTransform);
  t.MarkAllRprimsDirty(RprimDirtyBits::DirtyDisplayStyle);
  EXPECT_EQ(sorted(t.TakeDirtyPrims(PrimKind::Rprim)), (std::vector<PrimPath>{a, b, c}));
}

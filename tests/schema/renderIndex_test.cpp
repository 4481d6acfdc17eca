#include "hdgltf/schema/renderIndex.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <glm/gtc/matrix_transform.hpp>

#include "../support/fakeDelegates.h"

using namespace hdgltf;
using namespace hdgltf::test;

namespace {
int Count(const SyncLog& log, const std::string& e) {
  return int(std::count(log.events.begin(), log.events.end(), e));
}
}  // namespace

TEST(RenderIndex, InsertCreatesPrimsThroughTheRenderDelegate) {
  FakeRenderDelegate rd;
  FakeSceneDelegate sd;
  RenderIndex index(rd);
  EXPECT_TRUE(index.InsertRprim(PrimTypeTokens().mesh, &sd, P("/a")));
  EXPECT_FALSE(index.InsertRprim(PrimTypeTokens().mesh, &sd, P("/a")));         // id taken
  EXPECT_FALSE(index.InsertRprim(PrimTypeTokens().basisCurves, &sd, P("/b")));  // unsupported
  EXPECT_NE(index.GetRprim(P("/a")), nullptr);
  EXPECT_EQ(index.GetRprimType(P("/a")), PrimTypeTokens().mesh);
  EXPECT_EQ(index.GetSceneDelegateFor(P("/a")), &sd);
}

TEST(RenderIndex, MarkingOnePrimDirtySyncsExactlyThatPrim) {
  FakeRenderDelegate rd;
  FakeSceneDelegate sd;
  RenderIndex index(rd);
  for (const char* p : {"/a", "/b", "/c", "/d"}) index.InsertRprim(PrimTypeTokens().mesh, &sd, P(p));
  EXPECT_EQ(index.SyncAll(), 4u);
  rd.log.events.clear();
  EXPECT_EQ(index.SyncAll(), 0u);  // nothing dirty, nothing synced
  sd.transforms[P("/c")] = glm::translate(glm::dmat4(1.0), glm::dvec3(1, 2, 3));
  index.GetChangeTracker().MarkRprimDirty(P("/c"), RprimDirtyBits::DirtyTransform);
  EXPECT_EQ(index.SyncAll(), 1u);
  ASSERT_EQ(rd.log.events, std::vector<std::string>{"rprim:/c"});
  EXPECT_EQ(rd.log.lastBits["rprim:/c"], DirtyBits(RprimDirtyBits::DirtyTransform));
  EXPECT_EQ(static_cast<FakeRprim*>(index.GetRprim(P("/c")))->transform[3].y, 2.0);
  EXPECT_EQ(index.GetRprim(P("/c"))->GetSyncCount(), 2u);
  EXPECT_EQ(index.GetRprim(P("/a"))->GetSyncCount(), 1u);
}

TEST(RenderIndex, SyncsBprimsThenSprimsThenRprims) {
  FakeRenderDelegate rd;
  RenderIndex index(rd);
  index.InsertRprim(PrimTypeTokens().mesh, nullptr, P("/mesh"));
  index.InsertSprim(PrimTypeTokens().material, nullptr, P("/mat"));
  index.InsertBprim(PrimTypeTokens().texture, nullptr, P("/tex"));
  index.SyncAll();
  ASSERT_EQ(rd.log.events.size(), 3u);
  EXPECT_EQ(rd.log.events[0], "bprim:/tex");
  EXPECT_EQ(rd.log.events[1], "sprim:/mat");
  EXPECT_EQ(rd.log.events[2], "rprim:/mesh");
}

TEST(RenderIndex, ManyPrimsSyncInParallelEachOnce) {
  FakeRenderDelegate rd;
  RenderIndex index(rd);
  for (int i = 0; i < 500; ++i) index.InsertRprim(PrimTypeTokens().mesh, nullptr, P("/root").AppendChild("m" + std::to_string(i)));
  EXPECT_EQ(index.SyncAll(), 500u);
  EXPECT_EQ(rd.log.events.size(), 500u);
  EXPECT_EQ(Count(rd.log, "rprim:/root/m42"), 1);
}

TEST(RenderIndex, RemovedPrimsAreGoneAndNotSynced) {
  FakeRenderDelegate rd;
  RenderIndex index(rd);
  index.InsertRprim(PrimTypeTokens().mesh, nullptr, P("/a"));
  index.RemoveRprim(P("/a"));
  EXPECT_EQ(index.GetRprim(P("/a")), nullptr);
  EXPECT_EQ(index.SyncAll(), 0u);
  EXPECT_TRUE(index.GetRprimIds().empty());
}

TEST(RenderIndex, ChangedRenderSettingsMarkDisplayStyleOnce) {
  FakeRenderDelegate rd;
  RenderIndex index(rd);
  index.InsertRprim(PrimTypeTokens().mesh, nullptr, P("/a"));
  index.SyncAll();
  rd.SetRenderSetting(RenderSettingsTokens().refineLevel, 2);
  rd.log.events.clear();
  EXPECT_EQ(index.SyncAll(), 1u);
  EXPECT_EQ(rd.log.lastBits["rprim:/a"], DirtyBits(RprimDirtyBits::DirtyDisplayStyle));
  rd.SetRenderSetting(RenderSettingsTokens().refineLevel, 2);  // same value: no change
  EXPECT_EQ(index.SyncAll(), 0u);
}

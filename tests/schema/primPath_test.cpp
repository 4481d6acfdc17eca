#include "hdgltf/schema/primPath.h"

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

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

TEST(PrimPath, OrderIsTheStringOrder) {
  // Names chosen so that element order and character order could disagree ('/' vs '_').
  std::vector<std::string> texts = {"/a", "/a/b", "/a_b", "/ab", "/a/b/c", "/a/b_c", "/a/bc", "/b", "/A", "/a0/x", "/a/b/c/d/e",
                                    "/a/b/c/d/f", "/a/c/c/d/e", "/_", "/a/b/a", "/a/a/z"};
  std::vector<PrimPath> paths;
  for (const auto& t : texts) paths.push_back(PrimPath::Parse(t).value());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    for (std::size_t j = 0; j < paths.size(); ++j) {
      EXPECT_EQ(paths[i] < paths[j], texts[i] < texts[j]) << texts[i] << " vs " << texts[j];
    }
  }
  EXPECT_FALSE(PrimPath() < PrimPath());
  EXPECT_TRUE(PrimPath() < PrimPath::AbsoluteRoot());
}

TEST(PrimPath, SortGivesTheStringOrderForManyPaths) {
  // Sort's three ways: fewer than 256 paths, shallow ones (sorted by their strings, past
  // their shared prefix), and deep ones (ranked over their ancestor tree). Names share long
  // prefixes and differ past the first 8 bytes, next to '_' and digits ('/' sorts first).
  std::vector<PrimPath> shallow{PrimPath(), PrimPath::AbsoluteRoot()};
  const PrimPath base = PrimPath::Parse("/Scene/group_with_a_long_name").value();
  for (int i = 0; i < 1500; ++i) {
    const PrimPath n = base.AppendChild("node_" + std::to_string(i % 37) + "_suffix" + std::to_string(i));
    shallow.push_back(n);
    if (i % 3 == 0) shallow.push_back(n.AppendChild("prim" + std::to_string(i % 5)));
    if (i % 7 == 0) shallow.push_back(n.AppendChild("node_").AppendChild("x"));
  }
  PrimPath deep = PrimPath::Parse("/Scene").value();
  std::vector<PrimPath> deepSet;
  for (int d = 0; d < 60; ++d) {
    deep = deep.AppendChild(d % 2 ? "a" : "a_");
    for (int k = 0; k < 6; ++k) deepSet.push_back(deep.AppendChild("leaf" + std::to_string((k * 7) % 6)));
  }
  for (std::vector<PrimPath> paths : {std::vector<PrimPath>(shallow.begin(), shallow.begin() + 200), shallow, deepSet}) {
    std::reverse(paths.begin(), paths.end());
    std::rotate(paths.begin(), paths.begin() + paths.size() / 3, paths.end());
    std::vector<PrimPath> sorted = paths;
    PrimPath::Sort(sorted);
    std::vector<std::string> texts;
    for (const PrimPath& p : paths) texts.push_back(p.IsEmpty() ? std::string() : p.GetString());
    std::sort(texts.begin(), texts.end());
    ASSERT_EQ(sorted.size(), texts.size());
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      ASSERT_EQ(sorted[i].IsEmpty() ? std::string() : sorted[i].GetString(), texts[i]) << "at " << i << " of " << sorted.size();
    }
  }
}

TEST(PrimPath, DeepPathsShareTheirPrefixes) {
  // A 200,000-element chain: each path adds one interned node, whatever its depth, and
  // ancestor queries and comparisons do not walk the chain.
  const std::size_t before = PrimPath::InternedCount();
  constexpr std::size_t kDepth = 200000;
  std::vector<PrimPath> chain;
  chain.reserve(kDepth);
  PrimPath p = PrimPath::AbsoluteRoot().AppendChild("deep");
  for (std::size_t i = 0; i < kDepth; ++i) {
    p = p.AppendChild(i % 2 ? "x" : "y");
    chain.push_back(p);
  }
  EXPECT_EQ(PrimPath::InternedCount() - before, kDepth + 1);
  EXPECT_EQ(chain.back().GetElementCount(), kDepth + 1);
  EXPECT_TRUE(chain.back().HasPrefix(chain[17]));
  EXPECT_FALSE(chain[17].HasPrefix(chain.back()));
  EXPECT_EQ(chain.back().GetAncestor(18), chain[16]);
  // Two parallel deep chains differing at the top: the order is decided by the first element.
  PrimPath q = PrimPath::AbsoluteRoot().AppendChild("deeq");
  for (std::size_t i = 0; i < kDepth; ++i) q = q.AppendChild(i % 2 ? "x" : "y");
  EXPECT_TRUE(chain.back() < q);
  EXPECT_FALSE(q < chain.back());
  EXPECT_TRUE(chain[1000] < chain[1001]);  // an ancestor first
  // A million comparisons between far-apart depths stay fast (a walk would be 10^11 steps).
  int less = 0;
  for (int k = 0; k < 1000000; ++k) less += chain[std::size_t(k) % 1000] < chain[kDepth - 1 - std::size_t(k) % 1000];
  EXPECT_EQ(less, 1000000);
  // The string form is built on demand, and is the usual one.
  std::string s;
  chain[2].AppendString(s);
  EXPECT_EQ(s, "/deep/y/x/y");
  EXPECT_EQ(chain[2].GetString(), "/deep/y/x/y");
}

// The interning table grows (and is reserved) under paths already handed out: they stay the
// same nodes, and paths interned from several threads at once exist once each.
TEST(PrimPath, InternedPathsSurviveGrowthAndConcurrentInterning) {
  const PrimPath parent = PrimPath::AbsoluteRoot().AppendChild(hdgltf::Token("internGrowth"));
  const PrimPath early = parent.AppendChild(hdgltf::Token("early"));
  const std::size_t before = PrimPath::InternedCount();
  constexpr int kChildren = 20000, kThreads = 4;
  PrimPath::ReserveInterned(1000);  // smaller than what follows: the table still grows
  std::vector<std::vector<PrimPath>> seen(kThreads, std::vector<PrimPath>(kChildren));
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      // Each thread walks the names in its own order (even threads forward, odd backward).
      for (int k = 0; k < kChildren; ++k) {
        const int i = t % 2 ? kChildren - 1 - k : k;
        seen[t][i] = parent.AppendChild(hdgltf::Token("c" + std::to_string(i)));
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(PrimPath::InternedCount() - before, std::size_t(kChildren));
  for (int i = 0; i < kChildren; i += 997) {
    for (int t = 1; t < kThreads; ++t) EXPECT_EQ(seen[t][i], seen[0][i]);
    EXPECT_EQ(seen[0][i].GetString(), "/internGrowth/c" + std::to_string(i));
    EXPECT_EQ(seen[0][i].GetParent(), parent);
  }
  EXPECT_EQ(parent.AppendChild(hdgltf::Token("early")), early);
  EXPECT_EQ(early.GetString(), "/internGrowth/early");
  EXPECT_EQ(PrimPath::InternedCount() - before, std::size_t(kChildren));  // no new node for a lookup
}

// Large scenes (issue: linear cost from 10^3 to 10^6 nodes): a 10^5-deep chain loads,
// renders and converts without recursion; instanced batching and frustum culling change no
// pixel, also after membership changes; a transform edit rewrites only its own instance.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "../support/renderHelpers.h"
#include "convert.h"
#include "host.h"
#include "scaleScene.h"
#include "hdgltf/schema/tokens.h"

using namespace hdgltf;
using namespace hdgltf::test;
namespace fs = std::filesystem;

namespace {

SceneSource ScaleSource(const scenegen::ScaleSceneSpec& spec, const std::string& name) {
  SceneSource s;
  s.path = name + ".gltf";
  const std::string text = scenegen::BuildScaleSceneText(spec);
  s.bytes = std::make_shared<std::vector<std::uint8_t>>(text.begin(), text.end());
  return s;
}

double Stat(cli::Host& host, const char* key) {
  const auto stats = host.GetRenderDelegate()->GetRenderStats();
  auto it = stats.find(key);
  if (it == stats.end()) return -1.0;
  if (auto* i = ValueGet<int>(it->second)) return *i;
  return ValueGetOr(it->second, -1.0);
}

cli::RenderOptions SmallFrame() {
  cli::RenderOptions o;
  o.width = 96;
  o.height = 96;
  o.msaa = 1;
  o.aovs = {"color", "primId", "depth"};
  return o;
}

// Every AOV's pixels, bit for bit.
void ExpectSameFrames(const cli::Frame& a, const cli::Frame& b, const std::string& what) {
  ASSERT_EQ(a.aovs.size(), b.aovs.size());
  for (std::size_t i = 0; i < a.aovs.size(); ++i) {
    ASSERT_EQ(a.aovs[i].pixels.size(), b.aovs[i].pixels.size());
    std::size_t differ = 0;
    for (std::size_t p = 0; p < a.aovs[i].pixels.size(); ++p) differ += a.aovs[i].pixels[p] != b.aovs[i].pixels[p];
    EXPECT_EQ(differ, 0u) << what << ": AOV " << a.aovs[i].name << " differs in " << differ << " values";
  }
}

std::size_t Covered(const cli::Frame& f) {
  std::size_t n = 0;
  for (const auto& aov : f.aovs) {
    if (aov.name != "primId") continue;
    for (float v : aov.pixels) n += v >= 0.0f;
  }
  return n;
}

}  // namespace

// A chain of 10^5 nested nodes (each placing a triangle): load, render, USDA conversion.
TEST(LargeScene, HundredThousandDeepChainLoadsRendersAndConverts) {
  scenegen::ScaleSceneSpec spec;
  spec.hierarchy = scenegen::Hierarchy::Chain;
  spec.nodes = 100000;
  cli::Host host(BuildRegistry());
  auto ok = host.Open(ScaleSource(spec, "chain100k"), {});
  ASSERT_TRUE(ok) << ok.error().ToString();
  ASSERT_TRUE(host.CreateRenderer());
  const auto ids = host.GetRenderIndex()->GetRprimIds();
  ASSERT_EQ(ids.size(), 100000u);
  // The string order puts a node's children before its own prim ("n1" < "prim0").
  EXPECT_EQ(ids.front().GetElementCount(), 100000u + 2);  // /Scene/n0/.../n99999/prim0
  EXPECT_EQ(ids.back().GetElementCount(), 3u);            // /Scene/n0/prim0
  auto frame = host.Render(SmallFrame());
  ASSERT_TRUE(frame) << frame.error().ToString();
  EXPECT_GT(Covered(*frame), 500u);
  // The deepest node's world transform composes every local (the chain walks the grid).
  const glm::dmat4 world = host.GetSceneDelegate()->GetTransform(ids.front());
  EXPECT_NEAR(world[3].x, double(99999 % 317), 1e-6);
  EXPECT_NEAR(world[3].y, -double(99999 / 317), 1e-6);
  const fs::path out = fs::temp_directory_path() / "hdgltf_chain100k.usda";
  auto report = cli::ConvertScene(*host.GetSceneDelegate(), *host.GetRenderIndex(), out.string());
  ASSERT_TRUE(report) << report.error().ToString();
  std::ifstream f(out);
  std::size_t xforms = 0, meshes = 0, lines = 0;
  for (std::string line; std::getline(f, line); ++lines) {
    xforms += line.find("def Xform \"n") != std::string::npos;
    meshes += line.find("def Mesh \"prim0\"") != std::string::npos;
  }
  EXPECT_EQ(xforms, 100000u);
  EXPECT_EQ(meshes, 100000u);
  EXPECT_LT(fs::file_size(out), 100000u * 1500u) << "linear in the prims (indentation stops at 8 levels)";
  fs::remove(out);
}

// Batched and unbatched drawing give the same pixels, before and after edits that change
// batch membership (visibility, material, transforms that cross cells) or not (a move).
TEST(LargeScene, BatchingChangesNoPixel) {
  scenegen::ScaleSceneSpec spec;
  spec.hierarchy = scenegen::Hierarchy::Tree;
  spec.nodes = 900;
  spec.meshes = 3;
  spec.materials = 4;
  const SceneSource src = ScaleSource(spec, "batching");
  cli::Host batched(BuildRegistry()), plain(BuildRegistry());
  for (cli::Host* h : {&batched, &plain}) {
    ASSERT_TRUE(h->Open(src, {}));
    ASSERT_TRUE(h->CreateRenderer());
  }
  plain.GetRenderDelegate()->SetRenderSetting(Token("drawBatching"), false);
  auto a = batched.Render(SmallFrame()), b = plain.Render(SmallFrame());
  ASSERT_TRUE(a && b);
  ExpectSameFrames(*a, *b, "initial");
  EXPECT_EQ(Stat(batched, "drawCalls"), 4.0);  // 4 glTF meshes (geometry g % 3, material m % 4), across every cell
  EXPECT_EQ(Stat(plain, "drawCalls"), 900.0);
  EXPECT_EQ(Stat(batched, "instancesDrawn"), 900.0);
  const auto edit = [&](const std::string& what, const std::function<void(cli::Host&)>& change) {
    change(batched);
    change(plain);
    auto x = batched.Render(SmallFrame()), y = plain.Render(SmallFrame());
    ASSERT_TRUE(x && y) << what;
    ExpectSameFrames(*x, *y, what);
  };
  edit("a move within its cell", [](cli::Host& h) {
    ASSERT_TRUE(h.GetSceneDelegate()->SetNodeLocalTransform("n17", glm::translate(glm::dmat4(1.0), glm::dvec3(0.3, 0.2, 0.1))));
  });
  edit("a subtree moved across cells", [](cli::Host& h) {
    ASSERT_TRUE(h.GetSceneDelegate()->SetNodeLocalTransform("n2", glm::translate(glm::dmat4(1.0), glm::dvec3(40.0, -3.0, 0.0))));
  });
  edit("a subtree hidden", [](cli::Host& h) { ASSERT_TRUE(h.GetSceneDelegate()->SetNodeVisible("n5", false)); });
  edit("a material changed", [](cli::Host& h) {
    SceneDelegate& s = *h.GetSceneDelegate();
    const PrimPath mat = s.GetMaterialId(h.GetRenderIndex()->GetRprimIds()[3]);
    const MaterialNetwork net = s.GetMaterialResource(mat);
    ASSERT_FALSE(net.nodes.empty());
    const auto& [nodePath, node] = *net.nodes.begin();
    for (const auto& [input, value] : node.parameters) {
      if (ValueGet<glm::vec4>(value) || ValueGet<glm::vec3>(value)) {
        const Value v = ValueGet<glm::vec4>(value) ? Value(glm::vec4(0.9f, 0.1f, 0.1f, 1.0f)) : Value(glm::vec3(0.9f, 0.1f, 0.1f));
        ASSERT_TRUE(s.SetMaterialParameter(nodePath, input, v));
        return;
      }
    }
  });
}

// A batch spans cells: instances are placed relative to their 32-unit cell, whose
// camera-relative offset comes from a per-frame table, so 2,025 instances over four cells
// are one draw; and the whole scene moved 10^8 units away (where float positions are 8 units
// apart) draws the same pixels as at the origin.
TEST(LargeScene, OneDrawAcrossCellsAndTheSamePixelsFarFromTheOrigin) {
  scenegen::ScaleSceneSpec spec;
  spec.hierarchy = scenegen::Hierarchy::Chain;  // n0 places everything
  spec.nodes = 2025;                            // a 45 x 45 grid
  cli::Host host(BuildRegistry());
  ASSERT_TRUE(host.Open(ScaleSource(spec, "far"), {}));
  ASSERT_TRUE(host.CreateRenderer());
  cli::RenderOptions o = SmallFrame();
  o.orbit = glm::dvec3(0.0, 90.0, 80.0);
  o.target = glm::dvec3(22.0, -22.0, 0.0);
  auto nearFrame = host.Render(o);
  ASSERT_TRUE(nearFrame);
  EXPECT_EQ(Stat(host, "drawCalls"), 1.0);
  EXPECT_EQ(Stat(host, "instancesDrawn"), 2025.0);
  EXPECT_EQ(Stat(host, "instancesCulled"), 0.0);
  EXPECT_GT(Covered(*nearFrame), 1000u);
  const glm::dvec3 far(1.0e8, -3.2e7, 6.4e6);  // multiples of the cell size; float spacing 8 there
  ASSERT_TRUE(host.GetSceneDelegate()->SetNodeLocalTransform("n0", glm::translate(glm::dmat4(1.0), far)));
  o.target = *o.target + far;
  const double builds = Stat(host, "batchBuilds");
  auto farFrame = host.Render(o);
  ASSERT_TRUE(farFrame);
  EXPECT_EQ(Stat(host, "batchBuilds"), builds) << "moved instances name their new cells; no rebuild";
  EXPECT_EQ(Stat(host, "drawCalls"), 2.0) << "one more draw";
  ExpectSameFrames(*nearFrame, *farFrame, "at the origin vs 10^8 away");
}

// Frustum culling skips what the view cannot see and changes no pixel.
TEST(LargeScene, FrustumCullingSkipsOffscreenPrimsAndChangesNoPixel) {
  scenegen::ScaleSceneSpec spec;
  spec.nodes = 40000;  // a 200 x 200 grid, 32-unit cells
  const SceneSource src = ScaleSource(spec, "culling");
  cli::Host culled(BuildRegistry()), all(BuildRegistry());
  for (cli::Host* h : {&culled, &all}) {
    ASSERT_TRUE(h->Open(src, {}));
    ASSERT_TRUE(h->CreateRenderer());
  }
  all.GetRenderDelegate()->SetRenderSetting(Token("frustumCulling"), false);
  cli::RenderOptions o = SmallFrame();
  o.orbit = glm::dvec3(0.0, 90.0, 6.0);  // close over one corner of the grid
  o.target = glm::dvec3(3.0, -3.0, 0.0);
  auto a = culled.Render(o), b = all.Render(o);
  ASSERT_TRUE(a && b);
  ExpectSameFrames(*a, *b, "culled vs not");
  EXPECT_GT(Covered(*a), 96u * 96u / 8);
  EXPECT_GT(Stat(culled, "instancesCulled"), 30000.0);
  EXPECT_EQ(Stat(all, "instancesCulled"), 0.0);
}

// One transform edit in a 10^4-node scene: one prim synced, no geometry upload, no batch
// rebuild, one instance record rewritten.
TEST(LargeScene, TransformEditRewritesOnlyItsInstance) {
  scenegen::ScaleSceneSpec spec;
  spec.nodes = 10000;
  cli::Host host(BuildRegistry());
  ASSERT_TRUE(host.Open(ScaleSource(spec, "edit"), {}));
  ASSERT_TRUE(host.CreateRenderer());
  cli::RenderOptions o = SmallFrame();
  o.orbit = glm::dvec3(0.0, 90.0, 200.0);
  o.target = glm::dvec3(50.0, -50.0, 0.0);  // a fixed camera: the edit does not reframe
  ASSERT_TRUE(host.Render(o));
  const double uploads = Stat(host, "meshesUploaded"), builds = Stat(host, "batchBuilds"), updated = Stat(host, "instancesUpdated");
  EXPECT_EQ(uploads, 1.0) << "10^4 prims of one mesh share one upload";
  ASSERT_TRUE(host.GetSceneDelegate()->SetNodeLocalTransform("n4321", glm::translate(glm::dmat4(1.0), glm::dvec3(21.2, -43.0, 0.5))));
  EXPECT_EQ(host.GetRenderIndex()->GetChangeTracker().GetDirtyPrims(PrimKind::Rprim).size(), 1u);
  ASSERT_TRUE(host.Render(o));
  EXPECT_EQ(Stat(host, "meshesUploaded"), uploads);
  EXPECT_EQ(Stat(host, "batchBuilds"), builds);
  EXPECT_EQ(Stat(host, "instancesUpdated"), updated + 1.0);
}

// After transform edits alone, only the moved prims' pixels are redrawn (glRedraw.h); every
// AOV equals a full redraw's, bit for bit, through blending, textures, MSAA and the display
// transform, and anything else (a camera change, a hidden prim) redraws the whole frame.
TEST(LargeScene, IncrementalRedrawEqualsAFullRedraw) {
  cli::Host incremental(BuildRegistry()), full(BuildRegistry());
  SceneSource src;
  src.path = "alpha.glb";
  src.bytes = std::make_shared<std::vector<std::uint8_t>>(scenegen::BuildAlphaModesScene().ToGlb());
  for (cli::Host* h : {&incremental, &full}) {
    ASSERT_TRUE(h->Open(src, {}));
    ASSERT_TRUE(h->CreateRenderer());
  }
  full.GetRenderDelegate()->SetRenderSetting(Token("incrementalRedraw"), false);
  cli::RenderOptions o;
  o.width = 120;
  o.height = 80;
  o.msaa = 4;
  o.aovs = {"color", "primId", "depth", "normal"};
  o.displayColor = true;
  const double total = double(o.width) * o.height;
  auto step = [&](const std::string& what, const std::function<void(cli::Host&)>& change, bool expectIncremental) {
    if (change) {
      change(incremental);
      change(full);
    }
    const double before = Stat(incremental, "incrementalFrames");
    auto x = incremental.Render(o), y = full.Render(o);
    ASSERT_TRUE(x && y) << what;
    ExpectSameFrames(*x, *y, what);
    EXPECT_EQ(Stat(incremental, "incrementalFrames") - before, expectIncremental ? 1.0 : 0.0) << what;
    if (expectIncremental) EXPECT_LT(Stat(incremental, "redrawnPixels"), total / 2) << what;
    else EXPECT_EQ(Stat(incremental, "redrawnPixels"), total) << what;
  };
  auto move = [](const char* node, glm::dvec3 t) {
    return [node, t](cli::Host& h) { ASSERT_TRUE(h.GetSceneDelegate()->SetNodeLocalTransform(node, glm::translate(glm::dmat4(1.0), t))); };
  };
  step("first frame", {}, false);
  step("the blended quad moved", move("quad_BLEND", {1.0, 0.1, 0.05}), true);
  // (Moves stay inside their 32-unit instance cell: one that leaves it rebuilds the batches.)
  step("the opaque quad moved", move("quad_OPAQUE", {-0.95, 0.05, 0.1}), true);
  step("two quads moved before one frame", [&](cli::Host& h) {
    move("quad_MASK", {0.1, 0.2, 0.0})(h);
    move("quad_BLEND", {1.2, 0.05, 0.02})(h);
  }, true);
  step("nothing changed", {}, true);
  EXPECT_EQ(Stat(incremental, "redrawnPixels"), 0.0);
  step("a quad moved out of view", move("quad_MASK", {0.0, 12.0, 0.0}), true);
  step("a quad hidden", [](cli::Host& h) { ASSERT_TRUE(h.GetSceneDelegate()->SetNodeVisible("quad_OPAQUE", false)); }, false);
  o.orbit = glm::dvec3(20.0, 80.0, 4.0);
  o.target = glm::dvec3(0.0);
  step("the camera moved", {}, false);
  // (Within the scene's bounds: the orbit's clipping planes follow them.)
  step("a quad moved under the new camera", move("quad_BLEND", {1.1, 0.1, 0.02}), true);
}

// One render delegate for many scenes (hdgltf batch): what carries over between jobs, and
// that nothing else does (the pixels equal a fresh process's).
#include <gtest/gtest.h>

#include <filesystem>

#include "../support/imageCompare.h"
#include "../support/renderHelpers.h"
#include "gltfWriter.h"
#include "host.h"
#include "imageOutput.h"

using namespace hdgltf;
using test::BuildRegistry;
using test::FromWriter;
namespace fs = std::filesystem;

namespace {

cli::RenderOptions Small() {
  cli::RenderOptions o;
  o.width = 96;
  o.height = 64;
  return o;
}

std::vector<float> Color(const cli::Frame& f) {
  for (const auto& a : f.aovs) {
    if (a.name == "color") return a.pixels;
  }
  return {};
}

int Stat(cli::Host& host, const char* key) {
  const auto stats = host.GetRenderDelegate()->GetRenderStats();
  auto it = stats.find(key);
  return it == stats.end() ? -1 : ValueGetOr(it->second, -1);
}

Expected<cli::Frame> RenderOn(cli::Host& host, const SceneSource& src, const cli::RenderOptions& o) {
  if (auto ok = host.Open(src, {}); !ok) return ok.error();
  if (auto ok = host.UseRenderer(); !ok) return ok.error();
  return host.Render(o);
}

// A small equirect with a bright patch at column `sunX` (an environment file for the test).
std::string WriteEnvironment(const std::string& name, int sunX) {
  const int w = 64, h = 32;
  io::ImageLayer l{"color", {"R", "G", "B", "A"}, 4, std::vector<float>(std::size_t(w) * h * 4, 0.3f)};
  for (int y = 6; y < 10; ++y) {
    for (int x = sunX; x < sunX + 4; ++x) {
      for (int c = 0; c < 3; ++c) l.pixels[(std::size_t(y) * w + x) * 4 + c] = 40.0f;
    }
  }
  fs::create_directories(test::ArtifactsDir());
  const std::string path = (fs::path(test::ArtifactsDir()) / (name + ".exr")).string();
  EXPECT_TRUE(io::WriteImage(path, w, h, {l}, {}, "lin_rec709"));
  return path;
}

}  // namespace

TEST(BatchReuse, ASceneAfterAnotherRendersAsOnAFreshDelegate) {
  const SceneSource demo = FromWriter(scenegen::BuildDemoScene(), "demo");
  const SceneSource quad = FromWriter(scenegen::BuildTexturedQuadScene(), "quad");
  cli::Host fresh(BuildRegistry());
  auto alone = RenderOn(fresh, quad, Small());
  ASSERT_TRUE(alone) << alone.error().ToString();

  cli::Host batch(BuildRegistry());
  auto first = RenderOn(batch, demo, Small());
  ASSERT_TRUE(first) << first.error().ToString();
  const int programs = Stat(batch, "programsCompiled");
  auto second = RenderOn(batch, quad, Small());
  ASSERT_TRUE(second) << second.error().ToString();
  EXPECT_EQ(Color(*second), Color(*alone));  // bit for bit
  // The demo again: its programs and the environment carry over.
  const int afterQuad = Stat(batch, "programsCompiled");
  EXPECT_GT(afterQuad, programs - 1);
  auto third = RenderOn(batch, demo, Small());
  ASSERT_TRUE(third);
  EXPECT_EQ(Stat(batch, "programsCompiled"), afterQuad);
  EXPECT_EQ(Stat(batch, "environmentBuilds"), 1);
  EXPECT_EQ(Color(*third), Color(*first));
}

TEST(BatchReuse, PreparedEnvironmentsStayWithinTheirBudget) {
  const SceneSource demo = FromWriter(scenegen::BuildDemoScene(), "demo");
  const std::string a = WriteEnvironment("batch_env_a", 8), b = WriteEnvironment("batch_env_b", 40);
  for (int budget : {0, 64}) {
    SCOPED_TRACE("environmentCacheMiB " + std::to_string(budget));
    cli::Host host(BuildRegistry());
    cli::RenderOptions o = Small();
    o.environmentCacheMiB = budget;
    o.environmentMap = a;
    auto first = RenderOn(host, demo, o);
    ASSERT_TRUE(first) << first.error().ToString();
    o.environmentMap = b;
    auto other = RenderOn(host, demo, o);
    ASSERT_TRUE(other);
    EXPECT_NE(Color(*other), Color(*first));
    o.environmentMap = a;
    auto again = RenderOn(host, demo, o);
    ASSERT_TRUE(again);
    EXPECT_EQ(Color(*again), Color(*first));
    // With room for both, A is prepared once; with none, it is prepared again.
    EXPECT_EQ(Stat(host, "environmentBuilds"), budget > 0 ? 2 : 3);
    EXPECT_EQ(Stat(host, "environmentsCached"), budget > 0 ? 2 : 1);
    EXPECT_EQ(Stat(host, "environmentEvictions"), budget > 0 ? 0 : 2);
  }
}

TEST(BatchReuse, OneFileUnderTwoSettingsIsPreparedOnceEach) {
  const SceneSource demo = FromWriter(scenegen::BuildDemoScene(), "demo");
  const std::string a = WriteEnvironment("batch_env_settings", 20);
  cli::Host host(BuildRegistry());
  cli::RenderOptions o = Small();
  o.environmentCacheMiB = 64;
  o.environmentMap = a;
  for (int cube : {64, 32, 64, 32}) {
    o.environmentCubeSize = cube;
    ASSERT_TRUE(RenderOn(host, demo, o));
  }
  EXPECT_EQ(Stat(host, "environmentBuilds"), 2);
  EXPECT_EQ(Stat(host, "environmentsCached"), 2);
}

// Host::OpenForRender: the render delegate is made and its environment prepared on another
// thread while the scene loads; the GL context then moves to this thread. The frame is the
// one the plain sequence (Open, UseRenderer, Render) gives, and the environment is built
// once, before the render (nothing left for the pass to build).
TEST(OpenForRender, TheDelegateIsPreparedWhileTheSceneLoadsAndDrawsTheSamePixels) {
  const SceneSource demo = FromWriter(scenegen::BuildDemoScene(), "demo");
  cli::RenderOptions o = Small();
  o.environmentMap = WriteEnvironment("openForRender_sun", 20);
  cli::Host plain(BuildRegistry());
  auto expected = RenderOn(plain, demo, o);
  ASSERT_TRUE(expected) << expected.error().ToString();

  cli::Host host(BuildRegistry());
  ASSERT_TRUE(host.OpenForRender(demo, {}, o));
  ASSERT_NE(host.GetRenderDelegate(), nullptr);
  EXPECT_EQ(Stat(host, "environmentBuilds"), 1);  // prepared before any index exists
  ASSERT_TRUE(host.UseRenderer());
  auto frame = host.Render(o);
  ASSERT_TRUE(frame) << frame.error().ToString();
  EXPECT_EQ(Color(*frame), Color(*expected));  // bit for bit
  EXPECT_EQ(Stat(host, "environmentBuilds"), 1);

  // With the delegate already there (a batch's next job), it is prepared on this thread for
  // the new settings, again before the render.
  cli::RenderOptions other = o;
  other.environmentMap = WriteEnvironment("openForRender_sun2", 44);
  cli::Host plain2(BuildRegistry());
  auto expected2 = RenderOn(plain2, demo, other);
  ASSERT_TRUE(expected2) << expected2.error().ToString();
  ASSERT_TRUE(host.OpenForRender(demo, {}, other));
  EXPECT_EQ(Stat(host, "environmentBuilds"), 2);
  ASSERT_TRUE(host.UseRenderer());
  auto frame2 = host.Render(other);
  ASSERT_TRUE(frame2) << frame2.error().ToString();
  EXPECT_EQ(Color(*frame2), Color(*expected2));
  EXPECT_EQ(Stat(host, "environmentBuilds"), 2);

  // A scene that fails to load is its error (the delegate made meanwhile stays usable).
  SceneSource missing;
  missing.path = (fs::path(test::ArtifactsDir()) / "openForRender_missing.gltf").string();
  auto failed = host.OpenForRender(missing, {}, o);
  ASSERT_FALSE(failed);
  EXPECT_NE(failed.error().ToString().find("openForRender_missing.gltf"), std::string::npos) << failed.error().ToString();
  ASSERT_TRUE(host.OpenForRender(demo, {}, o));
  ASSERT_TRUE(host.UseRenderer());
  auto again = host.Render(o);
  ASSERT_TRUE(again) << again.error().ToString();
  EXPECT_EQ(Color(*again), Color(*expected));
}

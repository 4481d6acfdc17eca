#include "manifest.h"

#include <gtest/gtest.h>

namespace hdgltf::cli {
namespace {

TEST(Manifest, DefaultsApplyAndJobsOverride) {
  const Manifest m = ParseManifest(
      "{\"defaults\": {\"width\": 64, \"env\": \"env/sky.hdr\", \"msaa-pixel-shading\": true}}\n"
      "{\"input\": \"a.glb\", \"output\": \"out/a.png\"}\n"
      "\n# comment\n"
      "{\"input\": \"/abs/b.glb\", \"output\": \"b.exr\", \"width\": 32, \"orbit\": \"10,20,3\", \"aov\": [\"color\", \"depth\"], \"scene\": 1}\n"
      "{\"input\": \"c.gltf\", \"output\": \"c.usda\"}\n",
      "m.jsonl", "/data");
  ASSERT_TRUE(m.errors.empty()) << m.errors.front();
  ASSERT_EQ(m.jobs.size(), 3u);
  const BatchJob& a = m.jobs[0];
  EXPECT_EQ(a.line, 2);
  EXPECT_EQ(a.input, "/data/a.glb");
  EXPECT_EQ(a.output, "/data/out/a.png");
  EXPECT_EQ(a.render.options.width, 64);
  EXPECT_EQ(a.render.options.environmentMap, "/data/env/sky.hdr");
  EXPECT_FALSE(a.render.options.sampleShading);
  const BatchJob& b = m.jobs[1];
  EXPECT_EQ(b.line, 5);
  EXPECT_EQ(b.input, "/abs/b.glb");
  EXPECT_EQ(b.render.options.width, 32);
  ASSERT_TRUE(b.render.options.orbit);
  EXPECT_DOUBLE_EQ(b.render.options.orbit->y, 20.0);
  EXPECT_EQ(b.render.options.aovs, (std::vector<std::string>{"color", "depth"}));
  EXPECT_EQ(b.render.load.sceneIndex, 1);
  const BatchJob& c = m.jobs[2];
  EXPECT_EQ(c.kind, BatchJob::Kind::Convert);
  EXPECT_FALSE(c.options.contains("width"));  // render defaults do not reach a convert job
  EXPECT_EQ(c.index, 2u);
}

TEST(Manifest, EveryErrorNamesTheLineAndKey) {
  const Manifest m = ParseManifest(
      "{\"input\": \"a.glb\", \"output\": \"a.png\", \"height\": 0}\n"
      "{\"input\": \"a.glb\", \"output\": \"a.png\"}\n"
      "{\"input\": \"b.glb\", \"output\": \"a.png\"}\n"
      "{\"input\": \"a.glb\", \"output\": \"c.png\", \"target\": [0, 0, 0]}\n"
      "{\"defaults\": {\"width\": 8}}\n",
      "m.jsonl", "");
  ASSERT_EQ(m.errors.size(), 4u);
  EXPECT_TRUE(m.jobs.empty());
  EXPECT_EQ(m.errors[0], "m.jsonl:1: key 'height': must be in 1..16384");
  EXPECT_EQ(m.errors[1], "m.jsonl:3: key 'output': the same output as line 2 (a.png)");
  EXPECT_NE(m.errors[2].find("m.jsonl:4: key 'target': needs 'orbit'"), std::string::npos);
  EXPECT_NE(m.errors[3].find("m.jsonl:5: key 'defaults': the defaults header must come before the first job"), std::string::npos);
}

TEST(Manifest, TwoJobsCannotWriteOneOutput) {
  const Manifest m = ParseManifest("{\"input\": \"a.glb\", \"output\": \"x/../a.png\"}\n{\"input\": \"b.glb\", \"output\": \"a.png\"}\n",
                                   "m.jsonl", "");
  ASSERT_EQ(m.errors.size(), 1u);
  EXPECT_EQ(m.errors[0], "m.jsonl:2: key 'output': the same output as line 1 (a.png)");
}

TEST(Manifest, TheOptionsHashFollowsTheOptions) {
  const Manifest m = ParseManifest(
      "{\"input\": \"a.glb\", \"output\": \"a.png\", \"width\": 8}\n"
      "{\"input\": \"a.glb\", \"output\": \"b.png\", \"width\": 8}\n"
      "{\"input\": \"a.glb\", \"output\": \"c.png\", \"width\": 9}\n",
      "m.jsonl", "");
  ASSERT_EQ(m.jobs.size(), 3u);
  EXPECT_EQ(JobOptionsHash(m.jobs[0]).size(), 64u);
  EXPECT_EQ(JobOptionsHash(m.jobs[0]), JobOptionsHash(m.jobs[0]));
  EXPECT_NE(JobOptionsHash(m.jobs[0]), JobOptionsHash(m.jobs[1]));  // the output is an option too
  EXPECT_NE(JobOptionsHash(m.jobs[0]), JobOptionsHash(m.jobs[2]));
}

}  // namespace
}  // namespace hdgltf::cli

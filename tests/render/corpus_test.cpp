// Third-party assets, read in place from ../shared/corpus (skipped when it is absent): every
// .gltf/.glb of the folders below must do what tests/data/corpus_expectations.json says —
// load and render with no warning but the listed ones, or fail with the listed error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "host.h"
#include "hdgltf/schema/tokens.h"
#include "../support/renderHelpers.h"

using namespace hdgltf;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const char* const kFolders[] = {"blender-io", "ms-gltf-sdk/Resources", "tinygltf", "fastgltf",
                                "khronos-sample-models", "gltf-transform", "pmndrs"};

std::vector<fs::path> CorpusFiles(const fs::path& corpus) {
  std::vector<fs::path> files;
  for (const char* folder : kFolders) {
    const fs::path dir = corpus / folder;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST(RenderCorpus, EveryFileLoadsAndRendersOrFailsAsExpected) {
  const fs::path corpus(HDGLTF_CORPUS_DIR);
  if (!fs::is_directory(corpus)) GTEST_SKIP() << "corpus not found at " << corpus;
  std::ifstream in(fs::path(HDGLTF_TEST_DATA_DIR) / "corpus_expectations.json");
  ASSERT_TRUE(in) << "tests/data/corpus_expectations.json missing";
  const json expectations = json::parse(in)["files"];
  std::set<std::string> seen;
  int rendered = 0, refused = 0;
  for (const fs::path& file : CorpusFiles(corpus)) {
    const std::string rel = fs::relative(file, corpus).generic_string();
    SCOPED_TRACE(rel);
    seen.insert(rel);
    const json expect = expectations.contains(rel) ? expectations[rel] : json::object();
    cli::Host host(test::BuildRegistry());
    SceneSource src;
    src.path = file.string();
    auto ok = host.Open(src, {});
    if (expect.contains("error")) {
      ASSERT_FALSE(ok) << "expected to fail: " << expect["why"];
      EXPECT_NE(ok.error().message.find(expect["error"].get<std::string>()), std::string::npos) << ok.error().ToString();
      EXPECT_EQ(ok.error().jsonPointer, expect.value("pointer", std::string())) << ok.error().ToString();
      EXPECT_EQ(ok.error().file, src.path) << "errors name the file";
      ++refused;
      continue;
    }
    ASSERT_TRUE(ok) << ok.error().ToString();
    auto r = host.CreateRenderer();
    ASSERT_TRUE(r) << r.error().ToString();
    cli::RenderOptions opts;
    opts.width = 48;
    opts.height = 48;
    opts.msaa = 1;
    auto frame = host.Render(opts);
    ASSERT_TRUE(frame) << frame.error().ToString();
    ++rendered;
    // Warnings: exactly the expected ones (each allowed message seen, nothing else).
    std::vector<std::string> allowed;
    for (const auto& w : expect.value("warnings", json::array())) allowed.push_back(w.get<std::string>());
    std::set<std::string> matched;
    for (const Diagnostic& d : host.GetSceneDelegate()->GetDiagnostics()) {
      if (d.severity != Severity::Warning && d.severity != Severity::Error) continue;
      auto it = std::find_if(allowed.begin(), allowed.end(), [&](const std::string& a) { return d.message.find(a) != std::string::npos; });
      EXPECT_NE(it, allowed.end()) << "unexpected warning: " << d.ToString();
      if (it != allowed.end()) matched.insert(*it);
    }
    for (const std::string& a : allowed) EXPECT_TRUE(matched.count(a)) << "expected warning not reported: " << a;
    const auto stats = host.GetRenderDelegate()->GetRenderStats();
    if (auto it = stats.find("errors"); it != stats.end()) {
      EXPECT_EQ(ValueGetOr(it->second, std::string()), "") << "render errors";
    }
  }
  for (auto it = expectations.begin(); it != expectations.end(); ++it) {
    EXPECT_TRUE(seen.count(it.key())) << "stale expectation for a file not in the corpus: " << it.key();
  }
  EXPECT_GT(rendered, 100);
  EXPECT_GT(refused, 40);
  std::cout << "corpus: " << seen.size() << " files, " << rendered << " rendered, " << refused << " refused as expected\n";
}

// The same cube compressed two ways decodes to the same geometry; meshopt's octahedral
// normal filter yields unit axis-aligned normals.
TEST(RenderCorpus, DracoAndMeshoptBoxesDecodeToTheSameCube) {
  const fs::path dir = fs::path(HDGLTF_CORPUS_DIR) / "gltf-transform";
  if (!fs::exists(dir / "BoxDraco.gltf")) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  std::vector<Range3d> extents;
  for (const char* name : {"BoxDraco.gltf", "BoxMeshopt.gltf", "BoxMeshopt.glb"}) {
    SCOPED_TRACE(name);
    cli::Host host(test::BuildRegistry());
    SceneSource src;
    src.path = (dir / name).string();
    ASSERT_TRUE(host.Open(src, {}));
    ASSERT_TRUE(host.CreateRenderer());
    SceneDelegate& scene = *host.GetSceneDelegate();
    const auto ids = host.GetRenderIndex()->GetRprimIds();
    ASSERT_EQ(ids.size(), 1u);
    EXPECT_EQ(scene.GetMeshTopology(ids[0]).faceVertexCounts.size(), 12u);
    const auto normals = ValueGetOr(scene.Get(ids[0], PrimvarTokens().normals), ValueArray<glm::vec3>());
    ASSERT_EQ(normals.size(), 24u);
    for (const glm::vec3& n : normals) {
      EXPECT_NEAR(glm::length(n), 1.0f, 1e-2f);
      EXPECT_NEAR(std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)}), 1.0f, 1e-2f) << "axis-aligned";
    }
    Range3d world;
    const glm::dmat4 m = scene.GetTransform(ids[0]);
    const Range3d e = scene.GetExtent(ids[0]);
    world.Extend(glm::dvec3(m * glm::dvec4(e.min, 1.0)));
    world.Extend(glm::dvec3(m * glm::dvec4(e.max, 1.0)));
    extents.push_back(world);
  }
  for (std::size_t i = 1; i < extents.size(); ++i) {
    EXPECT_NEAR(extents[i].min.x, extents[0].min.x, 1e-3);
    EXPECT_NEAR(extents[i].max.y, extents[0].max.y, 1e-3);
  }
}

// EXT_mesh_gpu_instancing: every instance is drawn, at its own place.
TEST(RenderCorpus, GpuInstancingDrawsEveryInstance) {
  const fs::path file = fs::path(HDGLTF_CORPUS_DIR) / "blender-io" / "24_gpu_instancing" / "24_gpu_instancing.gltf";
  if (!fs::exists(file)) GTEST_SKIP() << "corpus not found at " << HDGLTF_CORPUS_DIR;
  cli::Host host(test::BuildRegistry());
  SceneSource src;
  src.path = file.string();
  ASSERT_TRUE(host.Open(src, {}));
  ASSERT_TRUE(host.CreateRenderer());
  std::size_t instances = 0, plain = 0;
  for (const PrimPath& id : host.GetRenderIndex()->GetRprimIds()) {
    const std::size_t n = ComputeInstanceTransforms(*host.GetSceneDelegate(), id).size();
    if (n) instances += n;
    else ++plain;
  }
  EXPECT_GT(instances, 1000u);
  cli::RenderOptions opts;
  opts.width = 64;
  opts.height = 64;
  opts.msaa = 1;
  ASSERT_TRUE(host.Render(opts));
  const auto stats = host.GetRenderDelegate()->GetRenderStats();
  const double drawn = ValueGetOr(stats.at("instancesDrawn"), 0.0) + ValueGetOr(stats.at("instancesCulled"), 0.0);
  EXPECT_EQ(std::size_t(drawn), instances + plain) << "every instance (and plain prim) drawn or culled, once";
  // Instances of one prototype and material draw as instanced batches, not one draw each.
  EXPECT_LT(ValueGetOr(stats.at("drawCalls"), 0), int(instances + plain) / 2);
  // The instances spread: the world bounds hold all of them, far beyond one prototype.
  const Range3d world = host.ComputeWorldBounds();
  const Range3d proto = host.GetSceneDelegate()->GetExtent(host.GetRenderIndex()->GetRprimIds()[0]);
  EXPECT_GT(glm::length(world.max - world.min), 5.0 * glm::length(proto.max - proto.min));
}

// KHR_materials_variants: a variant binds other materials to the primitives that map it,
// selecting one re-syncs exactly the prims whose material changes, a variant's materials
// and textures enter the index only when it is selected, and loading with a variant gives
// the same frame as switching to it.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "../support/renderHelpers.h"
#include "gltfWriter.h"
#include "host.h"
#include "hdgltf/schema/tokens.h"

using namespace hdgltf;
using namespace hdgltf::test;

namespace {

cli::RenderOptions Frame() {
  cli::RenderOptions o;
  o.width = 192;
  o.height = 64;
  o.msaa = 1;
  o.camera = "0";
  o.aovs = {"color", "primId"};
  return o;
}

const cli::Frame::Aov& AovOf(const cli::Frame& f, const std::string& name) {
  for (const auto& a : f.aovs) {
    if (a.name == name) return a;
  }
  static const cli::Frame::Aov none;
  return none;
}

// Mean linear color of each rprim's pixels, by the name of its glTF node.
std::map<std::string, glm::dvec3> MeanColors(cli::Host& host, const cli::Frame& f) {
  const auto& color = AovOf(f, "color");
  const auto& ids = AovOf(f, "primId");
  std::map<std::string, glm::dvec3> out;
  for (const PrimPath& rprim : host.GetRenderIndex()->GetRprimIds()) {
    const int id = host.GetSceneDelegate()->GetPrimId(rprim);
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (std::size_t p = 0; p < ids.pixels.size(); ++p) {
      if (int(ids.pixels[p]) != id) continue;
      for (int c = 0; c < 3; ++c) sum[c] += color.pixels[p * std::size_t(color.channels) + std::size_t(c)];
      ++n;
    }
    out[rprim.GetParent().GetName().GetString()] = n ? sum / double(n) : glm::dvec3(-1.0);
  }
  return out;
}

// The dominant channel of a mean color: 'r', 'g', 'b', or '-' (gray, or not drawn).
char Hue(const glm::dvec3& c) {
  if (c.r > 2.0 * c.g && c.r > 2.0 * c.b) return 'r';
  if (c.g > 2.0 * c.r && c.g > 2.0 * c.b) return 'g';
  if (c.b > 2.0 * c.r && c.b > 2.0 * c.g) return 'b';
  return '-';
}

std::string Hues(cli::Host& host, const cli::Frame& f) {
  const auto colors = MeanColors(host, f);
  std::string out;
  for (const char* name : {"left", "middle", "right"}) out += colors.count(name) ? Hue(colors.at(name)) : '?';
  return out;
}

std::map<std::string, int> RprimSyncs(cli::Host& host) {
  std::map<std::string, int> out;
  for (const PrimPath& id : host.GetRenderIndex()->GetRprimIds()) {
    out[id.GetParent().GetName().GetString()] = host.GetRenderIndex()->GetRprim(id)->GetSyncCount();
  }
  return out;
}

void ExpectSameColor(const cli::Frame& a, const cli::Frame& b, const std::string& what) {
  const auto& x = AovOf(a, "color");
  const auto& y = AovOf(b, "color");
  ASSERT_EQ(x.pixels.size(), y.pixels.size());
  std::size_t differ = 0;
  for (std::size_t p = 0; p < x.pixels.size(); ++p) differ += x.pixels[p] != y.pixels[p];
  EXPECT_EQ(differ, 0u) << what;
}

}  // namespace

TEST(MaterialVariants, SwitchingRebindsOnlyTheChangedPrimsAndLoadsOnlyWhatIsSelected) {
  const SceneSource src = FromWriter(scenegen::BuildMaterialVariantsScene(), "variants");
  cli::Host host(BuildRegistry());
  ASSERT_TRUE(host.Open(src, {}));
  ASSERT_TRUE(host.CreateRenderer());
  SceneDelegate& scene = *host.GetSceneDelegate();
  RenderIndex& index = *host.GetRenderIndex();
  EXPECT_EQ(scene.GetMaterialVariants(), (std::vector<std::string>{"green", "textured", "unused"}));
  EXPECT_EQ(scene.GetMaterialVariant(), "");
  const auto textures = [&] { return index.GetBprimIds(PrimTypeTokens().texture).size(); };
  const auto materials = [&] { return index.GetSprimIds(PrimTypeTokens().material).size(); };
  EXPECT_EQ(textures(), 0u) << "the textured variant's image is not in the index until it is selected";
  EXPECT_EQ(materials(), 2u) << "red and blue only";

  auto first = host.Render(Frame());
  ASSERT_TRUE(first) << first.error().ToString();
  EXPECT_EQ(Hues(host, *first), "rbr");

  struct Step {
    const char* variant;
    std::size_t dirty;    // rprims whose material changes
    const char* hues;     // left, middle, right
    std::size_t textures, materials;
  };
  const Step steps[] = {{"green", 2, "gbg", 0, 3}, {"textured", 1, "-bg", 1, 4}, {"unused", 2, "rbr", 1, 4}, {"green", 2, "gbg", 1, 4}};
  for (const Step& s : steps) {
    const auto before = RprimSyncs(host);
    ASSERT_TRUE(scene.SetMaterialVariant(s.variant)) << s.variant;
    EXPECT_EQ(scene.GetMaterialVariant(), s.variant);
    EXPECT_EQ(index.GetChangeTracker().GetDirtyPrims(PrimKind::Rprim).size(), s.dirty) << s.variant;
    auto frame = host.Render(Frame());
    ASSERT_TRUE(frame) << s.variant;
    EXPECT_EQ(Hues(host, *frame), s.hues) << s.variant;
    EXPECT_EQ(textures(), s.textures) << s.variant;
    EXPECT_EQ(materials(), s.materials) << s.variant;
    std::size_t synced = 0;
    for (const auto& [name, count] : RprimSyncs(host)) synced += std::size_t(count - before.at(name));
    EXPECT_EQ(synced, s.dirty) << s.variant << ": only the rebound prims re-sync";
  }
  // Loading with the variant draws what switching to it drew.
  auto switched = host.Render(Frame());
  cli::Host loaded(BuildRegistry());
  SceneLoadOptions withGreen;
  withGreen.materialVariant = "green";
  ASSERT_TRUE(loaded.Open(src, withGreen));
  ASSERT_TRUE(loaded.CreateRenderer());
  EXPECT_EQ(loaded.GetSceneDelegate()->GetMaterialVariant(), "green");
  EXPECT_EQ(loaded.GetRenderIndex()->GetSprimIds(PrimTypeTokens().material).size(), 2u) << "green and blue; red is not bound";
  auto direct = loaded.Render(Frame());
  ASSERT_TRUE(switched && direct);
  ExpectSameColor(*switched, *direct, "loaded with green vs switched to green");

  // Back to the default bindings: the first frame again.
  ASSERT_TRUE(scene.SetMaterialVariant(""));
  auto back = host.Render(Frame());
  ASSERT_TRUE(back);
  ExpectSameColor(*first, *back, "default bindings restored");
}

TEST(MaterialVariants, AnUnknownVariantIsAnErrorNamingTheVariants) {
  const SceneSource src = FromWriter(scenegen::BuildMaterialVariantsScene(), "variants");
  cli::Host host(BuildRegistry());
  SceneLoadOptions o;
  o.materialVariant = "purple";
  auto opened = host.Open(src, o);
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("no material variant named 'purple' (variants: green, textured, unused)"), std::string::npos)
      << opened.error().ToString();
  EXPECT_EQ(opened.error().jsonPointer, "/extensions/KHR_materials_variants/variants");
  ASSERT_TRUE(host.Open(src, {}));
  auto set = host.GetSceneDelegate()->SetMaterialVariant("purple");
  ASSERT_FALSE(set);
  EXPECT_NE(set.error().message.find("variants: green, textured, unused"), std::string::npos);
  EXPECT_EQ(host.GetSceneDelegate()->GetMaterialVariant(), "");
}

// Incremental edits on the GL path: a scripted edit re-syncs and re-uploads only what it
// touched (Hydra's dirty-bit contract), and the image changes accordingly.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "glRenderDelegate.h"
#include "gltfSceneDelegate.h"
#include "gltfWriter.h"
#include "hdgltf/schema/engine.h"
#include "hdgltf/schema/nodeRegistry.h"
#include "hdgltf/schema/tokens.h"

using namespace hdgltf;

namespace {

struct Fixture {
  gl::GlRenderDelegate renderer;
  gltf::GltfSceneDelegate scene;
  std::unique_ptr<RenderIndex> index;
  std::unique_ptr<RenderTask> task;
  Engine engine;
  PrimPath buffer = PrimPath::Parse("/Render/color").value();

  bool Init(const scenegen::GltfWriter& writer = scenegen::BuildDemoScene(), const char* camera = "/Scene/camera/camera") {
    SceneSource src;
    src.path = "demo.glb";
    src.bytes = std::make_shared<std::vector<std::uint8_t>>(writer.ToGlb());
    if (!scene.Load(src, {})) return false;
    if (auto ok = renderer.Initialize(); !ok) {
      ADD_FAILURE() << ok.error().ToString();
      return false;
    }
    renderer.SetRenderSetting(RenderSettingsTokens().msaaSamples, 1);
    index = std::make_unique<RenderIndex>(renderer);
    scene.Populate(*index);
    index->InsertBprim(PrimTypeTokens().renderBuffer, nullptr, buffer);
    auto* rb = dynamic_cast<RenderBuffer*>(index->GetBprim(PrimTypeTokens().renderBuffer, buffer));
    rb->Allocate(64, 36, AovFormat::Float32x4, false);
    RenderTask::Params p;
    p.cameraId = PrimPath::Parse(camera).value();
    p.viewport = {0, 0, 64, 36};
    p.aovBindings = {{AovTokens().color, buffer, nullptr, {}}};
    task = std::make_unique<RenderTask>(p);
    return true;
  }
  std::vector<float> Frame() {
    engine.Execute(*index, {task.get()});
    auto* rb = dynamic_cast<RenderBuffer*>(index->GetBprim(PrimTypeTokens().renderBuffer, buffer));
    const float* px = static_cast<const float*>(rb->Map());
    return std::vector<float>(px, px + 64 * 36 * 4);
  }
  int Stat(const char* k) { return ValueGetOr(renderer.GetRenderStats().at(k), 0); }
  ~Fixture() {
    index.reset();  // prims before the delegate
  }
};

}  // namespace

TEST(IncrementalSync, MaterialEditResyncsOneMaterialAndUploadsNothing) {
  Fixture f;
  ASSERT_TRUE(f.Init());
  const auto before = f.Frame();
  EXPECT_EQ(f.engine.GetLastSyncCount(), 26u + 26u + 1u + 1u + 1u);  // rprims, materials, camera, light, texture
  const int meshes = f.Stat("meshesUploaded"), programs = f.Stat("programsCompiled"), textures = f.Stat("texturesUploaded");
  const PrimPath mat = PrimPath::Parse("/Materials/m2_r2_12").value();
  ASSERT_TRUE(f.scene.SetMaterialParameter(mat.AppendChild("surface"), Token("base_color"), glm::vec3(0.0f, 0.2f, 1.0f)));
  const auto after = f.Frame();
  EXPECT_EQ(f.engine.GetLastSyncCount(), 1u);
  EXPECT_EQ(f.index->GetSprim(PrimTypeTokens().material, mat)->GetSyncCount(), 2u);
  EXPECT_EQ(f.Stat("meshesUploaded"), meshes);      // no geometry re-upload
  EXPECT_EQ(f.Stat("programsCompiled"), programs);  // a value edit is a uniform update
  EXPECT_EQ(f.Stat("texturesUploaded"), textures);
  EXPECT_NE(before, after);
}

TEST(IncrementalSync, TransformEditResyncsOnlyThatMesh) {
  Fixture f;
  ASSERT_TRUE(f.Init());
  const auto before = f.Frame();
  const int meshes = f.Stat("meshesUploaded");
  ASSERT_TRUE(f.scene.SetNodeLocalTransform("sphere_m0_r0", glm::translate(glm::dmat4(1.0), glm::dvec3(-2.0, 3.0, 0.5))));
  const auto after = f.Frame();
  EXPECT_EQ(f.engine.GetLastSyncCount(), 1u);
  EXPECT_EQ(f.index->GetRprim(PrimPath::Parse("/Scene/sphere_m0_r0/prim0").value())->GetSyncCount(), 2u);
  EXPECT_EQ(f.index->GetRprim(PrimPath::Parse("/Scene/sphere_m1_r0/prim0").value())->GetSyncCount(), 1u);
  EXPECT_EQ(f.Stat("meshesUploaded"), meshes);  // a transform is a uniform, not geometry
  EXPECT_NE(before, after);
}

TEST(IncrementalSync, NothingChangedMeansNothingSynced) {
  Fixture f;
  ASSERT_TRUE(f.Init());
  const auto a = f.Frame();
  const auto b = f.Frame();
  EXPECT_EQ(f.engine.GetLastSyncCount(), 0u);
  EXPECT_EQ(a, b);
}

// A further material model registered through the public API (node definition + GLSL), with
// no change to the core: networks using it render with its code.
TEST(IncrementalSync, RegisteredMaterialModelRendersAfterANetworkEdit) {
  NodeDefinition def;
  def.id = Token("test_emitter_surface");
  def.context = Token("surface");
  def.inputs.push_back({Token("glow"), NodeValueType::Color3, glm::vec3(0.25f, 0.5f, 0.75f), {}, {}, {}, {}, ""});
  def.outputs.push_back({Token("out"), NodeValueType::SurfaceShader});
  if (!NodeRegistry::GetBuiltin().Find(def.id)) {
    ASSERT_TRUE(NodeRegistry::RegisterBuiltin(def));
  }
  gl::RegisterSurfaceModel({def.id, "testEmitter",
                            "void testEmitter(inout SurfaceInputs s, vec3 glow) { s.customColor = true; s.color = glow; }", {}, {}});
  Fixture f;
  ASSERT_TRUE(f.Init());
  f.Frame();
  const auto materials = f.index->GetSprimIds(PrimTypeTokens().material);
  ASSERT_FALSE(materials.empty());
  for (const PrimPath& m : materials) {
    MaterialNetwork net;
    const PrimPath s = m.AppendChild("emitter");
    net.nodes[s].nodeTypeId = def.id;
    net.terminals[MaterialTerminalTokens().surface] = {s, NodeInputTokens().out};
    ASSERT_TRUE(f.scene.SetMaterialNetwork(m, net));
  }
  const std::vector<float> px = f.Frame();
  EXPECT_EQ(ValueGetOr(f.renderer.GetRenderStats().at("errors"), std::string()), "");
  std::size_t glowing = 0;
  for (std::size_t p = 0; p < px.size(); p += 4) {
    if (std::abs(px[p] - 0.25f) < 1e-5f && std::abs(px[p + 1] - 0.5f) < 1e-5f && std::abs(px[p + 2] - 0.75f) < 1e-5f) ++glowing;
  }
  EXPECT_GT(glowing, px.size() / 4 / 4);  // spheres and ground: a good part of the frame
}

// A scene without textures decodes, uploads and binds none; a textured one decodes each image
// once, however many frames are drawn.
TEST(IncrementalSync, UntexturedSceneDecodesAndBindsNoTextures) {
  Fixture plain;
  ASSERT_TRUE(plain.Init(scenegen::BuildDoubleSidedScene()));
  plain.Frame();
  plain.Frame();
  EXPECT_EQ(plain.scene.GetImagesDecoded(), 0);
  EXPECT_EQ(plain.Stat("texturesUploaded"), 0);
  EXPECT_EQ(plain.Stat("textureBinds"), 0);
  EXPECT_GT(plain.Stat("drawCalls"), 0);
  Fixture textured;
  ASSERT_TRUE(textured.Init());
  textured.Frame();
  textured.Frame();
  EXPECT_EQ(textured.scene.GetImagesDecoded(), 1);  // the demo's one checker image
  EXPECT_EQ(textured.Stat("texturesUploaded"), 1);
  EXPECT_GT(textured.Stat("textureBinds"), 0);
}

// An image edit re-syncs the one texture prim that reads it and re-uploads that texture only;
// geometry and programs stay, and the frame shows the new image.
TEST(IncrementalSync, ImageEditResyncsOnlyItsTexture) {
  Fixture f;
  ASSERT_TRUE(f.Init(scenegen::BuildTexturedQuadScene()));
  const auto before = f.Frame();
  const int meshes = f.Stat("meshesUploaded"), programs = f.Stat("programsCompiled"), textures = f.Stat("texturesUploaded");
  EXPECT_EQ(textures, 1);
  const auto green = scenegen::EncodePng(scenegen::MakeChecker(16, 2, {20, 200, 20, 255}, {20, 200, 20, 255}));
  ASSERT_FALSE(green.empty());
  ASSERT_TRUE(f.scene.SetImage("checker", green));
  const auto after = f.Frame();
  EXPECT_EQ(f.engine.GetLastSyncCount(), 1u);
  const auto tex = f.index->GetBprimIds(PrimTypeTokens().texture);
  ASSERT_EQ(tex.size(), 1u);
  EXPECT_EQ(f.index->GetBprim(PrimTypeTokens().texture, tex[0])->GetSyncCount(), 2u);
  EXPECT_EQ(f.Stat("meshesUploaded"), meshes);
  EXPECT_EQ(f.Stat("programsCompiled"), programs);
  EXPECT_EQ(f.Stat("texturesUploaded"), textures + 1);
  EXPECT_EQ(f.scene.GetImagesDecoded(), 2);  // the old image and its replacement, once each
  // The quad covers the centre: checker red or blue before, green after.
  const std::size_t centre = (18 * 64 + 32) * 4;
  EXPECT_LT(before[centre + 1], std::max(before[centre], before[centre + 2]));
  EXPECT_GT(after[centre + 1], 2.0f * std::max(after[centre], after[centre + 2]));
  // A third frame syncs nothing.
  f.Frame();
  EXPECT_EQ(f.engine.GetLastSyncCount(), 0u);
}

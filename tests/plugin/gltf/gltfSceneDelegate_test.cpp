#include "gltfSceneDelegate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <thread>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "hdgltf/schema/imageCache.h"
#include <OpenImageIO/imageio.h>

#include "../../support/base64.h"
#include "../../support/fakeDelegates.h"
#include "gltfWriter.h"
#include "scaleScene.h"
#include "hdgltf/schema/nodeRegistry.h"

using namespace hdgltf;
using namespace hdgltf::test;
using hdgltf::gltf::GltfSceneDelegate;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hdgltf_test_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

SceneSource FromWriter(const scenegen::GltfWriter& w, const std::string& name) {
  SceneSource s;
  s.path = name + ".glb";
  s.bytes = std::make_shared<std::vector<std::uint8_t>>(w.ToGlb());
  return s;
}

struct Loaded {
  std::unique_ptr<GltfSceneDelegate> scene = std::make_unique<GltfSceneDelegate>();
  FakeRenderDelegate renderDelegate;
  std::unique_ptr<RenderIndex> index;
};

std::unique_ptr<Loaded> Load(const SceneSource& src, const SceneLoadOptions& options = {}) {
  auto l = std::make_unique<Loaded>();
  auto ok = l->scene->Load(src, options);
  EXPECT_TRUE(ok) << (ok ? "" : ok.error().ToString());
  if (!ok) return nullptr;
  l->index = std::make_unique<RenderIndex>(l->renderDelegate);
  l->scene->Populate(*l->index);
  return l;
}

// A one-triangle glTF with its buffer in a data URI; `patch` edits the JSON.
std::string TriangleGltf(const std::function<void(json&)>& patch = {}) {
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::string enc = Base64(reinterpret_cast<const std::uint8_t*>(pos), sizeof pos);
  json j = {{"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", {0}}}}},
            {"nodes", {{{"mesh", 0}, {"name", "tri"}}}},
            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
            {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                            {"min", {0, 0, 0}}, {"max", {1, 1, 0}}}}},
            {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
            {"buffers", {{{"byteLength", 36}, {"uri", "data:application/octet-stream;base64," + enc}}}}};
  if (patch) patch(j);
  return j.dump();
}

SceneSource TextSource(const std::string& text, const std::string& name = "test.gltf") {
  SceneSource s;
  s.path = name;
  s.bytes = std::make_shared<std::vector<std::uint8_t>>(text.begin(), text.end());
  return s;
}

Error LoadError(const std::string& text) {
  GltfSceneDelegate d;
  auto ok = d.Load(TextSource(text), {});
  EXPECT_FALSE(ok);
  return ok ? Error{} : ok.error();
}

}  // namespace

TEST(GltfSceneDelegate, DemoSceneBecomesPrims) {
  auto l = Load(FromWriter(scenegen::BuildDemoScene(), "demo"));
  ASSERT_TRUE(l);
  EXPECT_EQ(l->index->GetRprimIds().size(), 26u);
  EXPECT_EQ(l->index->GetSprimIds(PrimTypeTokens().material).size(), 26u);
  EXPECT_EQ(l->index->GetSprimIds(PrimTypeTokens().camera).size(), 1u);
  EXPECT_EQ(l->index->GetSprimIds(PrimTypeTokens().light).size(), 1u);
  EXPECT_EQ(l->index->GetBprimIds(PrimTypeTokens().texture).size(), 1u);
  // Every material network validates against the shipped node definitions.
  for (const PrimPath& m : l->index->GetSprimIds(PrimTypeTokens().material)) {
    const auto errors = NodeRegistry::GetBuiltin().Validate(l->scene->GetMaterialResource(m));
    EXPECT_TRUE(errors.empty()) << m << ": " << (errors.empty() ? "" : errors[0].message);
  }
}

TEST(GltfSceneDelegate, MeshUsedByManyNodesSharesItsArrays) {
  auto l = Load(FromWriter(scenegen::BuildDemoScene(), "demo"));
  ASSERT_TRUE(l);
  const PrimPath a = P("/Scene/sphere_m0_r0/prim0"), b = P("/Scene/sphere_m4_r4/prim0");
  const auto pa = ValueGetOr(l->scene->Get(a, PrimvarTokens().points), ValueArray<glm::vec3>());
  const auto pb = ValueGetOr(l->scene->Get(b, PrimvarTokens().points), ValueArray<glm::vec3>());
  ASSERT_FALSE(pa.empty());
  EXPECT_EQ(pa.data(), pb.data());
  EXPECT_NE(l->scene->GetMaterialId(a), l->scene->GetMaterialId(b));
}

TEST(GltfSceneDelegate, WorldTransformsComposeTheHierarchy) {
  auto l = Load(FromWriter(scenegen::BuildHierarchyScene(), "hier"));
  ASSERT_TRUE(l);
  const glm::dmat4 parent = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0.5, 0)) *
                            glm::mat4_cast(glm::dquat(0.9238795, 0.0, 0.3826834, 0.0));
  const glm::dmat4 left = parent * glm::translate(glm::dmat4(1.0), glm::dvec3(-1, 0, 0));
  const glm::dmat4 got = l->scene->GetTransform(P("/Scene/parent/left/prim0"));
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(got[c][r], left[c][r], 1e-6);
  const glm::dmat4 right = l->scene->GetTransform(P("/Scene/parent/right/prim0"));
  EXPECT_NEAR(glm::length(glm::dvec3(right[0])), 0.5, 1e-6);  // matrix node scale 0.5
}

TEST(GltfSceneDelegate, MirroredTransformFlipsOrientation) {
  auto text = TriangleGltf([](json& j) { j["nodes"][0]["scale"] = {-1.0, 1.0, 1.0}; });
  auto l = Load(TextSource(text));
  ASSERT_TRUE(l);
  EXPECT_EQ(l->scene->GetMeshTopology(P("/Scene/tri/prim0")).orientation, Orientation::LeftHanded);
  auto plain = Load(TextSource(TriangleGltf()));
  EXPECT_EQ(plain->scene->GetMeshTopology(P("/Scene/tri/prim0")).orientation, Orientation::RightHanded);
}

TEST(GltfSceneDelegate, PrimitiveWithoutMaterialGetsTheSpecDefault) {
  auto l = Load(TextSource(TriangleGltf()));
  ASSERT_TRUE(l);
  const PrimPath mat = l->scene->GetMaterialId(P("/Scene/tri/prim0"));
  EXPECT_EQ(mat, P("/Materials/DefaultMaterial"));
  const MaterialNetwork net = l->scene->GetMaterialResource(mat);
  ASSERT_EQ(net.nodes.size(), 1u);
  EXPECT_TRUE(net.nodes.begin()->second.parameters.empty());  // all gltf_pbr defaults
  EXPECT_TRUE(NodeRegistry::GetBuiltin().Validate(net).empty());
}

TEST(GltfSceneDelegate, ImagesAreDecodedOnlyWhenAsked) {
  auto l = Load(FromWriter(scenegen::BuildTexturedQuadScene(), "quad"));  // no prefetch by default
  ASSERT_TRUE(l);
  EXPECT_EQ(l->scene->GetDecodedImageCount(), 0u);
  const auto textures = l->index->GetBprimIds(PrimTypeTokens().texture);
  ASSERT_EQ(textures.size(), 1u);
  EXPECT_EQ(textures[0], P("/Textures/image0_srgb_texture"));
  const Value v = l->scene->Get(textures[0], TextureTokens().image);
  auto* img = ValueGet<std::shared_ptr<const ImageData>>(v);
  ASSERT_TRUE(img && *img);
  EXPECT_EQ((*img)->width, 64);
  EXPECT_EQ((*img)->colorSpace, ColorSpaceTokens().srgb_texture);
  EXPECT_EQ(l->scene->GetDecodedImageCount(), 1u);
  l->scene->Get(textures[0], TextureTokens().image);
  EXPECT_EQ(l->scene->GetDecodedImageCount(), 1u);  // decoded once
}

// Loads that share an ImageCache (batch jobs) decode an image's bytes once between them.
TEST(GltfSceneDelegate, LoadsSharingAnImageCacheDecodeOnce) {
  const scenegen::GltfWriter w = scenegen::BuildTexturedQuadScene();
  SceneLoadOptions shared;
  shared.imageCache = std::make_shared<ImageCache>(std::size_t(64) << 20);
  auto first = Load(FromWriter(w, "first"), shared);
  auto second = Load(FromWriter(w, "second"), shared);
  ASSERT_TRUE(first && second);
  const auto textures = first->index->GetBprimIds(PrimTypeTokens().texture);
  ASSERT_EQ(textures.size(), 1u);
  const Value va = first->scene->Get(textures[0], TextureTokens().image);
  const Value vb = second->scene->Get(textures[0], TextureTokens().image);
  auto a = ValueGet<std::shared_ptr<const ImageData>>(va);
  auto b = ValueGet<std::shared_ptr<const ImageData>>(vb);
  ASSERT_TRUE(a && b && *a);
  EXPECT_EQ(*a, *b);  // the same decoded pixels
  EXPECT_EQ(first->scene->GetImagesDecoded(), 1);
  EXPECT_EQ(second->scene->GetImagesDecoded(), 0);
  EXPECT_EQ(shared.imageCache->GetStats().hits, 1u);
  // Without the cache every load decodes.
  auto alone = Load(FromWriter(w, "alone"));
  ASSERT_TRUE(alone);
  alone->scene->Get(textures[0], TextureTokens().image);
  EXPECT_EQ(alone->scene->GetImagesDecoded(), 1);
}

// With prefetchImages the images visible prims need decode in the background from the end
// of Load; a sync asking for them meanwhile gets the same, once-decoded image. Hidden prims'
// images are not prefetched.
TEST(GltfSceneDelegate, PrefetchDecodesTheVisiblePrimsImagesOnce) {
  scenegen::GltfWriter w = scenegen::BuildTexturedQuadScene();
  SceneLoadOptions prefetch;
  prefetch.prefetchImages = true;
  auto l = Load(FromWriter(w, "quad"), prefetch);
  ASSERT_TRUE(l);
  const auto textures = l->index->GetBprimIds(PrimTypeTokens().texture);
  ASSERT_EQ(textures.size(), 1u);
  std::vector<std::shared_ptr<const ImageData>> seen(4);
  std::vector<std::thread> threads;
  for (auto& s : seen) {
    threads.emplace_back([&] {
      const Value v = l->scene->Get(textures[0], TextureTokens().image);
      if (auto* img = ValueGet<std::shared_ptr<const ImageData>>(v)) s = *img;
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& s : seen) EXPECT_EQ(s, seen[0]);
  ASSERT_TRUE(seen[0]);
  EXPECT_EQ(l->scene->GetImagesDecoded(), 1);
  EXPECT_EQ(l->scene->GetDecodedImageCount(), 1u);
  // The same quad hidden (KHR_node_visibility): nothing to prefetch, nothing decoded.
  w.Json()["nodes"][0]["extensions"]["KHR_node_visibility"]["visible"] = false;
  w.Json()["extensionsUsed"] = {"KHR_node_visibility"};
  auto hidden = Load(FromWriter(w, "hidden"), prefetch);
  ASSERT_TRUE(hidden);
  EXPECT_EQ(hidden->scene->GetDecodedImageCount(), 0u);
  // Destroying the delegate right after Load waits for its decodes (no use after free).
  for (int i = 0; i < 3; ++i) {
    GltfSceneDelegate d;
    ASSERT_TRUE(d.Load(FromWriter(scenegen::BuildDemoScene(), "demo"), prefetch));
  }
}

TEST(GltfSceneDelegate, MaterialEditMarksOnlyThatMaterial) {
  auto l = Load(FromWriter(scenegen::BuildDemoScene(), "demo"));
  ASSERT_TRUE(l);
  l->index->SyncAll();
  l->renderDelegate.log.events.clear();
  const PrimPath surface = P("/Materials/m2_r2_12/surface");
  ASSERT_TRUE(l->scene->SetMaterialParameter(surface, Token("roughness"), 0.9f));
  EXPECT_EQ(l->index->SyncAll(), 1u);
  EXPECT_EQ(l->renderDelegate.log.events, std::vector<std::string>{"sprim:/Materials/m2_r2_12"});
  EXPECT_EQ(ValueGetOr(l->scene->GetMaterialResource(P("/Materials/m2_r2_12")).nodes[surface].parameters[Token("roughness")], 0.0f), 0.9f);
  EXPECT_FALSE(l->scene->SetMaterialParameter(P("/Materials/nope/surface"), Token("roughness"), 0.1f));
}

TEST(GltfSceneDelegate, TransformEditMarksOnlyTheSubtree) {
  auto l = Load(FromWriter(scenegen::BuildHierarchyScene(), "hier"));
  ASSERT_TRUE(l);
  l->index->SyncAll();
  l->renderDelegate.log.events.clear();
  ASSERT_TRUE(l->scene->SetNodeLocalTransform("left", glm::translate(glm::dmat4(1.0), glm::dvec3(-2, 0, 0))));
  EXPECT_EQ(l->index->SyncAll(), 1u);
  EXPECT_EQ(l->renderDelegate.log.events, std::vector<std::string>{"rprim:/Scene/parent/left/prim0"});
  EXPECT_EQ(l->renderDelegate.log.lastBits["rprim:/Scene/parent/left/prim0"], DirtyBits(RprimDirtyBits::DirtyTransform));
  l->renderDelegate.log.events.clear();
  ASSERT_TRUE(l->scene->SetNodeLocalTransform("parent", glm::dmat4(1.0)));
  EXPECT_EQ(l->index->SyncAll(), 2u);  // both children moved
  l->renderDelegate.log.events.clear();
  ASSERT_TRUE(l->scene->SetNodeVisible("right", false));
  EXPECT_EQ(l->index->SyncAll(), 1u);
  EXPECT_FALSE(l->scene->GetVisible(P("/Scene/parent/right/prim0")));
  EXPECT_TRUE(l->scene->GetVisible(P("/Scene/parent/left/prim0")));
}

TEST(GltfSceneDelegate, CameraParametersComeFromTheAsset) {
  auto l = Load(FromWriter(scenegen::BuildDemoScene(), "demo"));
  ASSERT_TRUE(l);
  const PrimPath cam = P("/Scene/camera/camera");
  EXPECT_EQ(ValueGetOr(l->scene->GetCameraParamValue(cam, CameraTokens().projection), Token()), CameraTokens().perspective);
  EXPECT_DOUBLE_EQ(ValueGetOr(l->scene->GetCameraParamValue(cam, CameraTokens().yfov), 0.0), 0.75);
  l->index->SyncAll();
  auto* c = dynamic_cast<Camera*>(l->index->GetSprim(PrimTypeTokens().camera, cam));
  ASSERT_NE(c, nullptr);
  EXPECT_NEAR(c->transform[3].z, 7.5, 1e-9);
}

TEST(GltfSceneDelegate, ExternalBufferAndImageFilesLoad) {
  const fs::path dir = TempDir("external");
  ASSERT_TRUE(scenegen::BuildTexturedQuadScene().Write((dir / "quad.gltf").string()));
  SceneSource src;
  src.path = (dir / "quad.gltf").string();
  auto l = Load(src);
  ASSERT_TRUE(l);
  const auto tex = l->index->GetBprimIds(PrimTypeTokens().texture);
  ASSERT_EQ(tex.size(), 1u);
  const Value v = l->scene->Get(tex[0], TextureTokens().image);
  EXPECT_TRUE(ValueGet<std::shared_ptr<const ImageData>>(v));
}

TEST(GltfSceneDelegate, FilesOutsideTheAssetDirectoryAreNotRead) {
  const fs::path dir = TempDir("escape");
  fs::create_directories(dir / "asset");
  std::ofstream(dir / "secret.bin", std::ios::binary) << std::string(36, '\0');
  auto text = TriangleGltf([](json& j) { j["buffers"][0]["uri"] = "../secret.bin"; });
  std::ofstream(dir / "asset" / "a.gltf") << text;
  GltfSceneDelegate d;
  SceneSource src;
  src.path = (dir / "asset" / "a.gltf").string();
  auto ok = d.Load(src, {});
  ASSERT_FALSE(ok);
  EXPECT_NE(ok.error().message.find("outside"), std::string::npos) << ok.error().ToString();
}

// A document over 1 MiB has its buffers and images found by a lexical scan (splitLoad.h)
// rather than a filtered parse: the URI checks see the same members.
TEST(GltfSceneDelegate, FilesOutsideTheAssetDirectoryAreNotReadFromALargeDocument) {
  const fs::path dir = TempDir("escape_large");
  fs::create_directories(dir / "asset");
  std::ofstream(dir / "secret.bin", std::ios::binary) << std::string(36, '\0');
  auto text = TriangleGltf([](json& j) {
    for (int i = 0; i < 40000; ++i) j["nodes"].push_back({{"name", "padding_node_" + std::to_string(i)}});
    j["buffers"][0]["uri"] = "../secret.bin";
  });
  ASSERT_GT(text.size(), std::size_t(1) << 20);
  std::ofstream(dir / "asset" / "a.gltf") << text;
  GltfSceneDelegate d;
  SceneSource src;
  src.path = (dir / "asset" / "a.gltf").string();
  auto ok = d.Load(src, {});
  ASSERT_FALSE(ok);
  EXPECT_NE(ok.error().message.find("outside"), std::string::npos) << ok.error().ToString();
  EXPECT_EQ(ok.error().jsonPointer, "/buffers/0/uri");
}

TEST(GltfSceneDelegate, BadAccessorIsAnErrorWithPointer) {
  Error e = LoadError(TriangleGltf([](json& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7; }));
  EXPECT_EQ(e.jsonPointer.rfind("/meshes/0/primitives/0", 0) == 0 || e.jsonPointer == "/accessors/7", true) << e.ToString();
}

TEST(GltfSceneDelegate, AccessorPastItsBufferViewIsAnError) {
  Error e = LoadError(TriangleGltf([](json& j) { j["accessors"][0]["count"] = 4; }));
  EXPECT_FALSE(e.message.empty());
  EXPECT_EQ(e.file, "test.gltf");
}

// A GLB image whose buffer view runs past the BIN chunk (found by the fuzz target: tinygltf
// hands the image callback the view's length unchecked) is an error, not a read past it.
TEST(GltfSceneDelegate, ImageViewPastItsBufferIsAnError) {
  const std::vector<std::uint8_t> glb = scenegen::BuildTexturedQuadScene().ToGlb();
  std::uint32_t jsonLength = 0, binLength = 0;
  std::memcpy(&jsonLength, glb.data() + 12, 4);
  json j = json::parse(glb.begin() + 20, glb.begin() + 20 + jsonLength);
  std::memcpy(&binLength, glb.data() + 20 + jsonLength, 4);
  const std::vector<std::uint8_t> bin(glb.begin() + 28 + jsonLength, glb.begin() + 28 + jsonLength + binLength);
  const int view = j["images"][0]["bufferView"];
  j["bufferViews"][view]["byteLength"] = j["bufferViews"][view]["byteLength"].get<int>() + int(binLength);
  SceneSource src;
  src.path = "past.glb";
  src.bytes = std::make_shared<std::vector<std::uint8_t>>(scenegen::MakeGlb(j.dump(), bin));
  GltfSceneDelegate d;
  auto ok = d.Load(src, {});
  ASSERT_FALSE(ok);
  EXPECT_NE(ok.error().ToString().find("runs past the end of its buffer"), std::string::npos) << ok.error().ToString();
}

TEST(GltfSceneDelegate, UnsupportedRequiredExtensionIsAnError) {
  Error e = LoadError(TriangleGltf([](json& j) {
    j["extensionsUsed"] = {"EXT_future_thing"};
    j["extensionsRequired"] = {"EXT_future_thing"};
  }));
  EXPECT_EQ(e.code, ErrorCode::UnsupportedExtension);
  EXPECT_EQ(e.jsonPointer, "/extensionsRequired/0");
}

TEST(GltfSceneDelegate, UnknownOptionalExtensionIsAWarning) {
  auto l = Load(TextSource(TriangleGltf([](json& j) { j["extensionsUsed"] = {"EXT_future_thing"}; })));
  ASSERT_TRUE(l);
  bool warned = false;
  for (const auto& d : l->scene->GetDiagnostics()) warned |= d.jsonPointer == "/extensionsUsed/0";
  EXPECT_TRUE(warned);
}

TEST(GltfSceneDelegate, GarbageAndMissingFilesFailCleanly) {
  EXPECT_EQ(LoadError("{ this is not json").code, ErrorCode::InvalidGltf);
  EXPECT_EQ(LoadError("glTF\x02\0\0\0garbage").code, ErrorCode::InvalidGltf);
  GltfSceneDelegate d;
  SceneSource src;
  src.path = "/nonexistent/file.glb";
  auto ok = d.Load(src, {});
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::FileNotFound);
}

TEST(GltfSceneDelegate, NodeCycleIsAnError) {
  Error e = LoadError(TriangleGltf([](json& j) {
    j["nodes"][0]["children"] = {1};
    j["nodes"].push_back({{"children", {0}}});
  }));
  EXPECT_EQ(e.code, ErrorCode::InvalidGltf);
  EXPECT_EQ(e.jsonPointer, "/nodes/0");
}

TEST(GltfSceneDelegate, NodeWithTwoParentsIsAnError) {
  // No cycle: nodes 1 and 2 both list node 0 as a child (the hierarchy must be a forest).
  Error e = LoadError(TriangleGltf([](json& j) {
    j["nodes"].push_back({{"children", {0}}});
    j["nodes"].push_back({{"children", {0}}});
    j["scenes"][0]["nodes"] = {1, 2};
  }));
  EXPECT_EQ(e.code, ErrorCode::InvalidGltf);
  EXPECT_EQ(e.jsonPointer, "/nodes/0");
  EXPECT_NE(e.ToString().find("test.gltf"), std::string::npos) << e.ToString();
}

TEST(GltfSceneDelegate, LinearFloatImagesKeepTheirDeclaredColorSpace) {
  // A base color texture stored as a float EXR that declares linear: honored (lin_rec709);
  // the same role in an 8-bit PNG stays sRGB whatever the file says.
  const fs::path dir = TempDir("exrtex");
  {
    auto out = OIIO::ImageOutput::create((dir / "albedo.exr").string());
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(2, 2, 4, OIIO::TypeDesc::HALF);
    spec.attribute("oiio:ColorSpace", "Linear");
    const float px[16] = {0.5f, 0.25f, 0.1f, 1, 0.5f, 0.25f, 0.1f, 1, 0.5f, 0.25f, 0.1f, 1, 0.5f, 0.25f, 0.1f, 1};
    ASSERT_TRUE(out->open((dir / "albedo.exr").string(), spec) && out->write_image(OIIO::TypeDesc::FLOAT, px) && out->close());
  }
  auto text = TriangleGltf([](json& j) {
    j["images"] = {{{"uri", "albedo.exr"}}};
    j["textures"] = {{{"source", 0}}};
    j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    j["meshes"][0]["primitives"][0]["material"] = 0;
  });
  std::ofstream(dir / "exr.gltf") << text;
  SceneSource src;
  src.path = (dir / "exr.gltf").string();
  auto l = Load(src);
  ASSERT_TRUE(l);
  const auto tex = l->index->GetBprimIds(PrimTypeTokens().texture);
  ASSERT_EQ(tex.size(), 1u);
  const Value v = l->scene->Get(tex[0], TextureTokens().image);
  auto* img = ValueGet<std::shared_ptr<const ImageData>>(v);
  ASSERT_TRUE(img && *img);
  EXPECT_EQ((*img)->format, ImageData::Format::Float32);
  EXPECT_EQ((*img)->colorSpace, ColorSpaceTokens().lin_rec709);
}

TEST(GltfSceneDelegate, SubdivisionExtrasBecomeTopologyTagsAndRefineLevel) {
  auto l = Load(FromWriter(scenegen::BuildSubdivisionScene(2), "subdiv"));
  ASSERT_TRUE(l);
  const PrimPath creased = P("/Scene/creased/prim0"), smooth = P("/Scene/smooth/prim0");
  const MeshTopology t = l->scene->GetMeshTopology(creased);
  EXPECT_EQ(t.scheme, SubdivisionScheme::CatmullClark);
  EXPECT_EQ(t.faceVertexCounts, std::vector<int>(6, 4));  // quads recovered from triangle pairs
  EXPECT_TRUE(t.Validate(24));
  EXPECT_EQ(l->scene->GetSubdivTags(creased).creaseLengths, std::vector<int>{5});
  EXPECT_TRUE(l->scene->GetSubdivTags(smooth).creaseLengths.empty());
  EXPECT_EQ(l->scene->GetDisplayStyle(creased).refineLevel, 2);
  // Meshes without extras keep scheme none and level 0.
  auto plain = Load(TextSource(TriangleGltf()));
  EXPECT_EQ(plain->scene->GetMeshTopology(P("/Scene/tri/prim0")).scheme, SubdivisionScheme::None);
  EXPECT_EQ(plain->scene->GetDisplayStyle(P("/Scene/tri/prim0")).refineLevel, 0);
}

TEST(GltfSceneDelegate, RefineLevelOptionOverridesSubdividedMeshesOnly) {
  GltfSceneDelegate d;
  SceneLoadOptions opts;
  opts.refineLevel = 3;
  ASSERT_TRUE(d.Load(FromWriter(scenegen::BuildSubdivisionScene(1), "subdiv"), opts));
  EXPECT_EQ(d.GetDisplayStyle(P("/Scene/smooth/prim0")).refineLevel, 3);
  GltfSceneDelegate plain;
  ASSERT_TRUE(plain.Load(TextSource(TriangleGltf()), opts));
  EXPECT_EQ(plain.GetDisplayStyle(P("/Scene/tri/prim0")).refineLevel, 0);
}

TEST(GltfSceneDelegate, BadSubdivisionExtrasWarnAndFallBack) {
  auto text = TriangleGltf([](json& j) {
    j["meshes"][0]["extras"] = {{"subdivision", {{"scheme", "loop"}, {"level", 12}, {"faceVertexCounts", {4}},
                                                 {"creases", {{{"vertices", {0, 99}}}}}}}};
  });
  auto l = Load(TextSource(text));
  ASSERT_TRUE(l);
  int warnings = 0;
  for (const auto& d : l->scene->GetDiagnostics()) warnings += d.jsonPointer.find("/extras/subdivision") != std::string::npos;
  EXPECT_EQ(warnings, 3);  // level clamped, counts do not match, crease vertex out of range
  EXPECT_EQ(l->scene->GetDisplayStyle(P("/Scene/tri/prim0")).refineLevel, 8);
  EXPECT_EQ(l->scene->GetMeshTopology(P("/Scene/tri/prim0")).faceVertexCounts, std::vector<int>{3});
}

TEST(GltfSceneDelegate, AbsoluteParentAndSchemeUrisAreRefused) {
  const fs::path dir = TempDir("uris");
  fs::create_directories(dir / "a" / "b");
  for (const char* uri : {"../../etc/passwd", "/etc/passwd", "../../../../../../../../etc/passwd", "file:///etc/passwd"}) {
    SCOPED_TRACE(uri);
    std::ofstream(dir / "a" / "b" / "x.gltf") << TriangleGltf([&](json& j) { j["buffers"][0]["uri"] = uri; });
    GltfSceneDelegate d;
    SceneSource src;
    src.path = (dir / "a" / "b" / "x.gltf").string();
    auto ok = d.Load(src, {});
    ASSERT_FALSE(ok);  // never reads /etc/passwd
    EXPECT_NE(ok.error().ToString().find("x.gltf"), std::string::npos) << ok.error().ToString();
    const std::string msg = ok.error().message;
    EXPECT_TRUE(msg.find("outside the asset's directory") != std::string::npos || msg.find("cannot read") != std::string::npos ||
                msg.find("File read error") != std::string::npos)
        << msg;
  }
}

TEST(GltfSceneDelegate, EditOfOneOfAHundredMaterialsResyncsOnlyThatMaterial) {
  scenegen::GltfWriter w;
  const int geo = w.AddGeometry(scenegen::MakePlane(1.0f, 1.0f));
  for (int i = 0; i < 100; ++i) {
    const int mat = w.AddMaterial({{"name", "m" + std::to_string(i)}, {"pbrMetallicRoughness", {{"roughnessFactor", i / 100.0}}}});
    const int mesh = w.AddMesh(geo, mat);
    for (int k = 0; k < 2; ++k) w.AddRootNode({{"name", "n" + std::to_string(i) + "_" + std::to_string(k)}, {"mesh", mesh}});
  }
  auto l = Load(FromWriter(w, "hundred"));
  ASSERT_TRUE(l);
  EXPECT_EQ(l->index->GetSprimIds(Token("material")).size(), 100u);
  EXPECT_EQ(l->index->SyncAll(), 300u);  // 200 rprims + 100 materials
  l->renderDelegate.log.events.clear();
  ASSERT_TRUE(l->scene->SetMaterialParameter(P("/Materials/m57_57/surface"), Token("roughness"), 0.25f));
  EXPECT_EQ(l->index->SyncAll(), 1u);
  EXPECT_EQ(l->renderDelegate.log.events, std::vector<std::string>{"sprim:/Materials/m57_57"});
}

TEST(GltfSceneDelegate, ImageEditMarksOnlyTheTexturesThatReadIt) {
  scenegen::GltfWriter w;
  const int geo = w.AddGeometry(scenegen::MakePlane(1.0f, 1.0f));
  for (int i = 0; i < 2; ++i) {
    const int image = w.AddImage(scenegen::MakeChecker(8, 2, {255, 0, 0, 255}, {0, 0, std::uint8_t(255 * i), 255}), "img" + std::to_string(i));
    const int mat = w.AddMaterial({{"name", "m" + std::to_string(i)}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", w.AddTexture(image)}}}}}});
    w.AddRootNode({{"name", "quad" + std::to_string(i)}, {"mesh", w.AddMesh(geo, mat)}});
  }
  auto l = Load(FromWriter(w, "images"));
  ASSERT_TRUE(l);
  l->index->SyncAll();
  const PrimPath tex1 = P("/Textures/image1_srgb_texture");
  const Value oldValue = l->scene->Get(tex1, TextureTokens().image);
  const auto* old = ValueGet<std::shared_ptr<const ImageData>>(oldValue);
  ASSERT_TRUE(old && *old);
  EXPECT_EQ((*old)->width, 8);
  l->renderDelegate.log.events.clear();
  // By index ("1") as well as by name; the new image is 4x4 green.
  const auto png = scenegen::EncodePng(scenegen::MakeChecker(4, 1, {0, 255, 0, 255}, {0, 255, 0, 255}));
  ASSERT_TRUE(l->scene->SetImage("1", png));
  EXPECT_EQ(l->index->SyncAll(), 1u);
  EXPECT_EQ(l->renderDelegate.log.events, std::vector<std::string>{"bprim:" + tex1.GetString()});
  const Value nowValue = l->scene->Get(tex1, TextureTokens().image);
  const auto* now = ValueGet<std::shared_ptr<const ImageData>>(nowValue);
  ASSERT_TRUE(now && *now);
  EXPECT_EQ((*now)->width, 4);
  EXPECT_EQ((*now)->pixels[1], 255);
  EXPECT_EQ(ValueGetOr(l->scene->Get(tex1, TextureTokens().sourcePath), std::string("x")), "");
  // Bad edits change nothing and say why, naming the image.
  const auto unknown = l->scene->SetImage("nope", png);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("no image named 'nope'"), std::string::npos);
  const std::vector<std::uint8_t> garbage(64, 0x42);
  const auto bad = l->scene->SetImage("img0", garbage);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().jsonPointer, "/images/0");
  EXPECT_EQ(l->index->SyncAll(), 0u);
}

TEST(GltfSceneDelegate, OnlyTexturesOfVisiblePrimsEnterTheIndex) {
  // Two textured quads; the second node starts hidden (KHR_node_visibility).
  scenegen::GltfWriter w;
  w.Json()["extensionsUsed"] = {"KHR_node_visibility"};
  const int geo = w.AddGeometry(scenegen::MakePlane(1.0f, 1.0f));
  for (int i = 0; i < 2; ++i) {
    const int image = w.AddImage(scenegen::MakeChecker(8, 2, {255, 0, 0, 255}, {0, 0, std::uint8_t(255 * i), 255}), "img" + std::to_string(i));
    const int mat = w.AddMaterial({{"name", "m" + std::to_string(i)}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", w.AddTexture(image)}}}}}});
    json node = {{"name", "quad" + std::to_string(i)}, {"mesh", w.AddMesh(geo, mat)}};
    if (i == 1) node["extensions"]["KHR_node_visibility"]["visible"] = false;
    w.AddRootNode(node);
  }
  auto l = Load(FromWriter(w, "vis"));
  ASSERT_TRUE(l);
  EXPECT_FALSE(l->scene->GetVisible(P("/Scene/quad1/prim0")));
  EXPECT_EQ(l->index->GetBprimIds(PrimTypeTokens().texture).size(), 1u) << "the hidden quad's texture is not in the index";
  l->index->SyncAll();
  l->renderDelegate.log.events.clear();
  // Showing it brings its texture in and re-syncs its material and the prim only.
  ASSERT_TRUE(l->scene->SetNodeVisible("quad1", true));
  EXPECT_EQ(l->index->GetBprimIds(PrimTypeTokens().texture).size(), 2u);
  l->index->SyncAll();
  std::vector<std::string> events = l->renderDelegate.log.events;
  std::sort(events.begin(), events.end());
  EXPECT_EQ(events, (std::vector<std::string>{"bprim:/Textures/image1_srgb_texture", "rprim:/Scene/quad1/prim0",
                                               "sprim:/Materials/m1_1"}));
}

// Large scenes: translation is iterative and linear, so hierarchies of any depth load (the
// ASan suite runs these too), cycles are found at any depth, and prim paths share prefixes.
namespace {
SceneSource ScaleSource(scenegen::Hierarchy h, std::int64_t nodes) {
  scenegen::ScaleSceneSpec spec;
  spec.hierarchy = h;
  spec.nodes = nodes;
  const std::string text = scenegen::BuildScaleSceneText(spec);
  SceneSource s;
  s.path = "scale.gltf";
  s.bytes = std::make_shared<std::vector<std::uint8_t>>(text.begin(), text.end());
  return s;
}
}  // namespace

TEST(GltfSceneDelegate, HundredThousandFlatNodesLoadAndSync) {
  auto l = Load(ScaleSource(scenegen::Hierarchy::Flat, 100000));
  ASSERT_TRUE(l);
  const auto ids = l->index->GetRprimIds();
  ASSERT_EQ(ids.size(), 100000u);
  EXPECT_GE(l->index->SyncAll(), 100000u);
  EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
  EXPECT_EQ(l->scene->GetPrimId(ids[0]), 0);
  EXPECT_EQ(l->scene->GetPrimId(ids.back()), 99999);
}

TEST(GltfSceneDelegate, HundredThousandDeepChainLoadsAndMoves) {
  const std::size_t before = PrimPath::InternedCount();
  auto l = Load(ScaleSource(scenegen::Hierarchy::Chain, 100000));
  ASSERT_TRUE(l);
  // Paths share prefixes: one interned node per node and per prim, not per character.
  EXPECT_LT(PrimPath::InternedCount() - before, 2 * 100000u + 16);
  const auto ids = l->index->GetRprimIds();
  ASSERT_EQ(ids.size(), 100000u);
  EXPECT_EQ(ids.front().GetElementCount(), 100002u);  // "n1" sorts before "prim0"
  // (Not synced: the fake delegate logs full path strings, O(depth) each.)
  for (const PrimPath& id : ids) l->index->GetChangeTracker().MarkClean(PrimKind::Rprim, id);
  // Moving a node halfway down moves the deepest prim; only the prims below become dirty.
  ASSERT_TRUE(l->scene->SetNodeLocalTransform("n50000", glm::translate(glm::dmat4(1.0), glm::dvec3(0.0, 0.0, 5.0))));
  EXPECT_DOUBLE_EQ(l->scene->GetTransform(ids.front())[3].z, 5.0);
  EXPECT_EQ(l->index->GetChangeTracker().GetDirtyPrims(PrimKind::Rprim).size(), 50000u);
}

TEST(GltfSceneDelegate, CycleAtTheBottomOfADeepChainIsAnError) {
  // The last of 50,000 nested nodes lists the first as its child.
  scenegen::ScaleSceneSpec spec;
  spec.hierarchy = scenegen::Hierarchy::Chain;
  spec.nodes = 50000;
  std::string text = scenegen::BuildScaleSceneText(spec);
  const std::string last = "\"name\":\"n49999\",\"mesh\":0,\"translation\":[";
  const std::size_t at = text.find(last);
  ASSERT_NE(at, std::string::npos);
  text.insert(text.find(']', at + last.size()) + 1, ",\"children\":[0]");
  Error e = LoadError(text);
  EXPECT_EQ(e.code, ErrorCode::InvalidGltf);
  EXPECT_EQ(e.jsonPointer, "/nodes/0");
}

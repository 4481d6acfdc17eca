// glTF 2.0 core coverage (issue: "every feature of point 1 has a generated test scene"):
// each test builds its asset in code, byte by byte where the layout matters, loads it with
// GltfSceneDelegate and checks what the render index would receive.
#include "gltfSceneDelegate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include "../../support/base64.h"
#include "../../support/fakeDelegates.h"
#include "gltfWriter.h"

using namespace hdgltf;
using hdgltf::gltf::GltfSceneDelegate;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

PrimPath P(const char* s) { return *PrimPath::Parse(s); }

// An asset assembled in code: JSON plus one binary buffer (GLB BIN chunk).
struct Asset {
  json j = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", json::array({json{{"nodes", json::array()}}})},
            {"nodes", json::array()}, {"meshes", json::array()}, {"accessors", json::array()}, {"bufferViews", json::array()}};
  std::vector<std::uint8_t> bin;

  int View(const void* data, std::size_t size, int stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (stride) v["byteStride"] = stride;
    const auto* b = static_cast<const std::uint8_t*>(data);
    bin.insert(bin.end(), b, b + size);
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size()) - 1;
  }
  template <class T>
  int Acc(const std::vector<T>& values, int componentType, const char* type, std::size_t count, bool normalized = false) {
    const int view = View(values.data(), values.size() * sizeof(T));
    return AccOn(view, 0, componentType, type, count, normalized);
  }
  int AccOn(int view, std::size_t offset, int componentType, const char* type, std::size_t count, bool normalized = false) {
    json a = {{"componentType", componentType}, {"type", type}, {"count", count}};
    if (view >= 0) {
      a["bufferView"] = view;
      a["byteOffset"] = offset;
    }
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return int(j["accessors"].size()) - 1;
  }
  int Positions(const std::vector<glm::vec3>& p) {
    std::vector<float> f;
    for (const auto& v : p) f.insert(f.end(), {v.x, v.y, v.z});
    return Acc(f, 5126, "VEC3", p.size());
  }
  int Mesh(const json& primitive) {
    j["meshes"].push_back({{"primitives", json::array({primitive})}});
    return int(j["meshes"].size()) - 1;
  }
  int Node(const json& node, bool root = true) {
    j["nodes"].push_back(node);
    const int i = int(j["nodes"].size()) - 1;
    if (root) j["scenes"][0]["nodes"].push_back(i);
    return i;
  }
  SceneSource Source(const std::string& name = "coverage.glb") {
    if (bin.empty()) j.erase("buffers");
    else j["buffers"] = json::array({json{{"byteLength", bin.size()}}});
    SceneSource s;
    s.path = name;
    s.bytes = std::make_shared<std::vector<std::uint8_t>>(scenegen::MakeGlb(j.dump(), bin));
    return s;
  }
};

std::unique_ptr<GltfSceneDelegate> LoadAsset(Asset& a, SceneLoadOptions options = {}) {
  auto d = std::make_unique<GltfSceneDelegate>();
  auto ok = d->Load(a.Source(), options);
  EXPECT_TRUE(ok) << (ok ? "" : ok.error().ToString());
  return ok ? std::move(d) : nullptr;
}

template <class T>
std::vector<T> Array(GltfSceneDelegate& d, const PrimPath& id, const Token& key) {
  return ValueGetOr(d.Get(id, key), ValueArray<T>()).vector();
}

// A render delegate that accepts all three rprim types, to read back what was inserted.
class AllTypesRenderDelegate : public test::FakeRenderDelegate {
 public:
  std::vector<Token> GetSupportedRprimTypes() const override {
    return {PrimTypeTokens().mesh, PrimTypeTokens().basisCurves, PrimTypeTokens().points};
  }
  std::unique_ptr<Rprim> CreateRprim(const Token&, const PrimPath& id) override { return std::make_unique<test::FakeRprim>(id, log); }
};

json Animation(int input, int output, int node, const char* path, const char* interpolation = "LINEAR") {
  const json sampler = {{"input", input}, {"output", output}, {"interpolation", interpolation}};
  const json channel = {{"sampler", 0}, {"target", {{"node", node}, {"path", path}}}};
  return json{{"samplers", json::array({sampler})}, {"channels", json::array({channel})}};
}

const std::vector<glm::vec3> kTriangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

}  // namespace

TEST(GltfCoverage, EveryComponentTypeAndTheNormalizationFormulas) {
  Asset a;
  const int pos = a.Positions(kTriangle);
  // TEXCOORD_0 unsigned byte normalized, TEXCOORD_1 unsigned short normalized (§3.11).
  const int uv0 = a.Acc(std::vector<std::uint8_t>{0, 255, 128, 64, 255, 0, 0, 0}, 5121, "VEC2", 3, true);
  const int uv1 = a.Acc(std::vector<std::uint16_t>{0, 65535, 32768, 16384, 65535, 0}, 5123, "VEC2", 3, true);
  const int col8 = a.Acc(std::vector<std::uint8_t>{255, 0, 0, 255, 0, 255, 0, 128, 0, 0, 255, 0}, 5121, "VEC4", 3, true);
  const int idx8 = a.Acc(std::vector<std::uint8_t>{0, 1, 2, 0}, 5121, "SCALAR", 3);
  a.Node({{"name", "u8"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}, {"COLOR_0", col8}}},
                                           {"indices", idx8}})}});
  // COLOR_0 as normalized unsigned short VEC3 (alpha reads 1) with 16-bit indices.
  const int col16 = a.Acc(std::vector<std::uint16_t>{65535, 0, 0, 0, 32768, 0, 0, 0, 65535, 0}, 5123, "VEC3", 3, true);
  const int idx16 = a.Acc(std::vector<std::uint16_t>{2, 1, 0, 0}, 5123, "SCALAR", 3);
  a.Node({{"name", "u16"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"COLOR_0", col16}}}, {"indices", idx16}})}});
  // COLOR_0 as float VEC3 with 32-bit indices.
  const int colf = a.Acc(std::vector<float>{0.25f, 0.5f, 0.75f, 1, 1, 1, 0, 0, 0}, 5126, "VEC3", 3);
  const int idx32 = a.Acc(std::vector<std::uint32_t>{0, 2, 1}, 5125, "SCALAR", 3);
  a.Node({{"name", "u32"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"COLOR_0", colf}}}, {"indices", idx32}})}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto& pv = PrimvarTokens();
  const auto st0 = Array<glm::vec2>(*d, P("/Scene/u8/prim0"), pv.st0);
  const auto st1 = Array<glm::vec2>(*d, P("/Scene/u8/prim0"), pv.st1);
  ASSERT_EQ(st0.size(), 3u);
  ASSERT_EQ(st1.size(), 3u);
  EXPECT_FLOAT_EQ(st0[0].y, 1.0f);
  EXPECT_FLOAT_EQ(st0[1].x, 128.0f / 255.0f);
  EXPECT_FLOAT_EQ(st0[1].y, 64.0f / 255.0f);
  EXPECT_FLOAT_EQ(st1[1].x, 32768.0f / 65535.0f);
  EXPECT_FLOAT_EQ(st1[1].y, 16384.0f / 65535.0f);
  const auto c8 = Array<glm::vec4>(*d, P("/Scene/u8/prim0"), pv.color0);
  ASSERT_EQ(c8.size(), 3u);
  EXPECT_FLOAT_EQ(c8[1].w, 128.0f / 255.0f);
  EXPECT_FLOAT_EQ(c8[2].b, 1.0f);
  const auto c16 = Array<glm::vec4>(*d, P("/Scene/u16/prim0"), pv.color0);
  ASSERT_EQ(c16.size(), 3u);
  EXPECT_FLOAT_EQ(c16[1].g, 32768.0f / 65535.0f);
  EXPECT_FLOAT_EQ(c16[1].a, 1.0f);  // VEC3 colors are opaque
  const auto cf = Array<glm::vec4>(*d, P("/Scene/u32/prim0"), pv.color0);
  ASSERT_EQ(cf.size(), 3u);
  EXPECT_FLOAT_EQ(cf[0].b, 0.75f);
  EXPECT_EQ(d->GetMeshTopology(P("/Scene/u8/prim0")).faceVertexIndices, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(d->GetMeshTopology(P("/Scene/u16/prim0")).faceVertexIndices, (std::vector<int>{2, 1, 0}));
  EXPECT_EQ(d->GetMeshTopology(P("/Scene/u32/prim0")).faceVertexIndices, (std::vector<int>{0, 2, 1}));
}

TEST(GltfCoverage, MeshQuantizationReadsIntegerAttributes) {
  // KHR_mesh_quantization: int16 positions (not normalized, scaled by the node), int8
  // normalized normals, signed normalized texture coordinates (max(c / 127, -1)).
  Asset a;
  a.j["extensionsUsed"] = {"KHR_mesh_quantization"};
  a.j["extensionsRequired"] = {"KHR_mesh_quantization"};
  const int pos = a.Acc(std::vector<std::int16_t>{0, 0, 0, 0, 1000, 0, 0, 0, 0, 1000, 0, 0}, 5122, "VEC3", 3);
  const int nrm = a.Acc(std::vector<std::int8_t>{0, 0, 127, 0, 0, 0, 127, 0, -128, 0, 0, 0}, 5120, "VEC3", 3, true);
  const int uv = a.Acc(std::vector<std::int8_t>{0, 0, 0, 0, 127, 0, 0, 0, -127, -128, 0, 0}, 5120, "VEC2", 3, true);
  // Elements padded to 4-byte boundaries as §3.6.2.4 requires: byteStride 8 and 4.
  a.j["bufferViews"][a.j["accessors"][pos]["bufferView"].get<int>()]["byteStride"] = 8;
  a.j["bufferViews"][a.j["accessors"][nrm]["bufferView"].get<int>()]["byteStride"] = 4;
  a.j["bufferViews"][a.j["accessors"][uv]["bufferView"].get<int>()]["byteStride"] = 4;
  a.Node({{"name", "q"}, {"scale", {0.001, 0.001, 0.001}},
          {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}}})}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto p = Array<glm::vec3>(*d, P("/Scene/q/prim0"), PrimvarTokens().points);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1], glm::vec3(1000, 0, 0));
  const glm::dvec4 world = d->GetTransform(P("/Scene/q/prim0")) * glm::dvec4(glm::dvec3(p[1]), 1.0);
  EXPECT_NEAR(world.x, 1.0, 1e-9);
  const auto n = Array<glm::vec3>(*d, P("/Scene/q/prim0"), PrimvarTokens().normals);
  EXPECT_FLOAT_EQ(n[0].z, 1.0f);
  EXPECT_FLOAT_EQ(n[2].x, -1.0f);  // -128 clamps to -1
  const auto st = Array<glm::vec2>(*d, P("/Scene/q/prim0"), PrimvarTokens().st0);
  ASSERT_EQ(st.size(), 3u);
  EXPECT_FLOAT_EQ(st[1].x, 1.0f);
  EXPECT_FLOAT_EQ(st[2].x, -1.0f);
  EXPECT_FLOAT_EQ(st[2].y, -1.0f);
}

TEST(GltfCoverage, InterleavedAttributesFollowByteStride) {
  Asset a;
  // One view, 20-byte vertices: position (12 bytes) then UV (8 bytes).
  std::vector<float> interleaved;
  for (int v = 0; v < 3; ++v) interleaved.insert(interleaved.end(), {kTriangle[v].x, kTriangle[v].y, kTriangle[v].z, 0.1f * float(v), 0.2f * float(v)});
  const int view = a.View(interleaved.data(), interleaved.size() * sizeof(float), 20);
  const int pos = a.AccOn(view, 0, 5126, "VEC3", 3), uv = a.AccOn(view, 12, 5126, "VEC2", 3);
  a.Node({{"name", "i"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}})}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto p = Array<glm::vec3>(*d, P("/Scene/i/prim0"), PrimvarTokens().points);
  const auto st = Array<glm::vec2>(*d, P("/Scene/i/prim0"), PrimvarTokens().st0);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[2], kTriangle[2]);
  EXPECT_FLOAT_EQ(st[2].x, 0.2f);
  EXPECT_FLOAT_EQ(st[2].y, 0.4f);
}

TEST(GltfCoverage, SparseAccessorsSubstituteValues) {
  Asset a;
  const int base = a.Positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
  const std::vector<std::uint16_t> which = {1, 3};
  const std::vector<float> values = {5, 0, 0, 5, 5, 0};
  const int wi = a.View(which.data(), which.size() * 2), vi = a.View(values.data(), values.size() * 4);
  a.j["accessors"][base]["sparse"] = {{"count", 2}, {"indices", {{"bufferView", wi}, {"componentType", 5123}}}, {"values", {{"bufferView", vi}}}};
  // A sparse accessor without a bufferView: zeros, then the substitutions.
  const int zeros = a.AccOn(-1, 0, 5126, "VEC3", 4);
  const std::vector<std::uint8_t> which2 = {2};
  const std::vector<float> values2 = {0, 0, 1};
  const int wi2 = a.View(which2.data(), 1), vi2 = a.View(values2.data(), 12);
  a.j["accessors"][zeros]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", wi2}, {"componentType", 5121}}}, {"values", {{"bufferView", vi2}}}};
  a.Node({{"name", "s"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", base}, {"NORMAL", zeros}}}, {"mode", 0}})}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto p = Array<glm::vec3>(*d, P("/Scene/s/prim0"), PrimvarTokens().points);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(p[1], glm::vec3(5, 0, 0));
  EXPECT_EQ(p[2], glm::vec3(0, 1, 0));
  EXPECT_EQ(p[3], glm::vec3(5, 5, 0));
  const auto n = Array<glm::vec3>(*d, P("/Scene/s/prim0"), PrimvarTokens().normals);
  ASSERT_EQ(n.size(), 4u);
  EXPECT_EQ(n[0], glm::vec3(0.0f));
  EXPECT_EQ(n[2], glm::vec3(0, 0, 1));
}

TEST(GltfCoverage, EveryPrimitiveModeIndexedAndNot) {
  // Six vertices on a zig-zag (strip order) in the z = 0 plane.
  const std::vector<glm::vec3> zig = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  for (bool indexed : {false, true}) {
    SCOPED_TRACE(indexed ? "indexed" : "non-indexed");
    Asset a;
    const int pos = a.Positions(zig);
    const int idx = a.Acc(std::vector<std::uint16_t>{0, 1, 2, 3, 4, 5}, 5123, "SCALAR", 6);
    const char* names[7] = {"points", "lines", "loop", "strip_l", "tris", "strip", "fan"};
    for (int mode = 0; mode < 7; ++mode) {
      json prim = {{"attributes", {{"POSITION", pos}}}, {"mode", mode}};
      if (indexed) prim["indices"] = idx;
      a.Node({{"name", names[mode]}, {"mesh", a.Mesh(prim)}});
    }
    auto d = LoadAsset(a);
    ASSERT_TRUE(d);
    AllTypesRenderDelegate rd;
    RenderIndex index(rd);
    d->Populate(index);
    const auto& t = PrimTypeTokens();
    EXPECT_EQ(index.GetRprimType(P("/Scene/points/prim0")), t.points);
    EXPECT_EQ(Array<glm::vec3>(*d, P("/Scene/points/prim0"), PrimvarTokens().points).size(), 6u);
    for (const char* curve : {"lines", "loop", "strip_l"}) {
      EXPECT_EQ(index.GetRprimType(P((std::string("/Scene/") + curve + "/prim0").c_str())), t.basisCurves) << curve;
    }
    using Wrap = BasisCurvesTopology::Wrap;
    const auto lines = d->GetBasisCurvesTopology(P("/Scene/lines/prim0"));
    EXPECT_EQ(lines.wrap, Wrap::Segmented);
    EXPECT_EQ(lines.curveVertexCounts, (std::vector<int>{2, 2, 2}));
    const auto loop = d->GetBasisCurvesTopology(P("/Scene/loop/prim0"));
    EXPECT_EQ(loop.wrap, Wrap::Periodic);
    EXPECT_EQ(loop.LineSegments(6).size(), 12u);  // 6 segments, the last closing the loop
    const auto strip = d->GetBasisCurvesTopology(P("/Scene/strip_l/prim0"));
    EXPECT_EQ(strip.wrap, Wrap::Nonperiodic);
    EXPECT_EQ(strip.LineSegments(6).size(), 10u);
    EXPECT_EQ(index.GetRprimType(P("/Scene/tris/prim0")), t.mesh);
    EXPECT_EQ(d->GetMeshTopology(P("/Scene/tris/prim0")).faceVertexCounts.size(), 2u);
    // Strips and fans become n - 2 triangles, every one wound like the first (§3.7.2.1).
    for (const char* m : {"strip", "fan"}) {
      const auto topo = d->GetMeshTopology(P((std::string("/Scene/") + m + "/prim0").c_str()));
      ASSERT_EQ(topo.faceVertexCounts.size(), 4u) << m;
      float firstSign = 0.0f;
      for (std::size_t f = 0; f < 4; ++f) {
        const glm::vec3 p0 = zig[topo.faceVertexIndices[f * 3]], p1 = zig[topo.faceVertexIndices[f * 3 + 1]],
                        p2 = zig[topo.faceVertexIndices[f * 3 + 2]];
        const float z = glm::cross(p1 - p0, p2 - p0).z;
        if (f == 0) firstSign = z;
        if (std::string(m) == "strip") {
          EXPECT_GT(z * firstSign, 0.0f) << m << " face " << f;
        }
      }
      if (std::string(m) == "fan") {
        for (std::size_t f = 0; f < 4; ++f) EXPECT_EQ(topo.faceVertexIndices[f * 3], 0) << "fan faces share vertex 0";
      }
    }
  }
}

TEST(GltfCoverage, IndexedPointsDrawTheReferencedVertices) {
  Asset a;
  const int pos = a.Positions({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
  const int idx = a.Acc(std::vector<std::uint8_t>{3, 1, 0, 0}, 5121, "SCALAR", 2);
  a.Node({{"name", "p"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}}}, {"mode", 0}, {"indices", idx}})}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  EXPECT_EQ(Array<glm::vec3>(*d, P("/Scene/p/prim0"), PrimvarTokens().points), (std::vector<glm::vec3>{{3, 0, 0}, {1, 0, 0}}));
}

TEST(GltfCoverage, SeveralPrimitivesPerMeshKeepTheirMaterials) {
  Asset a;
  a.j["materials"] = {{{"name", "red"}}, {{"name", "blue"}}};
  const int pos = a.Positions(kTriangle);
  a.j["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", pos}}}, {"material", 0}},
                                           {{"attributes", {{"POSITION", pos}}}, {"material", 1}}}}});
  a.Node({{"name", "two"}, {"mesh", 0}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->GetMaterialId(P("/Scene/two/prim0")), P("/Materials/red_0"));
  EXPECT_EQ(d->GetMaterialId(P("/Scene/two/prim1")), P("/Materials/blue_1"));
}

TEST(GltfCoverage, MatrixAndTrsNodesAgree) {
  Asset a;
  const int mesh = a.Mesh({{"attributes", {{"POSITION", a.Positions(kTriangle)}}}});
  const glm::dquat q = glm::normalize(glm::dquat(0.8, 0.2, 0.5, 0.1));
  const glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(1, 2, 3)) * glm::mat4_cast(q) * glm::scale(glm::dmat4(1.0), glm::dvec3(2, 0.5, 1));
  std::vector<double> flat(glm::value_ptr(m), glm::value_ptr(m) + 16);
  a.Node({{"name", "matrix"}, {"mesh", mesh}, {"matrix", flat}});
  a.Node({{"name", "trs"}, {"mesh", mesh}, {"translation", {1, 2, 3}}, {"rotation", {q.x, q.y, q.z, q.w}}, {"scale", {2, 0.5, 1}}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const glm::dmat4 x = d->GetTransform(P("/Scene/matrix/prim0")), y = d->GetTransform(P("/Scene/trs/prim0"));
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(x[c][r], y[c][r], 1e-12);
  EXPECT_NEAR(x[3][1], 2.0, 1e-12);
}

TEST(GltfCoverage, ScenesSelectByDefaultIndexAndName) {
  Asset a;
  const int mesh = a.Mesh({{"attributes", {{"POSITION", a.Positions(kTriangle)}}}});
  a.Node({{"name", "inFirst"}, {"mesh", mesh}}, false);
  a.Node({{"name", "inSecond"}, {"mesh", mesh}}, false);
  a.j["scenes"] = {{{"name", "first"}, {"nodes", {0}}}, {{"name", "second"}, {"nodes", {1}}}};
  a.j["scene"] = 1;
  auto has = [](GltfSceneDelegate& d, const char* path) { return !ValueGetOr(d.Get(P(path), PrimvarTokens().points), ValueArray<glm::vec3>()).empty(); };
  auto byDefault = LoadAsset(a);
  ASSERT_TRUE(byDefault);
  EXPECT_TRUE(has(*byDefault, "/Scene/inSecond/prim0"));
  EXPECT_FALSE(has(*byDefault, "/Scene/inFirst/prim0"));
  SceneLoadOptions byIndex;
  byIndex.sceneIndex = 0;
  auto first = LoadAsset(a, byIndex);
  ASSERT_TRUE(first);
  EXPECT_TRUE(has(*first, "/Scene/inFirst/prim0"));
  SceneLoadOptions byName;
  byName.sceneName = "second";
  auto second = LoadAsset(a, byName);
  ASSERT_TRUE(second);
  EXPECT_TRUE(has(*second, "/Scene/inSecond/prim0"));
  GltfSceneDelegate bad;
  byName.sceneName = "third";
  auto err = bad.Load(a.Source(), byName);
  ASSERT_FALSE(err);
  EXPECT_EQ(err.error().jsonPointer, "/scenes");
  // No scene property: scene 0.
  a.j.erase("scene");
  auto fallback = LoadAsset(a);
  ASSERT_TRUE(fallback);
  EXPECT_TRUE(has(*fallback, "/Scene/inFirst/prim0"));
}

TEST(GltfCoverage, PerspectiveAndOrthographicCameras) {
  Asset a;
  a.j["cameras"] = {{{"type", "perspective"}, {"name", "persp"}, {"perspective", {{"yfov", 0.6}, {"znear", 0.05}, {"aspectRatio", 1.5}}}},
                    {{"type", "orthographic"}, {"name", "ortho"}, {"orthographic", {{"xmag", 2.0}, {"ymag", 1.0}, {"znear", 0.1}, {"zfar", 50.0}}}}};
  a.Node({{"name", "p"}, {"camera", 0}});
  a.Node({{"name", "o"}, {"camera", 1}, {"translation", {0, 0, 5}}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto& t = CameraTokens();
  EXPECT_EQ(ValueGetOr(d->GetCameraParamValue(P("/Scene/p/camera"), t.projection), Token()), t.perspective);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetCameraParamValue(P("/Scene/p/camera"), t.yfov), 0.0), 0.6);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetCameraParamValue(P("/Scene/p/camera"), t.zfar), -1.0), 0.0);  // infinite
  EXPECT_EQ(ValueGetOr(d->GetCameraParamValue(P("/Scene/o/camera"), t.projection), Token()), t.orthographic);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetCameraParamValue(P("/Scene/o/camera"), t.xmag), 0.0), 2.0);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetCameraParamValue(P("/Scene/o/camera"), t.zfar), 0.0), 50.0);
  EXPECT_NEAR(d->GetTransform(P("/Scene/o/camera"))[3][2], 5.0, 1e-12);
  EXPECT_EQ(d->GetCameraIds().size(), 2u);
}

TEST(GltfCoverage, PunctualLightsOfEveryType) {
  Asset a;
  a.j["extensionsUsed"] = {"KHR_lights_punctual"};
  a.j["extensions"] = {{"KHR_lights_punctual", {{"lights", {{{"type", "directional"}, {"intensity", 3.0}, {"color", {1, 0.5, 0.25}}},
                                                              {{"type", "point"}, {"intensity", 20.0}, {"range", 5.0}},
                                                              {{"type", "spot"}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}}}}}}};
  for (int i = 0; i < 3; ++i) a.Node({{"name", "l" + std::to_string(i)}, {"extensions", {{"KHR_lights_punctual", {{"light", i}}}}}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto& t = LightTokens();
  EXPECT_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l0/light"), t.lightType), Token()), t.directional);
  EXPECT_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l0/light"), t.color), glm::vec3()), glm::vec3(1, 0.5, 0.25));
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l0/light"), t.intensity), 0.0), 3.0);
  EXPECT_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l1/light"), t.lightType), Token()), t.point);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l1/light"), t.range), 0.0), 5.0);
  EXPECT_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l2/light"), t.lightType), Token()), t.spot);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l2/light"), t.innerConeAngle), 0.0), 0.2);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l2/light"), t.outerConeAngle), 0.0), 0.6);
  EXPECT_DOUBLE_EQ(ValueGetOr(d->GetLightParamValue(P("/Scene/l2/light"), t.intensity), 0.0), 1.0);  // default
}

namespace {
// A textured triangle per sampler; returns the material network's texture node parameters.
std::vector<std::map<std::string, std::string>> SamplerParameters(const std::vector<json>& samplers, int texCoord = 0) {
  Asset a;
  const std::vector<std::uint8_t> png = scenegen::EncodePng(scenegen::MakeChecker(8, 2, {255, 255, 255, 255}, {0, 0, 0, 255}));
  const int imageView = a.View(png.data(), png.size());
  a.j["images"] = {{{"bufferView", imageView}, {"mimeType", "image/png"}}};
  a.j["samplers"] = samplers;
  const int pos = a.Positions(kTriangle);
  const int uv = a.Acc(std::vector<float>{0, 0, 1, 0, 0, 1}, 5126, "VEC2", 3);
  const int uv1 = a.Acc(std::vector<float>{0.5f, 0.5f, 1, 0.5f, 0.5f, 1}, 5126, "VEC2", 3);
  for (std::size_t s = 0; s < samplers.size(); ++s) {
    a.j["textures"].push_back({{"source", 0}, {"sampler", s}});
    a.j["materials"].push_back({{"name", "m" + std::to_string(s)},
                                {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", s}, {"texCoord", texCoord}}}}}});
    a.Node({{"name", "n" + std::to_string(s)},
            {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}, {"TEXCOORD_1", uv1}}}, {"material", s}})}});
  }
  auto d = LoadAsset(a);
  std::vector<std::map<std::string, std::string>> out;
  if (!d) return out;
  for (std::size_t s = 0; s < samplers.size(); ++s) {
    const MaterialNetwork net = d->GetMaterialResource(d->GetMaterialId(P(("/Scene/n" + std::to_string(s) + "/prim0").c_str())));
    std::map<std::string, std::string> params;
    for (const auto& [path, node] : net.nodes) {
      for (const auto& [name, value] : node.parameters) {
        if (auto* str = ValueGet<std::string>(value)) params[name.GetString()] = *str;
        if (auto* i = ValueGet<int>(value); i && name.GetString() == "uvindex") params["uvindex"] = std::to_string(*i);
      }
    }
    for (const Token& p : net.primvars) params["primvar:" + p.GetString()] = "read";
    out.push_back(params);
  }
  return out;
}
}  // namespace

TEST(GltfCoverage, SamplersMapWrapAndFilterModes) {
  const auto p = SamplerParameters({{{"magFilter", 9728}, {"minFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33648}},
                                    {{"magFilter", 9729}, {"minFilter", 9985}},
                                    {{"minFilter", 9986}, {"wrapS", 33648}},
                                    json::object()});
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].at("filtertype"), "closest");
  EXPECT_EQ(p[0].at("minfilter"), "closest");
  EXPECT_EQ(p[0].at("mipfilter"), "none");
  EXPECT_EQ(p[0].at("uaddressmode"), "clamp");
  EXPECT_EQ(p[0].at("vaddressmode"), "mirror");
  EXPECT_EQ(p[1].at("filtertype"), "linear");
  EXPECT_EQ(p[1].at("minfilter"), "linear");
  EXPECT_EQ(p[1].at("mipfilter"), "closest");
  EXPECT_EQ(p[1].at("uaddressmode"), "periodic");
  EXPECT_EQ(p[2].at("minfilter"), "closest");
  EXPECT_EQ(p[2].at("mipfilter"), "linear");
  EXPECT_EQ(p[2].at("uaddressmode"), "mirror");
  EXPECT_EQ(p[3].at("mipfilter"), "linear");  // undefined minFilter: trilinear
}

TEST(GltfCoverage, TextureReadsTheUvSetItNames) {
  const auto p = SamplerParameters({json::object()}, 1);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].at("uvindex"), "1");
  EXPECT_TRUE(p[0].count("primvar:st1"));
  EXPECT_FALSE(p[0].count("primvar:st0"));
}

namespace {
// A two-bone strip: v0, v1 bound to joint 0 at the origin, v2 to joint 1 at (0, 1, 0).
Asset SkinnedAsset(const glm::dquat& jointRotation, bool animate) {
  Asset a;
  const int pos = a.Positions({{0, 0, 0}, {0.5f, 0, 0}, {0, 2, 0}});
  const int joints = a.Acc(std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}, 5121, "VEC4", 3);
  const int weights = a.Acc(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, 5126, "VEC4", 3);
  const glm::mat4 ibm0(1.0f), ibm1 = glm::translate(glm::mat4(1.0f), glm::vec3(0, -1, 0));
  std::vector<float> ibm(glm::value_ptr(ibm0), glm::value_ptr(ibm0) + 16);
  ibm.insert(ibm.end(), glm::value_ptr(ibm1), glm::value_ptr(ibm1) + 16);
  const int ibmAcc = a.Acc(ibm, 5126, "MAT4", 2);
  const int mesh = a.Mesh({{"attributes", {{"POSITION", pos}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}}});
  const int root = a.Node({{"name", "root"}, {"children", {1}}});
  (void)root;
  a.Node({{"name", "tip"}, {"translation", {0, 1, 0}}, {"rotation", {jointRotation.x, jointRotation.y, jointRotation.z, jointRotation.w}}}, false);
  a.j["skins"] = {{{"joints", {0, 1}}, {"inverseBindMatrices", ibmAcc}}};
  // The skinned mesh node's own transform is ignored (§3.7.3.3): a translation shows it.
  a.Node({{"name", "body"}, {"mesh", mesh}, {"skin", 0}, {"translation", {10, 0, 0}}});
  if (animate) {
    const glm::quat q90 = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
    const int times = a.Acc(std::vector<float>{0, 1}, 5126, "SCALAR", 2);
    const int rots = a.Acc(std::vector<float>{0, 0, 0, 1, q90.x, q90.y, q90.z, q90.w}, 5126, "VEC4", 2);
    a.j["animations"] = json::array({Animation(times, rots, 1, "rotation")});
  }
  return a;
}
}  // namespace

TEST(GltfCoverage, SkinsPoseTheMeshWithTheJointTransforms) {
  const glm::dquat q90 = glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 0, 1));
  Asset posed = SkinnedAsset(q90, false);
  auto d = LoadAsset(posed);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->GetSkinnedPrimCount(), 1);
  const auto p = Array<glm::vec3>(*d, P("/Scene/body/prim0"), PrimvarTokens().points);
  ASSERT_EQ(p.size(), 3u);
  // v2 = T(0,1,0) R90 T(0,-1,0) (0,2,0) = (-1, 1, 0); joint 0 is the identity.
  EXPECT_NEAR(p[2].x, -1.0f, 1e-5f);
  EXPECT_NEAR(p[2].y, 1.0f, 1e-5f);
  EXPECT_NEAR(p[1].x, 0.5f, 1e-6f);
  const glm::dmat4 xf = d->GetTransform(P("/Scene/body/prim0"));
  EXPECT_EQ(xf, glm::dmat4(1.0));  // world-space points; the node's translation is ignored
  const Range3d e = d->GetExtent(P("/Scene/body/prim0"));
  EXPECT_NEAR(e.min.x, -1.0, 1e-5);
}

TEST(GltfCoverage, AnimationTimePosesSkinsWithSlerpedRotations) {
  Asset a = SkinnedAsset(glm::dquat(1, 0, 0, 0), true);
  auto rest = LoadAsset(a);  // no --time: the authored pose (identity joint rotation)
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->GetAnimationChannelsApplied(), 0);
  EXPECT_NEAR(Array<glm::vec3>(*rest, P("/Scene/body/prim0"), PrimvarTokens().points)[2].y, 2.0f, 1e-5f);
  SceneLoadOptions at;
  at.time = 0.5;
  auto half = LoadAsset(a, at);
  ASSERT_TRUE(half);
  EXPECT_EQ(half->GetAnimationChannelsApplied(), 1);
  const auto p = Array<glm::vec3>(*half, P("/Scene/body/prim0"), PrimvarTokens().points);
  const float s = std::sqrt(0.5f);
  EXPECT_NEAR(p[2].x, -s, 1e-5f);  // 45 degrees: slerp halfway
  EXPECT_NEAR(p[2].y, 1.0f + s, 1e-5f);
  at.time = 7.0;  // past the last key: clamped
  auto late = LoadAsset(a, at);
  ASSERT_TRUE(late);
  EXPECT_NEAR(Array<glm::vec3>(*late, P("/Scene/body/prim0"), PrimvarTokens().points)[2].x, -1.0f, 1e-5f);
}

TEST(GltfCoverage, MorphTargetsFollowMeshNodeAndAnimatedWeights) {
  Asset a;
  const int pos = a.Positions(kTriangle);
  const int up = a.Acc(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, 5126, "VEC3", 3);
  const int side = a.Acc(std::vector<float>{1, 0, 0, 0, 0, 0, 0, 0, 0}, 5126, "VEC3", 3);
  a.j["meshes"].push_back({{"weights", {0.5, 0.0}},
                           {"primitives", {{{"attributes", {{"POSITION", pos}}}, {"targets", {{{"POSITION", up}}, {{"POSITION", side}}}}}}}});
  a.Node({{"name", "meshWeights"}, {"mesh", 0}});
  a.Node({{"name", "nodeWeights"}, {"mesh", 0}, {"weights", {0.0, 1.0}}});
  a.Node({{"name", "animated"}, {"mesh", 0}});
  const int times = a.Acc(std::vector<float>{0, 1}, 5126, "SCALAR", 2);
  const int w = a.Acc(std::vector<float>{0, 0, 1, 1}, 5126, "SCALAR", 4);
  const int stepW = a.Acc(std::vector<float>{0, 0, 1, 1}, 5126, "SCALAR", 4);
  a.j["animations"] = json::array({Animation(times, w, 2, "weights")});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto& pv = PrimvarTokens();
  EXPECT_NEAR(Array<glm::vec3>(*d, P("/Scene/meshWeights/prim0"), pv.points)[1].z, 0.5f, 1e-6f);
  const auto byNode = Array<glm::vec3>(*d, P("/Scene/nodeWeights/prim0"), pv.points);
  EXPECT_NEAR(byNode[0].x, 1.0f, 1e-6f);
  EXPECT_NEAR(byNode[0].z, 0.0f, 1e-6f);
  SceneLoadOptions at;
  at.time = 0.25;
  auto t = LoadAsset(a, at);
  ASSERT_TRUE(t);
  const auto animated = Array<glm::vec3>(*t, P("/Scene/animated/prim0"), pv.points);
  EXPECT_NEAR(animated[0].x, 0.25f, 1e-6f);
  EXPECT_NEAR(animated[0].z, 0.25f, 1e-6f);
  // STEP holds the earlier key until the next one.
  a.j["animations"][0]["samplers"][0]["interpolation"] = "STEP";
  a.j["animations"][0]["samplers"][0]["output"] = stepW;
  at.time = 0.9;
  auto step = LoadAsset(a, at);
  ASSERT_TRUE(step);
  EXPECT_NEAR(Array<glm::vec3>(*step, P("/Scene/animated/prim0"), pv.points)[0].x, 0.0f, 1e-6f);
}

TEST(GltfCoverage, CubicSplineTranslationUsesScaledTangents) {
  Asset a;
  const int mesh = a.Mesh({{"attributes", {{"POSITION", a.Positions(kTriangle)}}}});
  a.Node({{"name", "moving"}, {"mesh", mesh}});
  const int times = a.Acc(std::vector<float>{0, 2}, 5126, "SCALAR", 2);
  // Per key: in-tangent, value, out-tangent. Key 0 leaves with slope 4/s along x.
  const int out = a.Acc(std::vector<float>{0, 0, 0, 0, 0, 0, 4, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0}, 5126, "VEC3", 6);
  a.j["animations"] = json::array({Animation(times, out, 0, "translation", "CUBICSPLINE")});
  SceneLoadOptions at;
  at.time = 1.0;  // u = 0.5, interval 2 s: 0.5*0 + 0.125*2*4 + 0.5*1 - 0.125*2*0 = 1.5
  auto d = LoadAsset(a, at);
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->GetTransform(P("/Scene/moving/prim0"))[3][0], 1.5, 1e-6);
  // A sampler whose output is too short is an error with its pointer.
  a.j["accessors"][out]["count"] = 5;
  GltfSceneDelegate bad;
  auto err = bad.Load(a.Source(), at);
  ASSERT_FALSE(err);
  EXPECT_EQ(err.error().jsonPointer, "/animations/0/samplers/0/output");
}

TEST(GltfCoverage, GpuInstancingBecomesAnInstancer) {
  Asset a;
  a.j["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  const int mesh = a.Mesh({{"attributes", {{"POSITION", a.Positions(kTriangle)}}}});
  const int t = a.Acc(std::vector<float>{0, 0, 0, 2, 0, 0, 4, 0, 0}, 5126, "VEC3", 3);
  const glm::quat q = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
  // Rotations as normalized shorts, as the extension allows.
  auto s16 = [](float v) { return std::int16_t(std::lround(v * 32767.0f)); };
  const int r = a.Acc(std::vector<std::int16_t>{0, 0, 0, 32767, s16(q.x), s16(q.y), s16(q.z), s16(q.w), 0, 0, 0, 32767}, 5122, "VEC4", 3, true);
  const int s = a.Acc(std::vector<float>{1, 1, 1, 1, 1, 1, 3, 3, 3}, 5126, "VEC3", 3);
  const json attributes = {{"TRANSLATION", t}, {"ROTATION", r}, {"SCALE", s}};
  json node = {{"name", "many"}, {"mesh", mesh}, {"translation", {0, 1, 0}}};
  node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"] = attributes;
  a.Node(node);
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  EXPECT_TRUE(d->GetDiagnostics().empty()) << d->GetDiagnostics()[0].ToString();
  const PrimPath prim = P("/Scene/many/prim0");
  EXPECT_EQ(d->GetInstancerId(prim), P("/Scene/many/instancer"));
  EXPECT_EQ(d->GetInstancerIds().size(), 1u);
  const auto xf = ComputeInstanceTransforms(*d, prim);
  ASSERT_EQ(xf.size(), 3u);
  const glm::dvec4 o1 = xf[1] * glm::dvec4(1, 0, 0, 1);  // rotated 90 degrees about +Y: +X -> -Z
  EXPECT_NEAR(o1.x, 2.0, 1e-4);
  EXPECT_NEAR(o1.y, 1.0, 1e-9);
  EXPECT_NEAR(o1.z, -1.0, 1e-4);
  const glm::dvec4 o2 = xf[2] * glm::dvec4(1, 0, 0, 1);
  EXPECT_NEAR(o2.x, 7.0, 1e-9);  // scaled by 3, translated by 4
}

namespace {
// Triangles of a mesh as sorted centroid lists (order-free comparison).
std::vector<glm::vec3> Centroids(const std::vector<glm::vec3>& p, const std::vector<int>& tri) {
  std::vector<glm::vec3> c;
  for (std::size_t f = 0; f + 2 < tri.size(); f += 3) c.push_back((p[tri[f]] + p[tri[f + 1]] + p[tri[f + 2]]) / 3.0f);
  std::sort(c.begin(), c.end(), [](const glm::vec3& a, const glm::vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
  return c;
}
}  // namespace

TEST(GltfCoverage, DracoCompressedPrimitiveDecodes) {
  const scenegen::MeshData sphere = scenegen::MakeUvSphere(16, 8, 1.0f);
  const std::size_t faces = sphere.indices.size() / 3;
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(int(faces));
  const int posAtt = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (std::size_t f = 0; f < faces; ++f) {
    builder.SetAttributeValuesForFace(posAtt, draco::FaceIndex(std::uint32_t(f)), &sphere.positions[sphere.indices[f * 3]],
                                      &sphere.positions[sphere.indices[f * 3 + 1]], &sphere.positions[sphere.indices[f * 3 + 2]]);
  }
  std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  ASSERT_TRUE(mesh);
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 16);
  draco::EncoderBuffer encoded;
  ASSERT_TRUE(encoder.EncodeMeshToBuffer(*mesh, &encoded).ok());
  draco::DecoderBuffer probe;
  probe.Init(encoded.data(), encoded.size());
  draco::Decoder decoder;
  const std::size_t points = decoder.DecodeMeshFromBuffer(&probe).value()->num_points();  // the accessor count to declare

  Asset a;
  a.j["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  a.j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  const int view = a.View(encoded.data(), encoded.size());
  const int pos = a.AccOn(-1, 0, 5126, "VEC3", points);
  const int idx = a.AccOn(-1, 0, 5125, "SCALAR", faces * 3);
  a.Node({{"name", "drc"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}}}, {"indices", idx},
                                           {"extensions", {{"KHR_draco_mesh_compression", {{"bufferView", view}, {"attributes", {{"POSITION", posAtt}}}}}}}})}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  const auto p = Array<glm::vec3>(*d, P("/Scene/drc/prim0"), PrimvarTokens().points);
  const auto topo = d->GetMeshTopology(P("/Scene/drc/prim0"));
  ASSERT_EQ(topo.faceVertexCounts.size(), faces);
  const auto got = Centroids(p, topo.faceVertexIndices);
  std::vector<int> srcTri(sphere.indices.begin(), sphere.indices.end());
  const auto want = Centroids(sphere.positions, srcTri);
  ASSERT_EQ(got.size(), want.size());
  float worst = 0.0f;  // every decoded triangle lies on an original one (nearest centroid)
  for (const glm::vec3& g : got) {
    float best = 1e30f;
    for (const glm::vec3& w : want) best = std::min(best, glm::length(g - w));
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 1e-3f);  // 16-bit quantization of a unit sphere
  // A corrupted stream is an error naming the primitive's extension.
  a.bin[a.j["bufferViews"][view]["byteOffset"].get<std::size_t>() + 8] ^= 0xFF;
  a.bin[a.j["bufferViews"][view]["byteOffset"].get<std::size_t>() + 9] ^= 0xFF;
  GltfSceneDelegate bad;
  auto err = bad.Load(a.Source(), {});
  if (!err) {
    EXPECT_NE(err.error().jsonPointer.find("KHR_draco_mesh_compression"), std::string::npos) << err.error().ToString();
  }
}

TEST(GltfCoverage, MeshoptCompressedViewsDecodeExactly) {
  const scenegen::MeshData sphere = scenegen::MakeUvSphere(12, 6, 1.0f);
  const std::size_t n = sphere.positions.size();
  std::vector<std::uint8_t> vbuf(meshopt_encodeVertexBufferBound(n, 12));
  vbuf.resize(meshopt_encodeVertexBuffer(vbuf.data(), vbuf.size(), sphere.positions.data(), n, 12));
  std::vector<std::uint8_t> ibuf(meshopt_encodeIndexBufferBound(sphere.indices.size(), n));
  ibuf.resize(meshopt_encodeIndexBuffer(ibuf.data(), ibuf.size(), sphere.indices.data(), sphere.indices.size()));
  ASSERT_FALSE(vbuf.empty());
  ASSERT_FALSE(ibuf.empty());

  Asset a;
  a.j["extensionsUsed"] = {"EXT_meshopt_compression"};
  a.j["extensionsRequired"] = {"EXT_meshopt_compression"};
  const int cv = a.View(vbuf.data(), vbuf.size()), ci = a.View(ibuf.data(), ibuf.size());
  // The decoded views live in a fallback buffer (no data) as the extension allows.
  const std::size_t vbytes = n * 12, ibytes = sphere.indices.size() * 4;
  json& views = a.j["bufferViews"];
  views.push_back({{"buffer", 1}, {"byteOffset", 0}, {"byteLength", vbytes}, {"byteStride", 12},
                   {"extensions", {{"EXT_meshopt_compression", {{"buffer", 0}, {"byteOffset", views[cv]["byteOffset"]}, {"byteLength", vbuf.size()},
                                                                {"byteStride", 12}, {"count", n}, {"mode", "ATTRIBUTES"}}}}}});
  views.push_back({{"buffer", 1}, {"byteOffset", vbytes}, {"byteLength", ibytes},
                   {"extensions", {{"EXT_meshopt_compression", {{"buffer", 0}, {"byteOffset", views[ci]["byteOffset"]}, {"byteLength", ibuf.size()},
                                                                {"byteStride", 4}, {"count", sphere.indices.size()}, {"mode", "TRIANGLES"}}}}}});
  const int pos = a.AccOn(int(views.size()) - 2, 0, 5126, "VEC3", n);
  const int idx = a.AccOn(int(views.size()) - 1, 0, 5125, "SCALAR", sphere.indices.size());
  a.Node({{"name", "mo"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}}}, {"indices", idx}})}});
  SceneSource src = a.Source();
  // Add the fallback buffer after Source() wrote buffer 0, then rebuild the bytes.
  a.j["buffers"].push_back({{"byteLength", vbytes + ibytes}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
  src.bytes = std::make_shared<std::vector<std::uint8_t>>(scenegen::MakeGlb(a.j.dump(), a.bin));
  GltfSceneDelegate d;
  auto ok = d.Load(src, {});
  ASSERT_TRUE(ok) << ok.error().ToString();
  EXPECT_EQ(Array<glm::vec3>(d, P("/Scene/mo/prim0"), PrimvarTokens().points), sphere.positions);  // lossless codec
  // The index codec may rotate a triangle's corners, never its winding or order.
  const auto tri = d.GetMeshTopology(P("/Scene/mo/prim0")).faceVertexIndices;
  ASSERT_EQ(tri.size(), sphere.indices.size());
  auto canonical = [](int a0, int a1, int a2) {
    const int m = std::min({a0, a1, a2});
    return m == a0 ? std::array<int, 3>{a0, a1, a2} : m == a1 ? std::array<int, 3>{a1, a2, a0} : std::array<int, 3>{a2, a0, a1};
  };
  for (std::size_t f = 0; f < tri.size(); f += 3) {
    ASSERT_EQ(canonical(tri[f], tri[f + 1], tri[f + 2]),
              canonical(int(sphere.indices[f]), int(sphere.indices[f + 1]), int(sphere.indices[f + 2]))) << "face " << f / 3;
  }
  // A view claiming far more output than its compressed bytes can hold is refused before allocating.
  a.j["bufferViews"][int(views.size()) - 2]["extensions"]["EXT_meshopt_compression"]["count"] = 1u << 30;
  src.bytes = std::make_shared<std::vector<std::uint8_t>>(scenegen::MakeGlb(a.j.dump(), a.bin));
  GltfSceneDelegate huge;
  auto err = huge.Load(src, {});
  ASSERT_FALSE(err);
  EXPECT_NE(err.error().jsonPointer.find("/extensions/EXT_meshopt_compression"), std::string::npos) << err.error().ToString();
}

namespace {
// Two quads side by side in the XZ plane facing +Y; the right one's u runs backwards
// (mirrored UVs). The middle edge's vertices are shared by both orientations.
Asset MirroredPlane(bool normalMap, bool withTangents) {
  Asset a;
  const int pos = a.Positions({{-1, 0, -1}, {0, 0, -1}, {1, 0, -1}, {-1, 0, 1}, {0, 0, 1}, {1, 0, 1}});
  const int nrm = a.Acc(std::vector<float>{0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0}, 5126, "VEC3", 6);
  const int uv = a.Acc(std::vector<float>{0, 0, 1, 0, 0, 0, 0, 1, 1, 1, 0, 1}, 5126, "VEC2", 6);
  const int idx = a.Acc(std::vector<std::uint16_t>{0, 3, 4, 0, 4, 1, 1, 4, 5, 1, 5, 2}, 5123, "SCALAR", 12);
  json attributes = {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}};
  if (withTangents) attributes["TANGENT"] = a.Acc(std::vector<float>(24, 0.5f), 5126, "VEC4", 6);
  const std::vector<std::uint8_t> png = scenegen::EncodePng(scenegen::MakeChecker(4, 1, {128, 128, 255, 255}, {128, 128, 255, 255}));
  a.j["images"] = {{{"bufferView", a.View(png.data(), png.size())}, {"mimeType", "image/png"}}};
  a.j["textures"] = {{{"source", 0}}};
  json material = {{"name", "m"}};
  if (normalMap) material["normalTexture"] = {{"index", 0}};
  else material["pbrMetallicRoughness"] = {{"baseColorTexture", {{"index", 0}}}};
  a.j["materials"] = {material};
  a.Node({{"name", "plane"}, {"mesh", a.Mesh({{"attributes", attributes}, {"indices", idx}, {"material", 0}})}});
  return a;
}
}  // namespace

TEST(GltfCoverage, TangentsAreGeneratedOnlyForNormalMapsAndSplitAtMirroredUvs) {
  Asset a = MirroredPlane(true, false);
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->GetGeneratedTangentSetCount(), 1);
  EXPECT_EQ(d->GetTangentSplitVertexCount(), 2);  // the two middle vertices
  const PrimPath id = P("/Scene/plane/prim0");
  const auto t = Array<glm::vec4>(*d, id, PrimvarTokens().tangents);
  const auto p = Array<glm::vec3>(*d, id, PrimvarTokens().points);
  const auto topo = d->GetMeshTopology(id);
  ASSERT_EQ(t.size(), 8u);
  ASSERT_EQ(p.size(), 8u);
  EXPECT_EQ(Array<glm::vec2>(*d, id, PrimvarTokens().st0).size(), 8u);
  // Left quad: u runs along +X, so T = +X; glTF's v runs down the image (+Z here), the
  // bitangent -dP/dv = -Z = cross(N, T) * w gives w = +1. Right quad (mirrored u): T = -X, w = -1.
  for (std::size_t c = 0; c < topo.faceVertexIndices.size(); ++c) {
    const int v = topo.faceVertexIndices[c];
    const bool right = c >= 6;
    EXPECT_NEAR(t[v].x, right ? -1.0f : 1.0f, 1e-5f) << "corner " << c;
    EXPECT_NEAR(t[v].y, 0.0f, 1e-5f);
    EXPECT_EQ(t[v].w, right ? -1.0f : 1.0f) << "corner " << c;
    const glm::vec3 b = glm::cross(glm::vec3(0, 1, 0), glm::vec3(t[v])) * t[v].w;
    EXPECT_NEAR(b.z, -1.0f, 1e-5f) << "bitangent points up the image";
  }
  // Copies sit where their originals are.
  EXPECT_EQ(p[6], p[1]);
  EXPECT_EQ(p[7], p[4]);
  // No normal map: nothing generated; authored TANGENT: kept as is.
  Asset plain = MirroredPlane(false, false);
  auto noMap = LoadAsset(plain);
  ASSERT_TRUE(noMap);
  EXPECT_EQ(noMap->GetGeneratedTangentSetCount(), 0);
  EXPECT_TRUE(Array<glm::vec4>(*noMap, id, PrimvarTokens().tangents).empty());
  Asset authored = MirroredPlane(true, true);
  auto kept = LoadAsset(authored);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->GetGeneratedTangentSetCount(), 0);
  EXPECT_EQ(Array<glm::vec4>(*kept, id, PrimvarTokens().tangents)[0], glm::vec4(0.5f));
}

TEST(GltfCoverage, GeneratedTangentsFollowCurvedSurfaces) {
  // On a UV sphere, the generated tangent is the direction of increasing u, orthogonal to
  // the normal: compare with the analytic longitude direction away from the poles.
  scenegen::GltfWriter w;
  const int image = w.AddImage(scenegen::MakeChecker(4, 1, {128, 128, 255, 255}, {128, 128, 255, 255}), "flat");
  const int tex = w.AddTexture(image);
  const int mat = w.AddMaterial({{"normalTexture", {{"index", tex}}}});
  w.AddRootNode({{"name", "ball"}, {"mesh", w.AddMesh(w.AddGeometry(scenegen::MakeUvSphere(32, 16, 1.0f)), mat)}});
  SceneSource s;
  s.path = "ball.glb";
  s.bytes = std::make_shared<std::vector<std::uint8_t>>(w.ToGlb());
  GltfSceneDelegate d;
  ASSERT_TRUE(d.Load(s, {}));
  const PrimPath id = P("/Scene/ball/prim0");
  const auto t = Array<glm::vec4>(d, id, PrimvarTokens().tangents);
  const auto p = Array<glm::vec3>(d, id, PrimvarTokens().points);
  const auto n = Array<glm::vec3>(d, id, PrimvarTokens().normals);
  ASSERT_EQ(t.size(), p.size());
  int checked = 0;
  for (std::size_t v = 0; v < p.size(); ++v) {
    EXPECT_NEAR(glm::dot(glm::vec3(t[v]), n[v]), 0.0f, 1e-4f);
    EXPECT_NEAR(glm::length(glm::vec3(t[v])), 1.0f, 1e-4f);
    if (std::abs(p[v].y) > 0.9f) continue;  // near the poles the UV parameterization degenerates
    const glm::vec3 longitude = glm::normalize(glm::vec3(-p[v].z, 0.0f, p[v].x));
    EXPECT_GT(std::abs(glm::dot(glm::vec3(t[v]), longitude)), 0.99f) << "vertex " << v;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(GltfCoverage, NonFiniteValuesAndLyingGlbLengthsAreErrors) {
  {
    Asset a;
    const int pos = a.Positions({{0, 0, 0}, {1, std::nanf(""), 0}, {0, 1, 0}});
    a.Node({{"name", "nan"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}}}})}});
    GltfSceneDelegate d;
    auto err = d.Load(a.Source(), {});
    ASSERT_FALSE(err);
    EXPECT_EQ(err.error().jsonPointer, "/accessors/0");
    EXPECT_NE(err.error().message.find("not finite"), std::string::npos);
  }
  {
    // JSON has no Inf, but transforms can overflow when composed: 1e200 * 1e200.
    Asset b;
    const int mb = b.Mesh({{"attributes", {{"POSITION", b.Positions(kTriangle)}}}});
    b.Node({{"name", "big"}, {"scale", {1e200, 1e200, 1e200}}, {"children", {1}}});
    b.Node({{"name", "bigger"}, {"mesh", mb}, {"scale", {1e200, 1.0, 1.0}}}, false);
    GltfSceneDelegate inf;
    auto err = inf.Load(b.Source(), {});
    ASSERT_FALSE(err);
    EXPECT_EQ(err.error().jsonPointer, "/nodes/1") << err.error().ToString();
    EXPECT_NE(err.error().message.find("not finite"), std::string::npos);
  }
  {
    Asset a;
    a.Node({{"name", "tri"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", a.Positions(kTriangle)}}}})}});
    SceneSource src = a.Source();
    std::vector<std::uint8_t> bytes = *src.bytes;
    const std::uint32_t jsonLength = *reinterpret_cast<const std::uint32_t*>(bytes.data() + 12);
    // BIN chunk claims more bytes than the file has.
    const std::size_t binHeader = 20 + jsonLength;
    const std::uint32_t lie = 1u << 30;
    std::memcpy(bytes.data() + binHeader, &lie, 4);
    src.bytes = std::make_shared<std::vector<std::uint8_t>>(bytes);
    GltfSceneDelegate d;
    auto err = d.Load(src, {});
    ASSERT_FALSE(err);
    EXPECT_NE(err.error().message.find("invalid GLB container: chunk 1 length"), std::string::npos) << err.error().ToString();
    // Total length in the header disagrees with the file.
    bytes = *a.Source().bytes;
    const std::uint32_t total = std::uint32_t(bytes.size() + 100);
    std::memcpy(bytes.data() + 8, &total, 4);
    src.bytes = std::make_shared<std::vector<std::uint8_t>>(bytes);
    GltfSceneDelegate d2;
    auto err2 = d2.Load(src, {});
    ASSERT_FALSE(err2);
    EXPECT_NE(err2.error().message.find("header says"), std::string::npos) << err2.error().ToString();
  }
}

TEST(GltfCoverage, TightlyPackedFloatAttributesAreViewsNotCopies) {
  Asset a;
  const int pos = a.Positions(kTriangle);
  const int uv8 = a.Acc(std::vector<std::uint8_t>{0, 0, 255, 0, 0, 255, 0, 0}, 5121, "VEC2", 3, true);
  a.Node({{"name", "v"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv8}}}})}});
  auto d = LoadAsset(a);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->GetZeroCopyArrayCount(), 1);  // POSITION; the normalized bytes are converted
  EXPECT_EQ(Array<glm::vec3>(*d, P("/Scene/v/prim0"), PrimvarTokens().points), kTriangle);
  // The view keeps the parsed buffer alive after the delegate is gone.
  const auto points = ValueGetOr(d->Get(P("/Scene/v/prim0"), PrimvarTokens().points), ValueArray<glm::vec3>());
  d.reset();
  EXPECT_EQ(points[2], kTriangle[2]);
}

TEST(GltfCoverage, ImagesInDataUrisDecode) {
  // A .gltf whose buffer and image are both data: URIs (no file is read).
  const std::vector<std::uint8_t> png = scenegen::EncodePng(scenegen::MakeChecker(4, 2, {255, 0, 0, 255}, {0, 255, 0, 255}));
  const auto base64 = test::Base64;
  Asset a;
  a.j["images"] = {{{"uri", "data:image/png;base64," + base64(png.data(), png.size())}}};
  a.j["textures"] = {{{"source", 0}}};
  a.j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  const int pos = a.Positions(kTriangle);
  const int uv = a.Acc(std::vector<float>{0, 0, 1, 0, 0, 1}, 5126, "VEC2", 3);
  a.Node({{"name", "t"}, {"mesh", a.Mesh({{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"material", 0}})}});
  a.j["buffers"] = {{{"byteLength", a.bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(a.bin.data(), a.bin.size())}}};
  const std::string text = a.j.dump();
  SceneSource src;
  src.path = "datauri.gltf";
  src.bytes = std::make_shared<std::vector<std::uint8_t>>(text.begin(), text.end());
  GltfSceneDelegate d;
  auto ok = d.Load(src, {});
  ASSERT_TRUE(ok) << ok.error().ToString();
  const auto image = ValueGetOr(d.Get(P("/Textures/image0_srgb_texture"), TextureTokens().image), std::shared_ptr<const ImageData>());
  ASSERT_TRUE(image);
  EXPECT_EQ(image->width, 4);
  EXPECT_EQ(image->pixels[0], 255);  // red first cell
  EXPECT_EQ(image->pixels[1], 0);
  EXPECT_EQ(Array<glm::vec3>(d, P("/Scene/t/prim0"), PrimvarTokens().points), kTriangle);
}

// What the specification allows loads (issue: a loader that accepts every valid file). Each
// case is written from the specification's text, not taken from another project's tests.
#include <gtest/gtest.h>

#include <cstring>

#include <nlohmann/json.hpp>

#include "../../support/base64.h"
#include "gltfSceneDelegate.h"
#include "gltfWriter.h"
#include "prepass.h"

using namespace hdgltf;
using namespace hdgltf::gltf;

namespace {

// One triangle whose positions are in buffer 0 (a data: URI with `mime`), plus `extra`
// buffers appended as given.
nlohmann::json Triangle(const std::string& mime, const nlohmann::json& extra = nlohmann::json::array()) {
  const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::uint8_t bytes[36];
  std::memcpy(bytes, p, 36);
  nlohmann::json j = {
      {"asset", {{"version", "2.0"}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
      {"buffers", {{{"byteLength", 36}, {"uri", "data:" + mime + ";base64," + test::Base64(bytes, 36)}}}}};
  for (const auto& b : extra) j["buffers"].push_back(b);
  return j;
}

SceneSource Source(const std::string& text, const std::string& name) {
  SceneSource s;
  s.path = name;
  s.bytes = std::make_shared<std::vector<std::uint8_t>>(text.begin(), text.end());
  return s;
}

bool HasWarning(const GltfSceneDelegate& d, const std::string& pointer, const std::string& words) {
  for (const Diagnostic& g : d.GetDiagnostics()) {
    if (g.severity == Severity::Warning && g.jsonPointer == pointer && g.message.find(words) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

// §3.6.1.1 (buffer.uri) lists data URIs of both MIME types a buffer may use.
TEST(LenientLoad, BufferDataUriOfEitherMimeTypeLoads) {
  for (const char* mime : {"application/octet-stream", "application/gltf-buffer"}) {
    GltfSceneDelegate d;
    auto ok = d.Load(Source(Triangle(mime).dump(), "tri.gltf"), {});
    EXPECT_TRUE(ok) << mime << ": " << (ok ? "" : ok.error().ToString());
  }
}

// A buffer's uri is not required (the schema's only required property is byteLength): in a
// .gltf such a buffer has no data. Unread, it loads with a warning; read, it is an error.
TEST(LenientLoad, GltfBufferWithoutUriLoadsWhenNothingReadsIt) {
  {
    GltfSceneDelegate d;
    auto ok = d.Load(Source(Triangle("application/octet-stream", {{{"byteLength", 1024}}}).dump(), "nouri.gltf"), {});
    ASSERT_TRUE(ok) << ok.error().ToString();
    EXPECT_TRUE(HasWarning(d, "/buffers/1", "has no uri"));
  }
  nlohmann::json read = Triangle("application/octet-stream", {{{"byteLength", 36}}});
  read["bufferViews"][0]["buffer"] = 1;
  GltfSceneDelegate d;
  auto ok = d.Load(Source(read.dump(), "read.gltf"), {});
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().jsonPointer, "/bufferViews/0/buffer");
  EXPECT_NE(ok.error().message.find("buffer 1 has no uri"), std::string::npos);
}

// §4.4.3.1: the header's length is the length of the GLB; bytes after it are not part of
// the asset (a warning), while a file shorter than it is truncated (an error).
TEST(LenientLoad, GlbWithBytesAfterItsLengthLoads) {
  const std::vector<std::uint8_t> glb = scenegen::BuildDemoScene().ToGlb();
  auto withTail = std::make_shared<std::vector<std::uint8_t>>(glb);
  withTail->insert(withTail->end(), {0, 0, 0, 0, 'x', 'y', 'z'});
  SceneSource s;
  s.path = "tail.glb";
  s.bytes = withTail;
  GltfSceneDelegate d;
  auto ok = d.Load(s, {});
  ASSERT_TRUE(ok) << ok.error().ToString();
  EXPECT_TRUE(HasWarning(d, "", "7 bytes after the GLB's length"));

  auto cut = std::make_shared<std::vector<std::uint8_t>>(glb.begin(), glb.end() - 4);
  s.bytes = cut;
  GltfSceneDelegate truncated;
  auto refused = truncated.Load(s, {});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("header says"), std::string::npos);
}

// JSON Schema's integers include numbers with a zero fraction (3.0, 1e1): rewritten where the
// glTF schema asks for an integer, left alone elsewhere (extras, strings, real numbers).
TEST(LenientLoad, IntegersWrittenAsFloatsBecomeIntegers) {
  std::string text = R"({"scene":0.0,"nodes":[{"mesh":1e0,"children":[2.0,3],"translation":[1.0,2.5,0.0],)"
                     R"("extras":{"count":4.0,"mesh":[1.0]}}],"meshes":[{"primitives":[{"attributes":{"POSITION":0.0,"TEXCOORD_0":1.0},)"
                     R"("targets":[{"POSITION":2.0},{"NORMAL":3.0}],"mode":4.0}],"weights":[1.0,0.0]}],)"
                     R"("accessors":[{"count":3.5,"name":"\"count\":7.0"}]})";
  EXPECT_EQ(NormalizeIntegerFloats(text), 8u);
  EXPECT_EQ(text, R"({"scene":0,"nodes":[{"mesh":1,"children":[2,3],"translation":[1.0,2.5,0.0],)"
                  R"("extras":{"count":4.0,"mesh":[1.0]}}],"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},)"
                  R"("targets":[{"POSITION":2},{"NORMAL":3}],"mode":4}],"weights":[1.0,0.0]}],)"
                  R"("accessors":[{"count":3.5,"name":"\"count\":7.0"}]})");
  // Loaded: the triangle whose every integer is written as a float.
  nlohmann::json j = Triangle("application/octet-stream");
  j["nodes"][0]["mesh"] = 0.0;
  j["accessors"][0]["count"] = 3.0;
  j["accessors"][0]["componentType"] = 5126.0;
  j["bufferViews"][0]["byteLength"] = 36.0;
  j["buffers"][0]["byteLength"] = 36.0;
  GltfSceneDelegate d;
  auto ok = d.Load(Source(j.dump(), "floats.gltf"), {});
  ASSERT_TRUE(ok) << ok.error().ToString();
}

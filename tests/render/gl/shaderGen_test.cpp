#include "shaderGen.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "hdgltf/schema/tokens.h"

using namespace hdgltf;
using namespace hdgltf::gl;

namespace {
PrimPath P(const char* s) { return PrimPath::Parse(s).value(); }

MaterialNetwork Surface() {
  MaterialNetwork net;
  net.nodes[P("/M/surface")].nodeTypeId = Token("gltf_pbr");
  net.terminals[Token("surface")] = {P("/M/surface"), Token("out")};
  return net;
}

// texcoord -> colorimage -> surface.base_color, and an image -> extract -> multiply -> metallic chain.
MaterialNetwork DeepNetwork() {
  MaterialNetwork net = Surface();
  auto& uv = net.nodes[P("/M/uv")];
  uv.nodeTypeId = Token("texcoord_vector2");
  uv.parameters[Token("index")] = 1;
  auto& tex = net.nodes[P("/M/tex")];
  tex.nodeTypeId = Token("gltf_colorimage");
  tex.parameters[Token("file")] = P("/Textures/a");
  tex.inputConnections[Token("texcoord")] = {{P("/M/uv"), Token("out")}};
  auto& mr = net.nodes[P("/M/mr")];
  mr.nodeTypeId = Token("gltf_image_vector3");
  mr.parameters[Token("file")] = P("/Textures/b");
  auto& ex = net.nodes[P("/M/ex")];
  ex.nodeTypeId = Token("extract_vector3");
  ex.parameters[Token("index")] = 2;
  ex.inputConnections[Token("in")] = {{P("/M/mr"), Token("out")}};
  auto& mul = net.nodes[P("/M/mul")];
  mul.nodeTypeId = Token("multiply_float");
  mul.inputConnections[Token("in1")] = {{P("/M/ex"), Token("out")}};
  auto& s = net.nodes[P("/M/surface")];
  s.inputConnections[Token("base_color")] = {{P("/M/tex"), Token("outcolor")}};
  s.inputConnections[Token("metallic")] = {{P("/M/mul"), Token("out")}};
  return net;
}

auto AllTextures = [](const PrimPath&) { return true; };
auto NoTextures = [](const PrimPath&) { return false; };

// Runs glslangValidator on a shader; returns "" when it compiles, else its output.
std::string Validate(const std::string& source, const char* stage) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  const std::string path = dir + "/hdgltf_shader_" + std::to_string(::getpid()) + "." + stage;
  std::ofstream(path) << source;
  const std::string log = path + ".log";
  const int rc = std::system(("glslangValidator " + path + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  return rc == 0 ? std::string() : text;
}
bool HaveValidator() { return std::system("command -v glslangValidator > /dev/null 2>&1") == 0; }
}  // namespace

TEST(ShaderGen, DefaultMaterialCompilesToValidGlsl) {
  auto net = CompileNetwork(Surface(), NodeRegistry::GetBuiltin(), AllTextures);
  ASSERT_TRUE(net.valid) << (net.errors.empty() ? "" : net.errors[0]);
  EXPECT_TRUE(net.textures.empty());
  EXPECT_EQ(net.texcoordSetsRead, 0u);
  const ShaderSources src = GenerateShaders(net, {});
  EXPECT_EQ(src.fragment.find("sampler2D"), std::string::npos);  // nothing unused is emitted
  EXPECT_EQ(src.vertex.find("a_st0"), std::string::npos);
  ASSERT_TRUE(HaveValidator()) << "glslangValidator (glslang-tools) is required: run testenv/setup.sh";
  EXPECT_EQ(Validate(src.vertex, "vert"), "");
  EXPECT_EQ(Validate(src.fragment, "frag"), "");
}

TEST(ShaderGen, DeepNetworkCompilesEveryLevel) {
  auto net = CompileNetwork(DeepNetwork(), NodeRegistry::GetBuiltin(), AllTextures);
  ASSERT_TRUE(net.valid) << (net.errors.empty() ? "" : net.errors[0]);
  EXPECT_EQ(net.textures.size(), 2u);
  EXPECT_EQ(net.texcoordSetsRead, 0b11u);  // set 1 via texcoord node, set 0 by the image's uvindex
  PrimFeatures prim;
  prim.hasNormals = true;
  prim.texcoordSets = 0b11;
  const ShaderSources src = GenerateShaders(net, prim);
  EXPECT_NE(src.fragment.find("[2]"), std::string::npos);  // extract index 2
  ASSERT_TRUE(HaveValidator());
  EXPECT_EQ(Validate(src.vertex, "vert"), "");
  EXPECT_EQ(Validate(src.fragment, "frag"), "");
}

TEST(ShaderGen, ValueEditsKeepTheStructureButConnectionsChangeIt) {
  const auto& reg = NodeRegistry::GetBuiltin();
  MaterialNetwork a = DeepNetwork();
  const auto base = CompileNetwork(a, reg, AllTextures);
  a.nodes[P("/M/mul")].parameters[Token("in2")] = 0.25f;
  a.nodes[P("/M/surface")].parameters[Token("roughness")] = 0.3f;
  const auto edited = CompileNetwork(a, reg, AllTextures);
  EXPECT_EQ(base.structureHash, edited.structureHash);
  a.nodes[P("/M/surface")].inputConnections.erase(Token("metallic"));
  EXPECT_NE(CompileNetwork(a, reg, AllTextures).structureHash, base.structureHash);
  MaterialNetwork masked = DeepNetwork();
  masked.nodes[P("/M/surface")].parameters[Token("alpha_mode")] = 1;
  const auto m = CompileNetwork(masked, reg, AllTextures);
  EXPECT_NE(m.structureHash, base.structureHash);
  EXPECT_NE(GenerateShaders(m, {}).fragment.find("discard"), std::string::npos);
}

TEST(ShaderGen, MissingTexturesFallBackToTheNodeDefault) {
  auto net = CompileNetwork(DeepNetwork(), NodeRegistry::GetBuiltin(), NoTextures);
  ASSERT_TRUE(net.valid);
  EXPECT_TRUE(net.textures.empty());
  EXPECT_EQ(GenerateShaders(net, {}).fragment.find("texture("), std::string::npos);
}

TEST(ShaderGen, InvalidNetworksReportWhy) {
  MaterialNetwork bad = Surface();
  bad.nodes[P("/M/surface")].nodeTypeId = Token("UsdPreviewSurface");
  bad.terminals[Token("surface")].upstreamOutputName = Token("surface");
  auto net = CompileNetwork(bad, NodeRegistry::GetBuiltin(), AllTextures);
  EXPECT_FALSE(net.valid);
  ASSERT_FALSE(net.errors.empty());
  EXPECT_NE(net.errors[0].find("UsdPreviewSurface"), std::string::npos);
  MaterialNetwork dangling = Surface();
  dangling.nodes[P("/M/surface")].inputConnections[Token("alpha")] = {{P("/M/gone"), Token("out")}};
  EXPECT_FALSE(CompileNetwork(dangling, NodeRegistry::GetBuiltin(), AllTextures).valid);
}

TEST(ShaderGen, PrimitiveFeaturesChangeTheKeyBits) {
  PrimFeatures a, b;
  b.hasColor0 = true;
  EXPECT_NE(a.Bits(), b.Bits());
  b = a;
  b.doubleSided = true;
  EXPECT_NE(a.Bits(), b.Bits());
  auto net = CompileNetwork(Surface(), NodeRegistry::GetBuiltin(), AllTextures);
  PrimFeatures ds;
  ds.doubleSided = true;
  EXPECT_NE(GenerateShaders(net, ds).fragment.find("gl_FrontFacing"), std::string::npos);
  EXPECT_EQ(GenerateShaders(net, a).fragment.find("gl_FrontFacing"), std::string::npos);
}

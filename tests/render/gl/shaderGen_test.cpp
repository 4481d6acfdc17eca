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
  // Nothing unused is emitted: no material sampler (t<k>; the environment's are shared).
  EXPECT_EQ(src.fragment.find("uniform sampler2D t"), std::string::npos);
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
  EXPECT_EQ(GenerateShaders(net, {}).fragment.find("texture(t"), std::string::npos);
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

// --- Every feature key a realistic set of glTF materials produces validates with glslang ---

#include <set>

#include <nlohmann/json.hpp>

#include "gltfSceneDelegate.h"
#include "gltfWriter.h"

namespace {

// One quad per material, loaded through the glTF delegate: the networks the translator makes.
std::vector<MaterialNetwork> TranslatedNetworks() {
  using nlohmann::json;
  scenegen::GltfWriter w;
  scenegen::Rgba8Image px;
  px.width = px.height = 2;
  px.pixels.assign(16, 200);
  const int tex = w.AddTexture(w.AddImage(px, "px"));
  const json t = {{"index", tex}};
  const json xf = {{"index", tex}, {"texCoord", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.1, 0.2}}, {"rotation", 0.3}, {"texCoord", 1}}}}}};
  const std::vector<json> materials = {
      json::object(),
      {{"pbrMetallicRoughness", {{"baseColorTexture", t}}}},
      {{"pbrMetallicRoughness", {{"baseColorTexture", xf}, {"metallicRoughnessTexture", t}}}, {"normalTexture", t}},
      {{"normalTexture", t}, {"occlusionTexture", t}, {"emissiveTexture", t}, {"alphaMode", "MASK"}},
      {{"alphaMode", "BLEND"}, {"doubleSided", true}},
      {{"extensions", {{"KHR_materials_unlit", json::object()}}}},
      {{"extensions", {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}, {"clearcoatTexture", t}, {"clearcoatRoughnessTexture", t}, {"clearcoatNormalTexture", t}}}}}},
      {{"extensions", {{"KHR_materials_specular", {{"specularTexture", t}, {"specularColorTexture", t}}}, {"KHR_materials_ior", {{"ior", 1.33}}}}}},
      {{"emissiveFactor", {1, 1, 1}}, {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}}}}},
      {{"extensions", {{"KHR_materials_sheen", {{"sheenColorFactor", {1.0, 0.5, 0.2}}, {"sheenColorTexture", t}, {"sheenRoughnessTexture", t}}}}}},
      {{"extensions", {{"KHR_materials_sheen", {{"sheenColorFactor", {1.0, 1.0, 1.0}}}}, {"KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}}}}}},
      // KHR_materials_pbrSpecularGlossiness: factors only, and both textures (the math nodes).
      {{"extensions", {{"KHR_materials_pbrSpecularGlossiness", {{"specularFactor", {0.5, 0.3, 0.1}}, {"glossinessFactor", 0.4}}}}}},
      {{"extensions", {{"KHR_materials_pbrSpecularGlossiness", {{"diffuseTexture", t}, {"specularGlossinessTexture", xf}}}}}},
      // KHR_materials_iridescence: factors over a metal, and both textures (the thickness range
      // node) under a sheen.
      {{"pbrMetallicRoughness", {{"metallicFactor", 1.0}}}, {"extensions", {{"KHR_materials_iridescence", {{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.8}}}}}},
      {{"extensions", {{"KHR_materials_iridescence", {{"iridescenceFactor", 0.7}, {"iridescenceTexture", t}, {"iridescenceThicknessTexture", xf}}},
                       {"KHR_materials_sheen", {{"sheenColorFactor", {1.0, 1.0, 1.0}}}}}}},
      // A film of strength 0 is none.
      {{"extensions", {{"KHR_materials_iridescence", {{"iridescenceFactor", 0.0}}}}}},
      // KHR_materials_anisotropy: factors, and the texture (the direction's math nodes) beside a
      // normal map (one tangent frame for both).
      {{"extensions", {{"KHR_materials_anisotropy", {{"anisotropyStrength", 0.6}, {"anisotropyRotation", 0.4}}}}}},
      {{"normalTexture", t}, {"extensions", {{"KHR_materials_anisotropy", {{"anisotropyStrength", 1.0}, {"anisotropyTexture", xf}}}}}},
      // KHR_materials_transmission thin-walled with its texture and a clearcoat; a volume with
      // its thickness texture, attenuation and dispersion beside a sheen.
      {{"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}, {"transmissionTexture", xf}}},
                       {"KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}}}}}},
      {{"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 0.8}}},
                       {"KHR_materials_volume", {{"thicknessFactor", 0.5}, {"thicknessTexture", t}, {"attenuationColor", {0.9, 0.5, 0.3}},
                                                 {"attenuationDistance", 0.3}}},
                       {"KHR_materials_dispersion", {{"dispersion", 1.0}}},
                       {"KHR_materials_sheen", {{"sheenColorFactor", {0.5, 0.5, 0.5}}}}}}},
  };
  const int geo = w.AddGeometry(scenegen::MakePlane(1.0f, 1.0f));
  for (const json& m : materials) w.AddRootNode({{"mesh", w.AddMesh(geo, w.AddMaterial(m))}});
  SceneSource src;
  src.path = "materials.glb";
  src.bytes = std::make_shared<std::vector<std::uint8_t>>(w.ToGlb());
  gltf::GltfSceneDelegate scene;
  EXPECT_TRUE(scene.Load(src, {}));
  std::vector<MaterialNetwork> nets;
  for (std::size_t i = 0; i < materials.size(); ++i) {
    nets.push_back(scene.GetMaterialResource(scene.GetMaterialId(PrimPath::Parse("/Scene/node" + std::to_string(i) + "/prim0").value())));
  }
  return nets;
}

}  // namespace

TEST(ShaderGen, EveryFeatureKeyValidatesWithGlslang) {
  if (!HaveValidator()) GTEST_SKIP() << "glslangValidator not installed (testenv/setup.sh installs glslang-tools)";
  const std::vector<MaterialNetwork> nets = TranslatedNetworks();
  ASSERT_EQ(nets.size(), 20u);
  std::set<std::pair<std::uint64_t, std::uint32_t>> keys;
  const std::string dir = (std::filesystem::temp_directory_path() / ("hdgltf_glsl_" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  std::vector<std::string> descriptions;
  for (const MaterialNetwork& net : nets) {
    const CompiledNetwork c = CompileNetwork(net, NodeRegistry::GetBuiltin(), AllTextures);
    ASSERT_TRUE(c.valid) << (c.errors.empty() ? "" : c.errors[0]);
    // The sheen layer (materials 9, 10, 14 and 19) and the thin film (13 and 14) compile in only
    // where a material has one, also per MSAA sample and in the reference mode.
    const bool sheen = &net == &nets[9] || &net == &nets[10] || &net == &nets[14] || &net == &nets[19];
    const bool film = &net == &nets[13] || &net == &nets[14];
    EXPECT_EQ(c.usesSheen, sheen);
    EXPECT_EQ(GenerateShaders(c, {}).fragment.find("#define HD_SHEEN") != std::string::npos, sheen);
    EXPECT_EQ(c.usesIridescence, film);
    EXPECT_EQ(GenerateShaders(c, {}).fragment.find("#define HD_IRIDESCENCE") != std::string::npos, film);
    // The anisotropic lobe (materials 16 and 17) likewise.
    const bool aniso = &net == &nets[16] || &net == &nets[17];
    EXPECT_EQ(c.usesAnisotropy, aniso);
    EXPECT_EQ(GenerateShaders(c, {}).fragment.find("#define HD_ANISOTROPY") != std::string::npos, aniso);
    // Transmission (materials 18 and 19; the second with a volume, dispersion and a sheen).
    const bool transmission = &net == &nets[18] || &net == &nets[19];
    EXPECT_EQ(c.usesTransmission, transmission);
    EXPECT_EQ(GenerateShaders(c, {}).fragment.find("#define HD_TRANSMISSION") != std::string::npos, transmission);
    EXPECT_EQ(GenerateShaders(c, {}).vertex.find("v_modelScale") != std::string::npos, transmission);
    // Only the volume's draws are traced in the reference mode (glVolumeTrace.cpp).
    EXPECT_EQ(c.usesVolume, &net == &nets[19]);
    if (sheen || film || aniso || transmission) {
      for (int variant = 0; variant < 2; ++variant) {
        PrimFeatures f;
        f.hasNormals = true;
        (variant == 0 ? f.perSample : f.reference) = true;
        const std::string stem = dir + "/layer" + std::to_string(&net - nets.data()) + "_" + std::to_string(variant);
        std::ofstream(stem + ".frag") << GenerateShaders(c, f).fragment;
        files.push_back(stem + ".frag");
      }
    }
    for (int kind = 0; kind < 3; ++kind) {
      for (int bits = 0; bits < 32; ++bits) {
        PrimFeatures f;
        f.kind = PrimitiveKind(kind);
        f.hasNormals = bits & 1;
        f.hasTangents = bits & 2;
        f.hasColor0 = bits & 4;
        f.doubleSided = bits & 8;
        f.texcoordSets = (bits & 16) ? 3u : 1u;
        const ProgramKey key = MakeProgramKey(c, f);
        if (!keys.insert({key.structureHash, key.primBits}).second) continue;
        const ShaderSources src = GenerateShaders(c, f);
        const std::string stem = dir + "/k" + std::to_string(keys.size());
        std::ofstream(stem + ".vert") << src.vertex;
        std::ofstream(stem + ".frag") << src.fragment;
        files.push_back(stem + ".vert");
        files.push_back(stem + ".frag");
        descriptions.push_back(DescribeProgramKey(c, f));
      }
    }
  }
  // Effective features collapse what a program does not use: far fewer keys than combinations.
  EXPECT_LT(keys.size(), nets.size() * 96);
  EXPECT_GT(keys.size(), 30u);
  std::string cmd = "glslangValidator";
  for (const auto& f : files) cmd += " " + f;
  const std::string log = dir + "/log.txt";
  const int rc = std::system((cmd + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(rc, 0) << text.substr(0, 4000);
  std::printf("validated %zu feature keys (%zu shaders), e.g. '%s'\n", keys.size(), files.size(), descriptions.back().c_str());
  std::filesystem::remove_all(dir);
}

TEST(ShaderGen, TangentsAndUvSetsOnlyWhereTheNetworkUsesThem) {
  PrimFeatures all;
  all.hasNormals = all.hasTangents = all.hasColor0 = true;
  all.texcoordSets = 0xF;
  const auto plain = CompileNetwork(Surface(), NodeRegistry::GetBuiltin(), AllTextures);
  const PrimFeatures e = EffectiveFeatures(plain, all);
  EXPECT_FALSE(e.hasTangents);
  EXPECT_EQ(e.texcoordSets, 0u);
  EXPECT_TRUE(e.hasColor0);  // gltf_pbr always multiplies COLOR_0
  const std::string vs = GenerateShaders(plain, all).vertex;
  EXPECT_EQ(vs.find("a_tangent"), std::string::npos);
  EXPECT_EQ(vs.find("a_st"), std::string::npos);
  MaterialNetwork mapped = Surface();
  mapped.nodes[P("/M/n")].nodeTypeId = Token("gltf_normalmap");
  mapped.nodes[P("/M/n")].parameters[Token("file")] = P("/Textures/n");
  mapped.nodes[P("/M/n")].parameters[Token("uvindex")] = 2;
  mapped.nodes[P("/M/surface")].inputConnections[Token("normal")] = {{P("/M/n"), Token("out")}};
  const auto nm = CompileNetwork(mapped, NodeRegistry::GetBuiltin(), AllTextures);
  ASSERT_TRUE(nm.valid);
  EXPECT_TRUE(EffectiveFeatures(nm, all).hasTangents);
  EXPECT_EQ(EffectiveFeatures(nm, all).texcoordSets, 4u);
  PrimFeatures noNormals = all;
  noNormals.hasNormals = false;  // glTF: TANGENT is ignored without NORMAL
  EXPECT_FALSE(EffectiveFeatures(nm, noNormals).hasTangents);
  EXPECT_NE(GenerateShaders(nm, all).vertex.find("a_tangent"), std::string::npos);
  EXPECT_NE(GenerateShaders(nm, noNormals).fragment.find("dFdx(uv)"), std::string::npos);
}

TEST(ShaderGen, RegisteredSurfaceModelCompiles) {
  NodeRegistry reg = NodeRegistry::GetBuiltin();
  NodeDefinition def;
  def.id = Token("test_flat_surface");
  def.context = Token("surface");
  def.inputs.push_back({Token("tint"), NodeValueType::Color3, glm::vec3(1.0f, 0.0f, 0.5f), {}, {}, {}, {}, ""});
  def.inputs.push_back({Token("label"), NodeValueType::String, std::string("x"), {}, {}, {}, {}, ""});
  def.outputs.push_back({Token("out"), NodeValueType::SurfaceShader});
  ASSERT_TRUE(reg.Register(def));
  MaterialNetwork net;
  net.nodes[P("/M/s")].nodeTypeId = def.id;
  net.terminals[Token("surface")] = {P("/M/s"), Token("out")};
  EXPECT_FALSE(CompileNetwork(net, reg, AllTextures).valid);  // not executable until registered
  RegisterSurfaceModel({def.id, "testFlat", "void testFlat(inout SurfaceInputs s, vec3 tint) { s.customColor = true; s.color = tint; }", {}, {}});
  const auto c = CompileNetwork(net, reg, AllTextures);
  ASSERT_TRUE(c.valid) << (c.errors.empty() ? "" : c.errors[0]);
  const ShaderSources src = GenerateShaders(c, PrimFeatures{});
  EXPECT_NE(src.fragment.find("testFlat(s, u0_tint)"), std::string::npos);
  if (HaveValidator()) {
    EXPECT_EQ(Validate(src.fragment, "frag"), "");
  }
}

#include "hdgltf/schema/nodeRegistry.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "hdgltf/schema/tokens.h"

using namespace hdgltf;

namespace {
PrimPath P(const char* s) { return PrimPath::Parse(s).value(); }

// /M/surface (gltf_pbr) <- /M/tex (gltf_colorimage)
MaterialNetwork TexturedNetwork() {
  MaterialNetwork net;
  auto& s = net.nodes[P("/M/surface")];
  s.nodeTypeId = Token("gltf_pbr");
  s.parameters[Token("metallic")] = 0.5f;
  auto& t = net.nodes[P("/M/tex")];
  t.nodeTypeId = Token("gltf_colorimage");
  t.parameters[Token("file")] = P("/Textures/a");
  s.inputConnections[Token("base_color")] = {{P("/M/tex"), Token("outcolor")}};
  net.terminals[Token("surface")] = {P("/M/surface"), Token("out")};
  return net;
}

bool HasError(const std::vector<Error>& errs, ErrorCode code, const std::string& fragment) {
  for (const auto& e : errs) {
    if (e.code == code && e.message.find(fragment) != std::string::npos) return true;
  }
  return false;
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(NodeRegistry, BuiltinDefinitionsLoadWithMaterialXDefaults) {
  const NodeRegistry& reg = NodeRegistry::GetBuiltin();
  const NodeDefinition* pbr = reg.Find(Token("gltf_pbr"));
  ASSERT_NE(pbr, nullptr);
  const NodeInputDef* metallic = pbr->FindInput(Token("metallic"));
  ASSERT_NE(metallic, nullptr);
  EXPECT_EQ(ValueGetOr(metallic->defaultValue, 0.0f), 1.0f);  // glTF default material
  EXPECT_EQ(ValueGetOr(pbr->FindInput(Token("roughness"))->defaultValue, 0.0f), 1.0f);
  EXPECT_EQ(ValueGetOr(pbr->FindInput(Token("base_color"))->defaultValue, glm::vec3(0)), glm::vec3(1));
  for (const char* id : {"gltf_colorimage", "gltf_image_float", "gltf_normalmap", "texcoord_vector2", "geomcolor_color4",
                         "UsdPreviewSurface", "UsdUVTexture", "UsdPrimvarReader_float2", "UsdTransform2d"}) {
    EXPECT_NE(reg.Find(Token(id)), nullptr) << id;
  }
  EXPECT_EQ(ValueGetOr(reg.Find(Token("UsdPreviewSurface"))->FindInput(Token("roughness"))->defaultValue, 0.0f), 0.5f);
}

TEST(NodeRegistry, GeneratedTokenTablesMatchTheDefinitions) {
  EXPECT_EQ(NodeTypeTokens().gltf_pbr, Token("gltf_pbr"));
  EXPECT_EQ(NodeInputTokens().base_color, Token("base_color"));
  EXPECT_EQ(NodeInputTokens().default_, Token("default"));  // keyword names get a '_'
  EXPECT_EQ(NodeTypeTokens().allTokens.size(), NodeRegistry::GetBuiltin().GetNodeTypeIds().size());
}

TEST(NodeRegistry, ValidNetworkHasNoErrors) {
  EXPECT_TRUE(NodeRegistry::GetBuiltin().Validate(TexturedNetwork()).empty());
}

TEST(NodeRegistry, UnknownNodeTypeIsNamed) {
  MaterialNetwork net = TexturedNetwork();
  net.nodes[P("/M/tex")].nodeTypeId = Token("no_such_node");
  auto errs = NodeRegistry::GetBuiltin().Validate(net);
  EXPECT_TRUE(HasError(errs, ErrorCode::UnknownNodeType, "/M/tex")) << errs.size();
}

TEST(NodeRegistry, UnknownInputIsNamed) {
  MaterialNetwork net = TexturedNetwork();
  net.nodes[P("/M/surface")].parameters[Token("shininess")] = 1.0f;
  auto errs = NodeRegistry::GetBuiltin().Validate(net);
  EXPECT_TRUE(HasError(errs, ErrorCode::UnknownInput, "input 'shininess'"));
}

TEST(NodeRegistry, TypeMismatchOfValueIsNamed) {
  MaterialNetwork net = TexturedNetwork();
  net.nodes[P("/M/surface")].parameters[Token("metallic")] = glm::vec3(1);
  EXPECT_TRUE(HasError(NodeRegistry::GetBuiltin().Validate(net), ErrorCode::TypeMismatch, "input 'metallic'"));
}

TEST(NodeRegistry, TypeMismatchOfConnectionIsNamed) {
  MaterialNetwork net = TexturedNetwork();
  net.nodes[P("/M/surface")].inputConnections[Token("metallic")] = {{P("/M/tex"), Token("outcolor")}};
  EXPECT_TRUE(HasError(NodeRegistry::GetBuiltin().Validate(net), ErrorCode::TypeMismatch, "input 'metallic'"));
}

TEST(NodeRegistry, DanglingConnectionsAreNamed) {
  MaterialNetwork net = TexturedNetwork();
  net.nodes[P("/M/surface")].inputConnections[Token("emissive")] = {{P("/M/missing"), Token("out")}};
  EXPECT_TRUE(HasError(NodeRegistry::GetBuiltin().Validate(net), ErrorCode::DanglingConnection, "/M/missing"));
  net = TexturedNetwork();
  net.nodes[P("/M/surface")].inputConnections[Token("base_color")] = {{P("/M/tex"), Token("nope")}};
  EXPECT_TRUE(HasError(NodeRegistry::GetBuiltin().Validate(net), ErrorCode::DanglingConnection, "'nope'"));
}

TEST(NodeRegistry, CycleIsDetected) {
  MaterialNetwork net;
  auto& a = net.nodes[P("/M/a")];
  a.nodeTypeId = Token("multiply_float");
  auto& b = net.nodes[P("/M/b")];
  b.nodeTypeId = Token("multiply_float");
  a.inputConnections[Token("in1")] = {{P("/M/b"), Token("out")}};
  b.inputConnections[Token("in1")] = {{P("/M/a"), Token("out")}};
  auto errs = NodeRegistry::GetBuiltin().Validate(net, {});
  EXPECT_TRUE(HasError(errs, ErrorCode::Cycle, "cycle"));
}

TEST(NodeRegistry, MissingTerminalIsReported) {
  MaterialNetwork net = TexturedNetwork();
  net.terminals.clear();
  EXPECT_TRUE(HasError(NodeRegistry::GetBuiltin().Validate(net), ErrorCode::MissingTerminal, "'surface'"));
}

TEST(NodeRegistry, DisallowedEnumValueIsReported) {
  MaterialNetwork net = TexturedNetwork();
  net.nodes[P("/M/tex")].parameters[Token("uaddressmode")] = std::string("wrap_around");
  EXPECT_TRUE(HasError(NodeRegistry::GetBuiltin().Validate(net), ErrorCode::InvalidValue, "uaddressmode"));
}

TEST(NodeRegistry, MalformedDefinitionFilesGiveFileAndPointer) {
  NodeRegistry reg;
  auto bad = reg.LoadFile(WriteTemp("hdgltf_bad_nodes.json", R"({"nodes":[{"id":"x","outputs":[{"name":"out","type":"colour9"}]}]})"));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().jsonPointer, "/nodes/0/outputs/0/type");
  EXPECT_NE(bad.error().file.find("hdgltf_bad_nodes.json"), std::string::npos);
  auto notJson = reg.LoadFile(WriteTemp("hdgltf_not_json.json", "{nodes: ["));
  ASSERT_FALSE(notJson);
  EXPECT_EQ(notJson.error().code, ErrorCode::InvalidJson);
  auto badDefault = reg.LoadFile(WriteTemp("hdgltf_bad_default.json",
      R"({"nodes":[{"id":"y","inputs":[{"name":"a","type":"color3","default":[1,2]}],"outputs":[{"name":"out","type":"float"}]}]})"));
  ASSERT_FALSE(badDefault);
  EXPECT_EQ(badDefault.error().jsonPointer, "/nodes/0/inputs/0/default");
  EXPECT_FALSE(reg.LoadFile("/nonexistent/defs.json"));
}

TEST(NodeRegistry, DuplicateDefinitionIsRejected) {
  NodeRegistry reg;
  NodeDefinition d;
  d.id = Token("dup_node");
  d.outputs.push_back({Token("out"), NodeValueType::Float});
  EXPECT_TRUE(reg.Register(d));
  EXPECT_FALSE(reg.Register(d));
}

// The validation pass: one generated case per rule, each asserting the official code and the
// JSON pointer. Cases are written from the glTF 2.0 specification's text and schema.
#include "validator.h"

#include <gtest/gtest.h>

#include <cstring>
#include <functional>

using namespace hdgltf;
using namespace hdgltf::gltf;
using nlohmann::json;

namespace {

// A valid asset: a triangle (positions, normals, one UV set, indices) with a textured
// material, a camera, a skin-free animation of its node, in one buffer given separately.
json Base() {
  return json::parse(R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "children": [1]}, {"camera": 0, "translation": [0, 0, 3]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.5}}],
    "textures": [{"source": 0, "sampler": 0}],
    "samplers": [{"magFilter": 9729, "wrapS": 10497}],
    "images": [{"uri": "tex.png"}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100}}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
      {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC2"},
      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
      {"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
      {"bufferView": 2, "byteOffset": 8, "componentType": 5126, "count": 2, "type": "VEC4"}
    ],
    "bufferViews": [
      {"buffer": 0, "byteLength": 36, "target": 34962},
      {"buffer": 0, "byteOffset": 60, "byteLength": 6, "target": 34963},
      {"buffer": 0, "byteOffset": 68, "byteLength": 40},
      {"buffer": 0, "byteOffset": 36, "byteLength": 24, "target": 34962}
    ],
    "buffers": [{"byteLength": 108, "uri": "data.bin"}],
    "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}],
                    "samplers": [{"input": 3, "output": 4}]}]
  })");
}

// The bytes of Base()'s buffer: positions, UVs, indices, animation times and rotations.
std::vector<unsigned char> BaseData() {
  std::vector<unsigned char> b(108, 0);
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, uv[6] = {0, 0, 1, 0, 0, 1};
  const std::uint16_t idx[3] = {0, 1, 2};
  const float times[2] = {0, 1}, rot[8] = {0, 0, 0, 1, 0, 0.70710678f, 0, 0.70710678f};
  std::memcpy(b.data(), pos, 36);
  std::memcpy(b.data() + 36, uv, 24);
  std::memcpy(b.data() + 60, idx, 6);
  std::memcpy(b.data() + 68, times, 8);
  std::memcpy(b.data() + 76, rot, 32);
  return b;
}

std::vector<Diagnostic> Check(const json& j, const std::vector<unsigned char>* data = nullptr) {
  auto out = ValidateDocument(j, "t.gltf");
  if (data) ValidateData(j, {data}, "t.gltf", out);
  return out;
}

std::string Dump(const std::vector<Diagnostic>& ds) {
  std::string s;
  for (const auto& d : ds) s += "\n  " + d.code + " " + d.jsonPointer + ": " + d.message;
  return s;
}

struct Case {
  const char* code;
  const char* pointer;
  std::function<void(json&)> edit;
};

}  // namespace

TEST(Validator, TheBaseAssetIsValid) {
  const auto data = BaseData();
  const auto out = Check(Base(), &data);
  for (const auto& d : out) EXPECT_NE(d.severity, Severity::Error) << Dump(out);
}

TEST(Validator, EachDocumentRuleReportsItsCodeAndPointer) {
  const std::vector<Case> cases = {
      {"UNDEFINED_PROPERTY", "", [](json& j) { j.erase("asset"); }},
      {"UNDEFINED_PROPERTY", "/asset", [](json& j) { j["asset"].erase("version"); }},
      {"PATTERN_MISMATCH", "/asset/version", [](json& j) { j["asset"]["version"] = "2"; }},
      {"UNKNOWN_ASSET_MAJOR_VERSION", "/asset/version", [](json& j) { j["asset"]["version"] = "3.0"; }},
      {"ASSET_MIN_VERSION_GREATER_THAN_VERSION", "/asset/minVersion", [](json& j) { j["asset"]["minVersion"] = "2.1"; }},
      {"EMPTY_ENTITY", "/skins", [](json& j) { j["skins"] = json::array(); }},
      {"TYPE_MISMATCH", "/nodes", [](json& j) { j["nodes"] = 7; }},
      {"ARRAY_TYPE_MISMATCH", "/textures/0", [](json& j) { j["textures"][0] = 3; }},
      {"UNRESOLVED_REFERENCE", "/nodes/0/mesh", [](json& j) { j["nodes"][0]["mesh"] = 4; }},
      {"UNRESOLVED_REFERENCE", "/scene", [](json& j) { j["scene"] = 1; }},
      {"UNEXPECTED_EXTENSION_OBJECT", "/nodes/0/extensions/KHR_materials_unlit", [](json& j) {
         j["extensionsUsed"] = {"KHR_materials_unlit"};
         j["nodes"][0]["extensions"]["KHR_materials_unlit"] = json::object();
       }},
      {"UNEXPECTED_EXTENSION_OBJECT", "/materials/0/extensions/KHR_texture_transform", [](json& j) {
         j["extensionsUsed"] = {"KHR_texture_transform"};
         j["materials"][0]["extensions"]["KHR_texture_transform"] = {{"scale", {2, 2}}};
       }},
      {"MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT", "/meshes/0/primitives/0/attributes/TEXCOORD_0",
       [](json& j) { j["accessors"][1]["componentType"] = 5122; }},
      {"MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_UNSIGNED_INT", "/meshes/0/primitives/0/attributes/TEXCOORD_0",
       [](json& j) { j["accessors"][1]["componentType"] = 5125; }},
      {"MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE", "/bufferViews/0", [](json& j) {
         j["accessors"][1] = {{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC2"}};
       }},
      {"MESH_PRIMITIVE_ACCESSOR_UNALIGNED", "/meshes/0/primitives/0/attributes/TEXCOORD_0", [](json& j) {
         j["accessors"][1] = {{"bufferView", 3}, {"byteOffset", 2}, {"componentType", 5123}, {"normalized", true}, {"count", 3}, {"type", "VEC2"}};
       }},
      {"ACCESSOR_TOTAL_OFFSET_ALIGNMENT", "/accessors/2", [](json& j) { j["bufferViews"][1]["byteOffset"] = 61; }},
      {"MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE", "/meshes/0/primitives/0/indices", [](json& j) { j["bufferViews"][1]["byteStride"] = 4; }},
      {"BUFFER_VIEW_TARGET_OVERRIDE", "/meshes/0/primitives/0/indices", [](json& j) { j["bufferViews"][1]["target"] = 34962; }},
      {"BUFFER_VIEW_TARGET_OVERRIDE", "/animations/0/samplers/0/input", [](json& j) {
         j["accessors"][3]["bufferView"] = 1;  // the indices' view
       }},
      {"BUFFER_VIEW_TARGET_MISSING", "/bufferViews/1", [](json& j) { j["bufferViews"][1].erase("target"); }},
      {"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE", "/animations/0/samplers/0/input", [](json& j) { j["bufferViews"][2]["byteStride"] = 16; }},
      {"ANIMATION_SAMPLER_INPUT_ACCESSOR_TOO_FEW_ELEMENTS", "/animations/0/samplers/0/input", [](json& j) {
         j["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE";
         j["accessors"][3]["count"] = 1;
       }},
      {"MESH_PRIMITIVE_INCOMPATIBLE_MODE", "/meshes/0/primitives/0", [](json& j) { j["meshes"][0]["primitives"][0]["mode"] = 1; }},
      {"MESH_PRIMITIVE_MORPH_TARGET_INVALID_ATTRIBUTE_COUNT", "/meshes/0/primitives/0/targets/0/TEXCOORD_0", [](json& j) {
         j["meshes"][0]["primitives"][0]["targets"] = {{{"TEXCOORD_0", 3}}};
       }},
      {"SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE", "/skins/0/inverseBindMatrices", [](json& j) {
         j["accessors"].push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", 1}, {"type", "MAT4"}});
         j["bufferViews"][2]["byteStride"] = 64;
         j["skins"] = {{{"joints", {1}}, {"inverseBindMatrices", 5}}};
       }},
      {"TEXTURE_INVALID_IMAGE_MIME_TYPE", "/textures/0/source", [](json& j) { j["images"][0] = {{"uri", "a.webp"}, {"mimeType", "image/webp"}}; }},
      {"NODE_MATRIX_NON_TRS", "/nodes/1/matrix", [](json& j) {
         j["nodes"][1].erase("translation");
         j["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 3, 1};
       }},
      {"MESH_PRIMITIVE_NO_TANGENT_SPACE", "/meshes/0/primitives/0/material",
       [](json& j) { j["materials"][0]["extensions"]["KHR_materials_anisotropy"] = {{"anisotropyStrength", 0.5}}; }},
      {"MESH_PRIMITIVE_GENERATED_TANGENT_SPACE", "/meshes/0/primitives/0/material",
       [](json& j) { j["materials"][0]["normalTexture"] = {{"index", 0}}; }},
      {"UNRESOLVED_REFERENCE", "/textures/0/source", [](json& j) { j["textures"][0]["source"] = 2; }},
      {"UNRESOLVED_REFERENCE", "/materials/0/pbrMetallicRoughness/baseColorTexture/index",
       [](json& j) { j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] = 5; }},
      {"UNRESOLVED_REFERENCE", "/animations/0/channels/0/sampler", [](json& j) { j["animations"][0]["channels"][0]["sampler"] = 1; }},
      {"INVALID_INDEX", "/accessors/0/bufferView", [](json& j) { j["accessors"][0]["bufferView"] = -1; }},
      {"UNDEFINED_PROPERTY", "/accessors/0", [](json& j) { j["accessors"][0].erase("componentType"); }},
      {"VALUE_NOT_IN_LIST", "/accessors/0/componentType", [](json& j) { j["accessors"][0]["componentType"] = 5124; }},
      {"VALUE_NOT_IN_LIST", "/accessors/0/type", [](json& j) { j["accessors"][0]["type"] = "VEC5"; }},
      {"VALUE_NOT_IN_RANGE", "/accessors/0/count", [](json& j) { j["accessors"][0]["count"] = 0; }},
      {"ACCESSOR_NORMALIZED_INVALID", "/accessors/0/normalized", [](json& j) { j["accessors"][0]["normalized"] = true; }},
      {"ARRAY_LENGTH_NOT_IN_LIST", "/accessors/0/min", [](json& j) { j["accessors"][0]["min"] = {0, 0}; }},
      {"ACCESSOR_OFFSET_ALIGNMENT", "/accessors/1/byteOffset", [](json& j) { j["accessors"][1]["byteOffset"] = 38; }},
      {"ACCESSOR_TOO_LONG", "/accessors/0", [](json& j) { j["accessors"][0]["count"] = 6; }},
      {"ACCESSOR_SMALL_BYTESTRIDE", "/accessors/0", [](json& j) { j["bufferViews"][0]["byteStride"] = 8; }},
      {"UNSATISFIED_DEPENDENCY", "/accessors/0/byteOffset", [](json& j) { j["accessors"][0].erase("bufferView"); j["accessors"][0]["byteOffset"] = 0; }},
      {"ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE", "/accessors/0/sparse/count", [](json& j) {
         j["accessors"][0]["sparse"] = {{"count", 4}, {"indices", {{"bufferView", 1}, {"componentType", 5123}}}, {"values", {{"bufferView", 0}}}};
       }},
      {"UNDEFINED_PROPERTY", "/bufferViews/0", [](json& j) { j["bufferViews"][0].erase("buffer"); }},
      {"BUFFER_VIEW_TOO_LONG", "/bufferViews/2", [](json& j) { j["bufferViews"][2]["byteLength"] = 48; }},
      {"VALUE_NOT_IN_RANGE", "/bufferViews/0/byteStride", [](json& j) { j["bufferViews"][0]["byteStride"] = 256; }},
      {"VALUE_MULTIPLE_OF", "/bufferViews/0/byteStride", [](json& j) { j["bufferViews"][0]["byteStride"] = 14; }},
      {"BUFFER_VIEW_TOO_BIG_BYTE_STRIDE", "/bufferViews/1/byteStride", [](json& j) { j["bufferViews"][1]["byteStride"] = 8; }},
      {"BUFFER_VIEW_INVALID_BYTE_STRIDE", "/bufferViews/1/byteStride", [](json& j) { j["bufferViews"][1]["byteStride"] = 4; }},
      {"VALUE_NOT_IN_LIST", "/bufferViews/0/target", [](json& j) { j["bufferViews"][0]["target"] = 1234; }},
      {"BUFFER_DATA_URI_MIME_TYPE_INVALID", "/buffers/0/uri", [](json& j) { j["buffers"][0]["uri"] = "data:text/plain;base64,AAAA"; }},
      {"VALUE_NOT_IN_RANGE", "/buffers/0/byteLength", [](json& j) { j["buffers"][0]["byteLength"] = 0; }},
      {"CAMERA_ZFAR_LEQUAL_ZNEAR", "/cameras/0/perspective/zfar", [](json& j) { j["cameras"][0]["perspective"]["zfar"] = 0.1; }},
      {"VALUE_NOT_IN_RANGE", "/cameras/0/perspective/yfov", [](json& j) { j["cameras"][0]["perspective"]["yfov"] = 0; }},
      {"CAMERA_XMAG_YMAG_ZERO", "/cameras/0/orthographic/xmag", [](json& j) {
         j["cameras"][0] = {{"type", "orthographic"}, {"orthographic", {{"xmag", 0}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}}}};
       }},
      {"ONE_OF_MISMATCH", "/cameras/0", [](json& j) { j["cameras"][0]["orthographic"] = {{"xmag", 1}, {"ymag", 1}, {"znear", 0}, {"zfar", 1}}; }},
      {"VALUE_NOT_IN_LIST", "/cameras/0/type", [](json& j) { j["cameras"][0]["type"] = "fisheye"; }},
      {"ONE_OF_MISMATCH", "/images/0", [](json& j) { j["images"][0]["bufferView"] = 2; }},
      {"UNSATISFIED_DEPENDENCY", "/images/0", [](json& j) { j["images"][0] = {{"bufferView", 2}}; }},
      {"VALUE_NOT_IN_LIST", "/samplers/0/wrapS", [](json& j) { j["samplers"][0]["wrapS"] = 1; }},
      {"VALUE_NOT_IN_RANGE", "/materials/0/pbrMetallicRoughness/metallicFactor", [](json& j) { j["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 2; }},
      {"VALUE_NOT_IN_LIST", "/materials/0/alphaMode", [](json& j) { j["materials"][0]["alphaMode"] = "CLIP"; }},
      {"MATERIAL_ALPHA_CUTOFF_INVALID_MODE", "/materials/0/alphaCutoff", [](json& j) { j["materials"][0]["alphaCutoff"] = 0.3; }},
      {"EMPTY_ENTITY", "/meshes/0/primitives", [](json& j) { j["meshes"][0]["primitives"] = json::array(); }},
      {"MESH_PRIMITIVE_INVALID_ATTRIBUTE", "/meshes/0/primitives/0/attributes/TEXCOORD", [](json& j) { j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD"] = 1; }},
      {"MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS", "/meshes/0/primitives/0/attributes/POSITION", [](json& j) { j["accessors"][0].erase("min"); }},
      {"MESH_PRIMITIVE_UNEQUAL_ACCESSOR_COUNT", "/meshes/0/primitives/0/attributes/TEXCOORD_0", [](json& j) { j["accessors"][1]["count"] = 2; }},
      {"MESH_PRIMITIVE_TOO_FEW_TEXCOORDS", "/meshes/0/primitives/0/material", [](json& j) { j["materials"][0]["normalTexture"] = {{"index", 0}, {"texCoord", 1}}; }},
      {"MESH_PRIMITIVE_INDICES_ACCESSOR_INVALID_FORMAT", "/meshes/0/primitives/0/indices", [](json& j) { j["meshes"][0]["primitives"][0]["indices"] = 1; }},
      {"MESH_PRIMITIVE_JOINTS_WEIGHTS_MISMATCH", "/meshes/0/primitives/0/attributes", [](json& j) { j["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = 1; }},
      {"MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR", "/meshes/0/primitives/0/targets/0/NORMAL", [](json& j) { j["meshes"][0]["primitives"][0]["targets"] = {{{"NORMAL", 0}}}; }},
      {"MESH_INVALID_WEIGHTS_COUNT", "/meshes/0/weights", [](json& j) { j["meshes"][0]["weights"] = {0.5}; }},
      {"VALUE_NOT_IN_LIST", "/meshes/0/primitives/0/mode", [](json& j) { j["meshes"][0]["primitives"][0]["mode"] = 7; }},
      {"ROTATION_NON_UNIT", "/nodes/1/rotation", [](json& j) { j["nodes"][1]["rotation"] = {0, 0, 0, 2}; }},
      {"NODE_MATRIX_TRS", "/nodes/1", [](json& j) { j["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }},
      {"ARRAY_LENGTH_NOT_IN_LIST", "/nodes/1/translation", [](json& j) { j["nodes"][1]["translation"] = {1, 2}; }},
      {"NODE_LOOP", "/nodes/0", [](json& j) { j["nodes"][1]["children"] = {0}; }},
      {"NODE_PARENT_OVERRIDE", "/nodes/2/children/0", [](json& j) { j["nodes"].push_back({{"children", {1}}}); }},
      {"DUPLICATE_ELEMENTS", "/nodes/0/children/1", [](json& j) { j["nodes"][0]["children"] = {1, 1}; }},
      {"SCENE_NON_ROOT_NODE", "/scenes/0/nodes/1", [](json& j) { j["scenes"][0]["nodes"] = {0, 1}; }},
      {"NODE_WEIGHTS_INVALID", "/nodes/0/weights", [](json& j) { j["nodes"][0]["weights"] = {1}; }},
      {"UNDECLARED_EXTENSION", "/materials/0/extensions/KHR_materials_unlit", [](json& j) { j["materials"][0]["extensions"]["KHR_materials_unlit"] = json::object(); }},
      {"UNUSED_EXTENSION_REQUIRED", "/extensionsRequired/0", [](json& j) { j["extensionsRequired"] = {"KHR_materials_unlit"}; }},
      {"DUPLICATE_ELEMENTS", "/extensionsUsed/1", [](json& j) { j["extensionsUsed"] = {"KHR_materials_unlit", "KHR_materials_unlit"}; }},
      {"UNDEFINED_PROPERTY", "/skins/0", [](json& j) { j["skins"] = {{{"skeleton", 0}}}; }},
      {"SKIN_IBM_INVALID_FORMAT", "/skins/0/inverseBindMatrices", [](json& j) { j["skins"] = {{{"joints", {1}}, {"inverseBindMatrices", 0}}}; }},
      {"INVALID_IBM_ACCESSOR_COUNT", "/skins/0/inverseBindMatrices", [](json& j) {
         j["accessors"].push_back({{"bufferView", 2}, {"componentType", 5126}, {"count", 1}, {"type", "MAT4"}});
         j["skins"] = {{{"joints", {0, 1}}, {"inverseBindMatrices", 5}}};
       }},
      {"EMPTY_ENTITY", "/animations/0/channels", [](json& j) { j["animations"][0]["channels"] = json::array(); }},
      {"ANIMATION_SAMPLER_INPUT_ACCESSOR_WITHOUT_BOUNDS", "/animations/0/samplers/0/input", [](json& j) { j["accessors"][3].erase("max"); }},
      {"ANIMATION_SAMPLER_INPUT_ACCESSOR_INVALID_FORMAT", "/animations/0/samplers/0/input", [](json& j) { j["animations"][0]["samplers"][0]["input"] = 2; }},
      {"ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT", "/animations/0/channels/0/sampler", [](json& j) { j["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE"; }},
      {"ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_FORMAT", "/animations/0/channels/0/sampler", [](json& j) { j["animations"][0]["channels"][0]["target"]["path"] = "scale"; }},
      {"ANIMATION_DUPLICATE_TARGETS", "/animations/0/channels/1/target", [](json& j) { j["animations"][0]["channels"].push_back(j["animations"][0]["channels"][0]); }},
      {"ANIMATION_CHANNEL_TARGET_NODE_MATRIX", "/animations/0/channels/0/target/path", [](json& j) {
         j["nodes"][1].erase("translation");
         j["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
       }},
      {"ANIMATION_CHANNEL_TARGET_NODE_WEIGHTS_NO_MORPHS", "/animations/0/channels/0/target/path", [](json& j) {
         j["animations"][0]["channels"][0]["target"] = {{"node", 0}, {"path", "weights"}};
       }},
      {"VALUE_NOT_IN_LIST", "/animations/0/samplers/0/interpolation", [](json& j) { j["animations"][0]["samplers"][0]["interpolation"] = "SMOOTH"; }},
  };
  for (const Case& c : cases) {
    json j = Base();
    c.edit(j);
    const auto out = Check(j);
    const bool found = std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == c.code && d.jsonPointer == c.pointer; });
    EXPECT_TRUE(found) << c.code << " at '" << c.pointer << "' not reported; got:" << Dump(out);
    for (const Diagnostic& d : out) EXPECT_EQ(d.file, "t.gltf");
  }
}

TEST(Validator, EachDataRuleReportsItsCodeAndPointer) {
  struct DataCase {
    const char* code;
    const char* pointer;
    std::function<void(std::vector<unsigned char>&)> edit;
  };
  const std::vector<DataCase> cases = {
      {"ACCESSOR_MAX_MISMATCH", "/accessors/0/max/0", [](std::vector<unsigned char>& b) { const float x = 2; std::memcpy(b.data() + 12, &x, 4); }},
      {"ACCESSOR_MIN_MISMATCH", "/accessors/0/min/1", [](std::vector<unsigned char>& b) { const float y = -1; std::memcpy(b.data() + 4, &y, 4); }},
      {"ACCESSOR_INVALID_FLOAT", "/accessors/1", [](std::vector<unsigned char>& b) { const float n = NAN; std::memcpy(b.data() + 40, &n, 4); }},
      {"ACCESSOR_ANIMATION_INPUT_NON_INCREASING", "/accessors/3", [](std::vector<unsigned char>& b) { const float t = 0; std::memcpy(b.data() + 72, &t, 4); }},
      {"ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION", "/accessors/4", [](std::vector<unsigned char>& b) { const float w = 2; std::memcpy(b.data() + 88, &w, 4); }},
  };
  for (const DataCase& c : cases) {
    auto data = BaseData();
    c.edit(data);
    const auto out = Check(Base(), &data);
    const bool found = std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == c.code && d.jsonPointer == c.pointer; });
    EXPECT_TRUE(found) << c.code << " at '" << c.pointer << "' not reported; got:" << Dump(out);
  }
  // A negative first time (the min/max bound updated to match, so only the input rule fires).
  json j = Base();
  j["accessors"][3]["min"] = {-1};
  auto data = BaseData();
  const float t = -1;
  std::memcpy(data.data() + 68, &t, 4);
  const auto out = Check(j, &data);
  EXPECT_TRUE(std::any_of(out.begin(), out.end(), [](const Diagnostic& d) { return d.code == "ACCESSOR_ANIMATION_INPUT_NEGATIVE" && d.jsonPointer == "/accessors/3"; }))
      << Dump(out);
}

TEST(Validator, ALongChainOfChildrenNeedsNoRecursion) {
  json j = Base();
  const int n = 100000;
  for (int i = 0; i < n; ++i) j["nodes"].push_back({{"children", {i + 3 < n + 2 ? i + 3 : 1}}});
  j["nodes"].back().erase("children");
  const auto out = Check(j);
  for (const auto& d : out) EXPECT_NE(d.code, "NODE_LOOP") << d.jsonPointer;
}

namespace {

struct Chunk {
  std::uint32_t type;
  std::vector<std::uint8_t> data;
};
constexpr std::uint32_t kJsonChunk = 0x4E4F534Au, kBinChunk = 0x004E4942u;

// A GLB of `chunks` (lengths as given: no padding added), its header length `total` (0: the
// real one) and `tail` bytes after it.
std::vector<std::uint8_t> Glb(const std::vector<Chunk>& chunks, std::uint32_t total = 0, std::size_t tail = 0) {
  std::vector<std::uint8_t> out(12);
  auto put = [&out](std::size_t at, std::uint32_t v) { std::memcpy(out.data() + at, &v, 4); };
  for (const Chunk& c : chunks) {
    const std::size_t at = out.size();
    out.resize(at + 8);
    put(at, std::uint32_t(c.data.size()));
    put(at + 4, c.type);
    out.insert(out.end(), c.data.begin(), c.data.end());
  }
  put(0, 0x46546C67u);
  put(4, 2);
  put(8, total ? total : std::uint32_t(out.size()));
  out.resize(out.size() + tail, 0);
  return out;
}

// Base() as a GLB: buffer 0 is the BIN chunk; `edit` changes the document first.
Chunk JsonChunk(const std::function<void(json&)>& edit = {}) {
  json j = Base();
  j["buffers"][0].erase("uri");
  if (edit) edit(j);
  std::string text = j.dump();
  text.resize((text.size() + 3) / 4 * 4, ' ');
  return {kJsonChunk, std::vector<std::uint8_t>(text.begin(), text.end())};
}
Chunk BinChunk(std::size_t size = 108) {
  std::vector<std::uint8_t> b = BaseData();
  b.resize(size, 0);
  return {kBinChunk, b};
}

std::vector<Diagnostic> CheckGlb(const std::vector<std::uint8_t>& glb) {
  return ValidateGlb(glb.size(), [&glb](std::uint64_t offset, std::size_t n, std::uint8_t* out) {
    if (offset > glb.size() || n > glb.size() - offset) return false;
    std::memcpy(out, glb.data() + offset, n);
    return true;
  }, "t.glb");
}

}  // namespace

// §4.4 (GLB): header, chunk structure and order, buffer 0 against the BIN chunk.
TEST(Validator, EachGlbRuleReportsItsCode) {
  const std::vector<std::uint8_t> good = Glb({JsonChunk(), BinChunk()});
  EXPECT_TRUE(CheckGlb(good).empty()) << Dump(CheckGlb(good));
  struct GlbCase {
    const char* code;
    const char* pointer;
    std::vector<std::uint8_t> glb;
  };
  auto withVersion = [&](std::uint32_t v) {
    auto g = good;
    std::memcpy(g.data() + 4, &v, 4);
    return g;
  };
  const std::uint32_t size = std::uint32_t(good.size());
  const std::vector<GlbCase> cases = {
      {"GLB_UNEXPECTED_END_OF_HEADER", "", std::vector<std::uint8_t>(good.begin(), good.begin() + 10)},
      {"GLB_INVALID_VERSION", "", withVersion(1)},
      {"GLB_LENGTH_TOO_SMALL", "", Glb({JsonChunk(), BinChunk()}, 16)},
      {"GLB_LENGTH_MISMATCH", "", Glb({JsonChunk(), BinChunk()}, size + 8)},
      {"GLB_EXTRA_DATA", "", Glb({JsonChunk(), BinChunk()}, 0, 4)},
      {"GLB_UNEXPECTED_END_OF_CHUNK_HEADER", "", Glb({JsonChunk(), BinChunk()}, size + 4, 4)},
      {"GLB_CHUNK_LENGTH_UNALIGNED", "", Glb({JsonChunk(), BinChunk(110)})},
      {"GLB_CHUNK_TOO_BIG", "", [&] {
         auto g = good;
         const std::uint32_t big = 4096;
         std::memcpy(g.data() + 20 + JsonChunk().data.size(), &big, 4);  // the BIN chunk's length
         return g;
       }()},
      {"GLB_UNEXPECTED_END_OF_CHUNK_DATA", "", [&] {
         auto g = good;
         g.resize(g.size() - 8);  // the file cut inside the BIN chunk, its header length kept
         return g;
       }()},
      {"GLB_UNEXPECTED_FIRST_CHUNK", "", Glb({BinChunk(), JsonChunk()})},
      {"GLB_DUPLICATE_CHUNK", "", Glb({JsonChunk(), BinChunk(), BinChunk()})},
      {"GLB_UNEXPECTED_BIN_CHUNK", "", Glb({JsonChunk(), {0x5A595857u, {1, 2, 3, 4}}, BinChunk()})},
      {"GLB_UNKNOWN_CHUNK_TYPE", "", Glb({JsonChunk(), BinChunk(), {0x5A595857u, {1, 2, 3, 4}}})},
      {"GLB_EMPTY_CHUNK", "", Glb({{kJsonChunk, {}}, BinChunk()})},
      {"GLB_EMPTY_BIN_CHUNK", "", Glb({JsonChunk([](json& j) { j["buffers"][0]["uri"] = "data.bin"; }), BinChunk(0)})},
      {"BUFFER_MISSING_GLB_DATA", "/buffers/0", Glb({JsonChunk()})},
      {"BUFFER_BYTE_LENGTH_MISMATCH", "/buffers/0/byteLength", Glb({JsonChunk([](json& j) { j["buffers"][0]["byteLength"] = 200; }), BinChunk()})},
      {"BUFFER_GLB_CHUNK_TOO_BIG", "/buffers/0/byteLength", Glb({JsonChunk(), BinChunk(120)})},
      {"DATA_URI_GLB", "/buffers/1/uri", Glb({JsonChunk([](json& j) {
                                                j["buffers"].push_back({{"byteLength", 4}, {"uri", "data:application/octet-stream;base64,AAAAAA=="}});
                                              }),
                                              BinChunk()})},
  };
  for (const GlbCase& c : cases) {
    const auto out = CheckGlb(c.glb);
    const bool found = std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == c.code && d.jsonPointer == c.pointer; });
    EXPECT_TRUE(found) << c.code << " at '" << c.pointer << "' not reported; got:" << Dump(out);
    for (const Diagnostic& d : out) EXPECT_EQ(d.file, "t.glb");
  }
}

namespace {

// The first 33 bytes of a PNG of w×h (signature and IHDR; the checks read no further).
std::vector<std::uint8_t> PngHeader(std::uint32_t w, std::uint32_t h, const char* chunk = "IHDR") {
  std::vector<std::uint8_t> b(33, 0);
  const std::uint8_t head[12] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13};
  std::memcpy(b.data(), head, 12);
  std::memcpy(b.data() + 12, chunk, 4);
  for (int k = 0; k < 4; ++k) {
    b[16 + std::size_t(k)] = std::uint8_t(w >> (24 - 8 * k));
    b[20 + std::size_t(k)] = std::uint8_t(h >> (24 - 8 * k));
  }
  b[24] = 8;  // bit depth
  b[25] = 6;  // RGBA
  return b;
}
// A baseline JPEG's markers up to its frame header (SOI, APP0, SOF0 of w×h).
std::vector<std::uint8_t> JpegHeader(std::uint16_t w, std::uint16_t h) {
  const std::uint8_t head[30] = {0xFF, 0xD8, 0xFF, 0xE0, 0, 16, 'J', 'F', 'I', 'F', 0, 1, 1, 0, 0, 1, 0, 1, 0, 0,
                                 0xFF, 0xC0, 0, 17, 8, std::uint8_t(h >> 8), std::uint8_t(h), std::uint8_t(w >> 8), std::uint8_t(w), 3};
  std::vector<std::uint8_t> b(head, head + 30);
  b.resize(39, 0);
  return b;
}

}  // namespace

// Images, from their content: the recognized format against the declared MIME type, formats
// that need an extension, headers cut short or invalid, non-power-of-two sizes.
TEST(Validator, EachImageRuleReportsItsCodeAndPointer) {
  struct ImageCase {
    const char* code;  // nullptr: nothing reported
    const char* mime;  // the image's mimeType ("" : none)
    std::vector<std::uint8_t> bytes;
  };
  std::vector<std::uint8_t> webp = {'R', 'I', 'F', 'F', 22, 0, 0, 0, 'W', 'E', 'B', 'P', 'V', 'P', '8', 'L', 10, 0, 0, 0, 0x2F, 3, 0, 0, 0, 0};
  webp.resize(30, 0);
  const std::vector<std::uint8_t> jpeg = JpegHeader(64, 32), png = PngHeader(64, 32);
  const std::vector<ImageCase> cases = {
      {nullptr, "image/png", PngHeader(64, 32)},
      {nullptr, "image/jpeg", jpeg},
      {"IMAGE_MIME_TYPE_INVALID", "image/jpeg", PngHeader(64, 32)},
      {"IMAGE_MIME_TYPE_INVALID", "image/png", jpeg},
      {"IMAGE_UNRECOGNIZED_FORMAT", "image/png", {'G', 'I', 'F', '8', '9', 'a', 1, 0, 1, 0, 0, 0, 0, 0}},
      {"IMAGE_UNEXPECTED_EOS", "image/png", std::vector<std::uint8_t>(png.begin(), png.begin() + 20)},
      {"IMAGE_UNEXPECTED_EOS", "image/jpeg", std::vector<std::uint8_t>(jpeg.begin(), jpeg.begin() + 22)},
      {"IMAGE_DATA_INVALID", "image/png", PngHeader(64, 32, "IDAT")},
      {"IMAGE_DATA_INVALID", "image/png", PngHeader(0, 32)},
      {"IMAGE_NPOT_DIMENSIONS", "image/png", PngHeader(60, 32)},
      {"IMAGE_NPOT_DIMENSIONS", "image/jpeg", JpegHeader(64, 48)},
      {"IMAGE_NON_ENABLED_MIME_TYPE", "image/webp", webp},
  };
  for (const ImageCase& c : cases) {
    json j = Base();
    j["images"][0] = {{"bufferView", 2}, {"mimeType", c.mime}};
    std::vector<Diagnostic> out;
    ValidateImages(j, {{c.bytes.data(), c.bytes.size()}}, "t.gltf", out);
    if (!c.code) {
      EXPECT_TRUE(out.empty()) << c.mime << Dump(out);
      continue;
    }
    const bool found = std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == c.code && d.jsonPointer == "/images/0"; });
    EXPECT_TRUE(found) << c.code << " (" << c.mime << ") not reported; got:" << Dump(out);
  }
  // With its extension declared, a WebP image is accepted.
  json j = Base();
  j["images"][0] = {{"bufferView", 2}, {"mimeType", "image/webp"}};
  j["extensionsUsed"] = {"EXT_texture_webp"};
  std::vector<Diagnostic> out;
  ValidateImages(j, {{webp.data(), webp.size()}}, "t.gltf", out);
  EXPECT_TRUE(out.empty()) << Dump(out);
}

// Sparse accessors: indices strictly increasing and inside the accessor; min/max checked
// against the values with the sparse substitution applied.
TEST(Validator, SparseAccessorRules) {
  // Accessor 0 (three positions) gets `n` sparse elements: uint16 indices at byte 108,
  // VEC3 values at byte 112 of the buffer.
  auto check = [](std::vector<std::uint16_t> indices, std::vector<float> values) {
    json j = Base();
    const std::size_t n = indices.size();
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 108}, {"byteLength", 4}});
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 112}, {"byteLength", 12 * n}});
    j["buffers"][0]["byteLength"] = 112 + 12 * n;
    j["accessors"][0]["sparse"] = {{"count", n}, {"indices", {{"bufferView", 4}, {"componentType", 5123}}}, {"values", {{"bufferView", 5}}}};
    auto data = BaseData();
    data.resize(112 + 12 * n, 0);
    std::memcpy(data.data() + 108, indices.data(), 2 * n);
    std::memcpy(data.data() + 112, values.data(), 12 * n);
    return Check(j, &data);
  };
  auto has = [](const std::vector<Diagnostic>& out, const char* code, const char* pointer) {
    return std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == code && d.jsonPointer == pointer; });
  };
  const auto fine = check({1}, {1, 1, 0});  // within the declared bounds
  for (const auto& d : fine) EXPECT_NE(d.severity, Severity::Error) << Dump(fine);
  const auto oob = check({5}, {1, 1, 0});
  EXPECT_TRUE(has(oob, "ACCESSOR_SPARSE_INDEX_OOB", "/accessors/0/sparse")) << Dump(oob);
  const auto twice = check({1, 1}, {1, 1, 0, 0, 1, 0});
  EXPECT_TRUE(has(twice, "ACCESSOR_SPARSE_INDICES_NON_INCREASING", "/accessors/0/sparse")) << Dump(twice);
  const auto beyond = check({2}, {2, 0, 0});  // the substituted value exceeds max[0]
  EXPECT_TRUE(has(beyond, "ACCESSOR_MAX_MISMATCH", "/accessors/0/max/0")) << Dump(beyond);
}

// Skins: a common root of the joints, the skeleton above them, a skin only with a skinned
// mesh (and the reverse), weights non-negative and normalized, joints inside the skin.
TEST(Validator, SkinRules) {
  const std::vector<Case> cases = {
      {"SKIN_NO_COMMON_ROOT", "/skins/0/joints", [](json& j) {
         j["nodes"].push_back(json::object());
         j["skins"] = {{{"joints", {1, 2}}}};
       }},
      {"SKIN_SKELETON_INVALID", "/skins/0/skeleton", [](json& j) {
         j["nodes"].push_back(json::object());
         j["skins"] = {{{"joints", {1}}, {"skeleton", 2}}};
       }},
      {"NODE_SKIN_WITH_NON_SKINNED_MESH", "/nodes/0", [](json& j) {
         j["skins"] = {{{"joints", {1}}}};
         j["nodes"][0]["skin"] = 0;
       }},
      {"NODE_SKINNED_MESH_WITHOUT_SKIN", "/nodes/0", [](json& j) { j["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = 2; }},
  };
  for (const Case& c : cases) {
    json j = Base();
    c.edit(j);
    const auto out = Check(j);
    EXPECT_TRUE(std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == c.code && d.jsonPointer == c.pointer; }))
        << c.code << " at '" << c.pointer << "' not reported; got:" << Dump(out);
  }
  // Weights and joints data: three VEC4 float weights at byte 108, three VEC4 ubyte joints at
  // 156; node 0 is skinned by a one-joint skin.
  auto check = [](const std::vector<float>& weights, const std::vector<std::uint8_t>& joints) {
    json j = Base();
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 108}, {"byteLength", 48}});
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 156}, {"byteLength", 12}});
    j["buffers"][0]["byteLength"] = 168;
    j["accessors"].push_back({{"bufferView", 4}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}});
    j["accessors"].push_back({{"bufferView", 5}, {"componentType", 5121}, {"count", 3}, {"type", "VEC4"}});
    j["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = 5;
    j["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = 6;
    j["skins"] = {{{"joints", {1}}}};
    j["nodes"][0]["skin"] = 0;
    auto data = BaseData();
    data.resize(168, 0);
    std::memcpy(data.data() + 108, weights.data(), 48);
    std::memcpy(data.data() + 156, joints.data(), 12);
    return Check(j, &data);
  };
  auto has = [](const std::vector<Diagnostic>& out, const char* code, const char* pointer) {
    return std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == code && d.jsonPointer == pointer; });
  };
  const std::vector<float> normalized = {1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 0.25f, 0.25f, 0.25f, 0.25f};
  const std::vector<std::uint8_t> inside(12, 0);
  const auto fine = check(normalized, inside);
  for (const auto& d : fine) EXPECT_NE(d.severity, Severity::Error) << Dump(fine);
  std::vector<float> negative = normalized;
  negative[5] = -0.5f;
  negative[6] = 1.0f;
  EXPECT_TRUE(has(check(negative, inside), "ACCESSOR_WEIGHTS_NEGATIVE", "/accessors/5"));
  std::vector<float> heavy = normalized;
  heavy[0] = 1.5f;
  EXPECT_TRUE(has(check(heavy, inside), "ACCESSOR_WEIGHTS_NON_NORMALIZED", "/accessors/5"));
  std::vector<std::uint8_t> outside = inside;
  outside[4] = 1;  // joint 1 of a one-joint skin
  EXPECT_TRUE(has(check(normalized, outside), "ACCESSOR_JOINTS_INDEX_OOB", "/accessors/6"));
}

// Index and vertex data: indices inside the vertices and not the restart value, unit
// normals, tangents of unit xyz with w = ±1, colors inside 0..1.
TEST(Validator, IndexAndVertexDataRules) {
  struct DataCase {
    const char* code;
    const char* pointer;
    std::function<void(json&, std::vector<unsigned char>&)> edit;
  };
  const std::vector<DataCase> cases = {
      {"ACCESSOR_INDEX_OOB", "/accessors/2", [](json&, std::vector<unsigned char>& b) { const std::uint16_t i = 5; std::memcpy(b.data() + 62, &i, 2); }},
      {"ACCESSOR_INDEX_TRIANGLE_DEGENERATE", "/accessors/2", [](json&, std::vector<unsigned char>& b) { const std::uint16_t i = 0; std::memcpy(b.data() + 62, &i, 2); }},
      {"ACCESSOR_INDEX_PRIMITIVE_RESTART", "/accessors/2", [](json&, std::vector<unsigned char>& b) { const std::uint16_t i = 65535; std::memcpy(b.data() + 62, &i, 2); }},
      // The positions (0,0,0), (1,0,0), (0,1,0) read as normals: the first is not unit.
      {"ACCESSOR_VECTOR3_NON_UNIT", "/accessors/0", [](json& j, std::vector<unsigned char>&) { j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 0; }},
      // The rotations (0,0,0,1), (0,0.71,0,0.71) read as tangents: zero xyz, w not ±1.
      {"ACCESSOR_VECTOR3_NON_UNIT", "/accessors/4", [](json& j, std::vector<unsigned char>&) { j["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = 4; }},
      {"ACCESSOR_INVALID_SIGN", "/accessors/4", [](json& j, std::vector<unsigned char>& b) {
         j["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = 4;
         const float t[8] = {1, 0, 0, 1, 0, 1, 0, 0.5f};
         std::memcpy(b.data() + 76, t, 32);
       }},
      {"ACCESSOR_NON_CLAMPED", "/accessors/0", [](json& j, std::vector<unsigned char>& b) {
         j["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 0;
         const float x = 2;
         std::memcpy(b.data() + 12, &x, 4);
       }},
  };
  for (const DataCase& c : cases) {
    json j = Base();
    auto data = BaseData();
    c.edit(j, data);
    const auto out = Check(j, &data);
    EXPECT_TRUE(std::any_of(out.begin(), out.end(), [&](const Diagnostic& d) { return d.code == c.code && d.jsonPointer == c.pointer; }))
        << c.code << " at '" << c.pointer << "' not reported; got:" << Dump(out);
  }
}

// hdgltf convert: USD ASCII, MaterialX and JSON output re-read and checked — every valid
// corpus scene, and generated scenes whose mapping is checked value by value.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "../support/renderHelpers.h"
#include "../support/usdaReader.h"
#include "../support/imageCompare.h"
#include "convert.h"
#include "host.h"
#include "hdgltf/schema/tokens.h"

using namespace hdgltf;
using namespace hdgltf::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path OutDir(const std::string& name) {
  const fs::path d = fs::path(ArtifactsDir()) / "convert" / name;
  fs::create_directories(d);
  return d;
}

std::string ReadText(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

struct Converted {
  std::unique_ptr<UsdaStage> stage;
  json dump;
  std::string mtlx;
  cli::ConversionReport report;
  fs::path usda;
  std::size_t meshes = 0, points = 0;  // in the source render index
};

// Loads `src` through the plugins, converts to all three formats, re-reads them.
Converted ConvertAll(const SceneSource& src, const std::string& name) {
  Converted c;
  cli::Host host(BuildRegistry());
  auto ok = host.Open(src, {});
  EXPECT_TRUE(ok) << (ok ? "" : ok.error().ToString());
  if (!ok) return c;
  // Only the scene delegate and index are needed: no renderer.
  RenderIndex* index = nullptr;
  auto r = host.CreateRenderer();
  EXPECT_TRUE(r) << (r ? "" : r.error().ToString());
  if (!r) return c;
  index = host.GetRenderIndex();
  SceneDelegate& scene = *host.GetSceneDelegate();
  for (const PrimPath& id : index->GetRprimIds()) {
    if (index->GetRprimType(id) != PrimTypeTokens().mesh) continue;
    ++c.meshes;
    c.points += ValueGetOr(scene.Get(id, PrimvarTokens().points), ValueArray<glm::vec3>()).size();
  }
  const fs::path dir = OutDir(name);
  c.usda = dir / (name + ".usda");
  for (const char* ext : {".usda", ".mtlx", ".json"}) {
    auto rep = cli::ConvertScene(scene, *index, (dir / (name + ext)).string());
    EXPECT_TRUE(rep) << (rep ? "" : rep.error().ToString());
    if (rep && std::string(ext) == ".usda") c.report = *rep;
  }
  std::string error;
  c.stage = ParseUsda(ReadText(c.usda), error);
  EXPECT_TRUE(c.stage) << c.usda << ": " << error;
  c.dump = json::parse(ReadText(dir / (name + ".json")), nullptr, false);
  EXPECT_FALSE(c.dump.is_discarded());
  c.mtlx = ReadText(dir / (name + ".mtlx"));
  return c;
}

void ForEachPrim(const UsdaPrim& p, const std::function<void(const UsdaPrim&)>& f) {
  f(p);
  for (const auto& c : p.children) ForEachPrim(*c, f);
}

// Structural checks every converted file must pass.
void CheckConsistent(const Converted& c) {
  ASSERT_TRUE(c.stage);
  std::size_t meshes = 0, points = 0;
  for (const auto& root : c.stage->roots) {
    ForEachPrim(*root, [&](const UsdaPrim& p) {
      SCOPED_TRACE(p.path);
      for (const UsdaAttribute& a : p.attributes) {
        // Connections and relationships point at prims that exist, with declared outputs.
        for (const std::string& target : a.value.paths) {
          const std::string primPath = target.substr(0, target.find('.'));
          auto it = c.stage->byPath.find(primPath);
          ASSERT_NE(it, c.stage->byPath.end()) << a.name << " -> " << target;
          if (target.find('.') != std::string::npos) {
            EXPECT_NE(it->second->Find(target.substr(target.find('.') + 1)), nullptr) << target;
          }
          if (a.name == "material:binding") {
            EXPECT_EQ(it->second->type, "Material");
          }
        }
        for (const std::string& asset : a.value.assets) EXPECT_TRUE(fs::exists(c.usda.parent_path() / asset)) << asset;
      }
      if (p.type == "Xform" && p.Find("xformOp:transform")) {
        EXPECT_EQ(p.Find("xformOp:transform")->value.numbers.size(), 16u);
      }
      if (p.type != "Mesh") return;
      ++meshes;
      const UsdaAttribute* pts = p.Find("points");
      const UsdaAttribute* counts = p.Find("faceVertexCounts");
      const UsdaAttribute* idx = p.Find("faceVertexIndices");
      ASSERT_TRUE(pts && counts && idx);
      EXPECT_EQ(pts->value.tupleSize == 3 || pts->value.numbers.empty(), true);
      const std::size_t n = pts->value.numbers.size() / 3;
      points += n;
      double sum = 0;
      for (double k : counts->value.numbers) sum += k;
      EXPECT_EQ(std::size_t(sum), idx->value.numbers.size());
      for (double i : idx->value.numbers) ASSERT_LT(std::size_t(i), n);
      for (const char* pv : {"normals", "primvars:st", "primvars:st1", "primvars:displayColor"}) {
        if (const UsdaAttribute* a = p.Find(pv)) {
          EXPECT_EQ(a->value.numbers.size() / std::max(1, a->value.tupleSize), n) << pv;
          EXPECT_EQ(a->metadata.count("interpolation"), 1u) << pv;
        }
      }
    });
  }
  EXPECT_EQ(meshes, c.meshes);
  EXPECT_EQ(points, c.points);
  // JSON: one entry per rprim, networks present.
  ASSERT_TRUE(c.dump.is_object());
  EXPECT_TRUE(c.dump.contains("rprims") && c.dump.contains("materials"));
  // MaterialX: every nodename refers to a node in the document.
  std::set<std::string> names;
  const std::regex nameRe("<[a-z_0-9]+ name=\"([^\"]+)\""), refRe("nodename=\"([^\"]+)\"");
  for (std::sregex_iterator it(c.mtlx.begin(), c.mtlx.end(), nameRe), end; it != end; ++it) names.insert((*it)[1]);
  for (std::sregex_iterator it(c.mtlx.begin(), c.mtlx.end(), refRe), end; it != end; ++it) EXPECT_TRUE(names.count((*it)[1])) << (*it)[1];
  EXPECT_NE(c.mtlx.find("<materialx version=\"1.38\""), std::string::npos);
}

const UsdaPrim* Prim(const Converted& c, const std::string& path) {
  auto it = c.stage->byPath.find(path);
  return it == c.stage->byPath.end() ? nullptr : it->second;
}
double Num(const UsdaPrim* p, const std::string& attr, std::size_t i = 0) {
  if (!p || !p->Find(attr) || p->Find(attr)->value.numbers.size() <= i) return NAN;
  return p->Find(attr)->value.numbers[i];
}
std::string Str(const UsdaPrim* p, const std::string& attr) {
  if (!p || !p->Find(attr) || p->Find(attr)->value.strings.empty()) return {};
  return p->Find(attr)->value.strings[0];
}
std::string Target(const UsdaPrim* p, const std::string& attr) {
  if (!p || !p->Find(attr) || p->Find(attr)->value.paths.empty()) return {};
  return p->Find(attr)->value.paths[0];
}

}  // namespace

TEST(Convert, MaterialSheetMapsEveryPropertyAsDocumented) {
  const Converted c = ConvertAll(FromWriter(scenegen::BuildMaterialSheetScene(), "sheet"), "sheet");
  CheckConsistent(c);
  ASSERT_TRUE(c.stage);
  EXPECT_EQ(c.stage->metadata.at("defaultPrim").strings.at(0), "Root");
  // Base color texture: sRGB, repeat, st flipped to USD's lower-left origin.
  const UsdaPrim* bc = Prim(c, "/Root/Materials/material_1/base_color_texture");
  EXPECT_EQ(Str(bc, "inputs:sourceColorSpace"), "sRGB");
  EXPECT_EQ(Str(bc, "inputs:wrapS"), "repeat");
  const UsdaPrim* mesh = Prim(c, "/Root/Scene/sphere0/prim0");
  ASSERT_TRUE(mesh);
  EXPECT_EQ(Num(mesh, "primvars:st", 1), 1.0);  // glTF v = 0 at the top row -> t = 1
  EXPECT_EQ(Target(mesh, "material:binding"), "/Root/Materials/material_0");
  EXPECT_EQ(Str(mesh, "orientation"), "rightHanded");
  // metallicRoughness: metallic from b, roughness from g, raw, factors in scale.
  const UsdaPrim* surf3 = Prim(c, "/Root/Materials/material_3/PreviewSurface");
  EXPECT_EQ(Target(surf3, "inputs:metallic.connect"), "/Root/Materials/material_3/metallic_roughness_texture_metallic.outputs:b");
  EXPECT_EQ(Target(surf3, "inputs:roughness.connect"), "/Root/Materials/material_3/metallic_roughness_texture_roughness.outputs:g");
  EXPECT_EQ(Str(Prim(c, "/Root/Materials/material_3/metallic_roughness_texture_metallic"), "inputs:sourceColorSpace"), "raw");
  // Normal map: raw, scale (2,2,2,1) x normal scale on xy, bias (-1,-1,-1,0).
  const UsdaPrim* nm = Prim(c, "/Root/Materials/material_4/normal_texture");
  EXPECT_EQ(Str(nm, "inputs:sourceColorSpace"), "raw");
  EXPECT_EQ(Num(nm, "inputs:scale", 0), 2.0);
  EXPECT_EQ(Num(nm, "inputs:bias", 2), -1.0);
  // Occlusion strength 1: scale 1, bias 0 on r.
  EXPECT_EQ(Target(Prim(c, "/Root/Materials/material_5/PreviewSurface"), "inputs:occlusion.connect"),
            "/Root/Materials/material_5/occlusion_texture.outputs:r");
  // Emission x strength 3 in the texture's scale.
  EXPECT_EQ(Num(Prim(c, "/Root/Materials/material_6/emissive_texture"), "inputs:scale", 0), 3.0);
  // MASK -> opacityThreshold; BLEND -> opacity.
  EXPECT_EQ(Num(Prim(c, "/Root/Materials/material_8/PreviewSurface"), "inputs:opacityThreshold"), 0.5);
  EXPECT_NEAR(Num(Prim(c, "/Root/Materials/material_9/PreviewSurface"), "inputs:opacity"), 0.35, 1e-6);
  EXPECT_EQ(Num(Prim(c, "/Root/Scene/sphere8/prim0"), "doubleSided"), 1.0);
  // ior; clearcoat.
  EXPECT_NEAR(Num(Prim(c, "/Root/Materials/material_12/PreviewSurface"), "inputs:ior"), 2.4, 1e-6);
  EXPECT_EQ(Num(Prim(c, "/Root/Materials/material_15/PreviewSurface"), "inputs:clearcoat"), 1.0);
  // KHR_texture_transform -> UsdTransform2d: check the composed map on sample points against
  // the extension's formula (uv' = T R S uv in glTF space; USD st = (u, 1 - v)).
  const UsdaPrim* xf = Prim(c, "/Root/Materials/material_11/base_color_texture_transform");
  ASSERT_TRUE(xf);
  const double rot = Num(xf, "inputs:rotation") * M_PI / 180.0, sx = Num(xf, "inputs:scale", 0), sy = Num(xf, "inputs:scale", 1),
               tx = Num(xf, "inputs:translation", 0), ty = Num(xf, "inputs:translation", 1);
  const double o[2] = {0.0, 0.25}, r = 0.6, s[2] = {3.0, 1.5};
  for (double u : {0.0, 0.3, 1.0}) {
    for (double v : {0.0, 0.7, 1.0}) {
      const double su = u * s[0], sv = v * s[1];
      const double gu = std::cos(r) * su - std::sin(r) * sv + o[0], gv = std::sin(r) * su + std::cos(r) * sv + o[1];
      const double in[2] = {u * sx, (1.0 - v) * sy};
      const double usdU = std::cos(rot) * in[0] - std::sin(rot) * in[1] + tx, usdV = std::sin(rot) * in[0] + std::cos(rot) * in[1] + ty;
      EXPECT_NEAR(usdU, gu, 1e-5);
      EXPECT_NEAR(usdV, 1.0 - gv, 1e-5);
    }
  }
  // What USD cannot carry is reported.
  auto warned = [&](const std::string& what) {
    return std::any_of(c.report.warnings.begin(), c.report.warnings.end(), [&](const std::string& w) { return w.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(warned("KHR_materials_specular"));
  EXPECT_TRUE(warned("COLOR_0"));
  EXPECT_TRUE(warned("KHR_materials_unlit"));
  // MaterialX carries what USD cannot (gltf_pbr specular, vertex color multiply is implicit).
  EXPECT_NE(c.mtlx.find("<gltf_pbr name=\"material_13_surface\""), std::string::npos);
  EXPECT_NE(c.mtlx.find("name=\"specular\" type=\"float\" value=\"0\""), std::string::npos);
}

// KHR_materials_sheen: USD's preview surface has no sheen (a warning per material that has one,
// none for a sheen color of zero); the MaterialX gltf_pbr keeps both inputs.
TEST(Convert, SheenIsKeptInMaterialXAndReportedForUsd) {
  const Converted c = ConvertAll(FromWriter(scenegen::BuildSheenScene(), "sheen"), "sheen");
  CheckConsistent(c);
  const auto sheenWarnings = std::count_if(c.report.warnings.begin(), c.report.warnings.end(),
                                           [](const std::string& w) { return w.find("KHR_materials_sheen") != std::string::npos; });
  EXPECT_EQ(sheenWarnings, 6);  // 8 materials, 2 with sheen color 0
  EXPECT_NE(c.mtlx.find("<input name=\"sheen_color\" type=\"color3\" value=\"1, 0.300000012, 0.5\" />"), std::string::npos);
  EXPECT_NE(c.mtlx.find("<input name=\"sheen_roughness\" type=\"float\" value=\"0.800000012\" />"), std::string::npos);
}

// KHR_materials_iridescence: MaterialX's gltf_pbr keeps the film (its thickness texture through
// the mix node of the range); UsdPreviewSurface has none, so each filmed material is reported.
TEST(Convert, IridescenceIsKeptInMaterialXAndReportedForUsd) {
  const Converted c = ConvertAll(FromWriter(scenegen::BuildIridescenceScene(), "iridescence"), "iridescence");
  CheckConsistent(c);
  const auto filmWarnings = std::count_if(c.report.warnings.begin(), c.report.warnings.end(),
                                          [](const std::string& w) { return w.find("KHR_materials_iridescence") != std::string::npos; });
  EXPECT_EQ(filmWarnings, 6);  // 8 materials, 2 without a film
  EXPECT_NE(c.mtlx.find("<input name=\"iridescence_ior\" type=\"float\" value=\"1.79999995\" />"), std::string::npos);
  EXPECT_NE(c.mtlx.find("<input name=\"iridescence_thickness\" type=\"float\" value=\"250\" />"), std::string::npos);
  EXPECT_NE(c.mtlx.find("<mix name=\"thickness_texture_3_iridescence_thickness_range\" type=\"float\">"), std::string::npos) << c.mtlx;
}

// KHR_materials_anisotropy: MaterialX's gltf_pbr keeps anisotropy_strength and
// anisotropy_rotation (the texture's direction through atan2 of its remapped RG);
// UsdPreviewSurface has no anisotropic lobe, so each anisotropic material is reported.
TEST(Convert, AnisotropyIsKeptInMaterialXAndReportedForUsd) {
  const Converted c = ConvertAll(FromWriter(scenegen::BuildAnisotropyScene(), "anisotropy"), "anisotropy");
  CheckConsistent(c);
  const auto warnings = std::count_if(c.report.warnings.begin(), c.report.warnings.end(),
                                      [](const std::string& w) { return w.find("KHR_materials_anisotropy") != std::string::npos; });
  EXPECT_EQ(warnings, 7);  // 8 materials, 1 isotropic
  EXPECT_NE(c.mtlx.find("<input name=\"anisotropy_rotation\" type=\"float\" value=\"1.57079625\" />"), std::string::npos);
  EXPECT_NE(c.mtlx.find("<atan2 name=\"direction_texture_4_anisotropy_direction_angle\" type=\"float\">"), std::string::npos) << c.mtlx;
}

// KHR_materials_transmission / _volume / _dispersion: MaterialX's gltf_pbr keeps transmission,
// thickness, attenuation_color, attenuation_distance and dispersion (with their textures);
// UsdPreviewSurface's opacity is coverage, not transmission, so each transmissive material is
// reported.
TEST(Convert, TransmissionAndVolumeAreKeptInMaterialXAndReportedForUsd) {
  const Converted c = ConvertAll(FromWriter(scenegen::BuildTransmissionScene(), "transmission"), "transmission");
  CheckConsistent(c);
  const auto warnings = std::count_if(c.report.warnings.begin(), c.report.warnings.end(),
                                      [](const std::string& w) { return w.find("KHR_materials_transmission") != std::string::npos; });
  EXPECT_EQ(warnings, 7);  // 8 spheres, 1 opaque; the backdrop is unlit
  EXPECT_NE(c.mtlx.find("<input name=\"transmission\" type=\"float\" value=\"1\" />"), std::string::npos) << c.mtlx;
  EXPECT_NE(c.mtlx.find("<input name=\"thickness\" type=\"float\" value=\"0.899999976\" />"), std::string::npos);
  EXPECT_NE(c.mtlx.find("<input name=\"attenuation_distance\" type=\"float\" value=\"0.5\" />"), std::string::npos);
  EXPECT_NE(c.mtlx.find("<input name=\"attenuation_color\" type=\"color3\" value=\"0.899999976, 0.300000012, 0.200000003\" />"),
            std::string::npos);
  EXPECT_NE(c.mtlx.find("<input name=\"dispersion\" type=\"float\" value=\"5\" />"), std::string::npos);
  EXPECT_NE(c.mtlx.find("transmission_texture"), std::string::npos);
  EXPECT_NE(c.mtlx.find("thickness_texture"), std::string::npos);
}

// KHR_materials_pbrSpecularGlossiness: UsdPreviewSurface's specular workflow (specularColor =
// F0, roughness = 1 - glossiness as a texture's A scaled by -g biased by 1); the per-texel
// 1 - max(F0) of the diffuse is reported; MaterialX keeps the whole network.
TEST(Convert, SpecularGlossinessIsTheSpecularWorkflow) {
  const Converted c = ConvertAll(FromWriter(scenegen::BuildSpecularGlossinessScene(), "specgloss"), "specgloss");
  CheckConsistent(c);
  const auto lost = std::count_if(c.report.warnings.begin(), c.report.warnings.end(), [](const std::string& w) {
    return w.find("per-texel 1 - max(F0)") != std::string::npos;
  });
  EXPECT_EQ(lost, 3);  // the three materials with a specular-glossiness texture
  for (const std::string& w : c.report.warnings) EXPECT_EQ(w.find("specularColor above 1"), std::string::npos) << w;
  int specular = 0;
  for (const auto& [path, p] : c.stage->byPath) {
    if (p->type == "Shader" && p->name == "PreviewSurface") specular += Num(p, "inputs:useSpecularWorkflow") == 1.0;
  }
  EXPECT_EQ(specular, 7);  // the plastic's F0 is 0.04, the metallic workflow's own dielectric
  // Factors: the tinted sphere's F0 (0.5, 0.3, 0.1), roughness 1 - 0.5, c_diff = (0.2, 0.3, 0.8) x (1 - 0.5).
  const UsdaPrim* tinted = Prim(c, "/Root/Materials/tinted_2/PreviewSurface");
  ASSERT_NE(tinted, nullptr);
  EXPECT_NEAR(Num(tinted, "inputs:specularColor", 0), 0.5, 1e-6);
  EXPECT_NEAR(Num(tinted, "inputs:specularColor", 2), 0.1, 1e-6);
  EXPECT_NEAR(Num(tinted, "inputs:roughness"), 0.5, 1e-6);
  EXPECT_NEAR(Num(tinted, "inputs:diffuseColor", 2), 0.4, 1e-6);
  // Textured: F0 from the texture's rgb (scale = specularFactor 0.5 x 25 x 0.04), roughness from its a.
  const UsdaPrim* scaled = Prim(c, "/Root/Materials/both_scaled_7/PreviewSurface");
  ASSERT_NE(scaled, nullptr);
  const std::string spec = Target(scaled, "inputs:specularColor.connect"), rough = Target(scaled, "inputs:roughness.connect");
  ASSERT_EQ(spec, "/Root/Materials/both_scaled_7/specular_glossiness_texture_specular.outputs:rgb");
  ASSERT_EQ(rough, "/Root/Materials/both_scaled_7/specular_glossiness_texture_roughness.outputs:a");
  const UsdaPrim* specTex = Prim(c, "/Root/Materials/both_scaled_7/specular_glossiness_texture_specular");
  const UsdaPrim* roughTex = Prim(c, "/Root/Materials/both_scaled_7/specular_glossiness_texture_roughness");
  EXPECT_NEAR(Num(specTex, "inputs:scale", 0), 0.5, 1e-6);
  EXPECT_EQ(Str(specTex, "inputs:sourceColorSpace"), "sRGB");
  EXPECT_NEAR(Num(roughTex, "inputs:scale", 3), -0.8, 1e-6);
  EXPECT_NEAR(Num(roughTex, "inputs:bias", 3), 1.0, 1e-6);
  // MaterialX: the network's math nodes by their MaterialX categories.
  for (const char* node : {"<extract name=", "<max name=", "<subtract name=", "<multiply name="}) {
    EXPECT_NE(c.mtlx.find(node), std::string::npos) << node;
  }
}

TEST(Convert, CamerasLightsAndHierarchy) {
  const Converted lights = ConvertAll(FromWriter(scenegen::BuildPunctualLightsScene(), "lights"), "lights");
  CheckConsistent(lights);
  int sphereLights = 0, shaped = 0;
  for (const auto& [path, p] : lights.stage->byPath) {
    if (p->type == "SphereLight") {
      ++sphereLights;
      EXPECT_EQ(Num(p, "treatAsPoint"), 1.0);
      if (p->Find("inputs:shaping:cone:angle")) ++shaped;
    }
  }
  EXPECT_EQ(sphereLights, 2);
  EXPECT_EQ(shaped, 1);
  const Converted h = ConvertAll(FromWriter(scenegen::BuildHierarchyScene(), "hierarchy"), "hierarchy");
  CheckConsistent(h);
  int cameras = 0, xformsWithOps = 0;
  for (const auto& [path, p] : h.stage->byPath) {
    cameras += p->type == "Camera";
    xformsWithOps += p->type == "Xform" && p->Find("xformOp:transform") != nullptr;
  }
  EXPECT_EQ(cameras, 1);
  EXPECT_GE(xformsWithOps, 3);  // parent and children keep local transforms
}

// Every valid scene of the corpus converts and re-reads.
TEST(ConvertCorpus, EveryValidCorpusSceneConvertsAndReReads) {
  const fs::path corpus(HDGLTF_CORPUS_DIR);
  if (!fs::is_directory(corpus)) GTEST_SKIP() << "corpus not found at " << corpus;
  std::vector<fs::path> files;
  for (const char* dir : {"blender-io", "ms-gltf-sdk", "tinygltf", "fastgltf", "khronos-sample-models", "gltf-transform", "pmndrs"}) {
    if (!fs::is_directory(corpus / dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(corpus / dir)) {
      if (e.path().extension() == ".gltf" || e.path().extension() == ".glb") files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  int converted = 0, skipped = 0;
  for (const fs::path& f : files) {
    SceneSource src;
    src.path = f.string();
    {
      cli::Host probe(BuildRegistry());
      if (!probe.Open(src, {})) {
        ++skipped;  // invalid input: `validate` covers those
        continue;
      }
    }
    SCOPED_TRACE(f.string());
    const std::string name = std::to_string(converted) + "_" + f.stem().string();
    const Converted c = ConvertAll(src, name);
    CheckConsistent(c);
    ++converted;
  }
  std::printf("converted %d corpus scenes (%d invalid ones skipped)\n", converted, skipped);
  EXPECT_GT(converted, 90);
}

// The material extensions' test scenes (gltfWriter.h): one grid of spheres per extension, each
// sphere naming the property or texture it exercises.
#include <array>
#include <cmath>

#include <glm/geometric.hpp>

#include "gltfWriter.h"

namespace hdgltf::scenegen {

GltfWriter BuildSheenScene() {
  GltfWriter w;
  const int sphere = w.AddGeometry(MakeUvSphere(64, 32, 0.45f));
  struct Column {
    const char* name;
    nlohmann::json base, sheen;
    double metallic;
  };
  const Column columns[] = {{"base", {0.05, 0.08, 0.25, 1.0}, {0.0, 0.0, 0.0}, 0.0},
                            {"white", {0.05, 0.08, 0.25, 1.0}, {1.0, 1.0, 1.0}, 0.0},
                            {"pink", {0.05, 0.08, 0.25, 1.0}, {1.0, 0.3, 0.5}, 0.0},
                            {"gold", {1.0, 0.766, 0.336, 1.0}, {0.5, 0.6, 1.0}, 1.0}};
  for (int row = 0; row < 2; ++row) {
    const double sheenRoughness = row == 0 ? 0.3 : 0.8;
    for (int col = 0; col < 4; ++col) {
      const Column& c = columns[col];
      nlohmann::json material;
      material["name"] = std::string(c.name) + (row == 0 ? "_r030" : "_r080");
      material["pbrMetallicRoughness"] = {{"baseColorFactor", c.base}, {"metallicFactor", c.metallic}, {"roughnessFactor", 0.6}};
      material["extensions"]["KHR_materials_sheen"] = {{"sheenColorFactor", c.sheen}, {"sheenRoughnessFactor", sheenRoughness}};
      nlohmann::json node;
      node["name"] = std::string("sphere_") + c.name + "_" + std::to_string(row);
      node["mesh"] = w.AddMesh(sphere, w.AddMaterial(material));
      node["translation"] = {(col - 1.5) * 1.0, (0.5 - row) * 1.0, 0.0};
      w.AddRootNode(node);
    }
  }
  w.Json()["extensionsUsed"] = {"KHR_materials_sheen"};
  return w;
}

GltfWriter BuildSpecularGlossinessScene() {
  GltfWriter w;
  const int sphere = w.AddGeometry(MakeUvSphere(64, 32, 0.45f));
  // Checkers: diffuse (sRGB) orange / pale blue; specular-glossiness (sRGB RGB, linear A)
  // dull grey (glossiness 0.3) / bright gold (glossiness 0.9).
  const int diffuseTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {230, 120, 40, 255}, {150, 180, 230, 255}), "sg_diffuse"));
  const int sgTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {60, 60, 60, 77}, {255, 196, 100, 230}), "sg_specular_glossiness"));
  struct Sphere {
    const char* name;
    nlohmann::json sg;
  };
  const Sphere spheres[] = {
      {"plastic", {{"diffuseFactor", {0.8, 0.1, 0.1, 1.0}}, {"specularFactor", {0.04, 0.04, 0.04}}, {"glossinessFactor", 0.7}}},
      {"gold", {{"diffuseFactor", {0.0, 0.0, 0.0, 1.0}}, {"specularFactor", {1.0, 0.766, 0.336}}, {"glossinessFactor", 0.8}}},
      {"tinted", {{"diffuseFactor", {0.2, 0.3, 0.8, 1.0}}, {"specularFactor", {0.5, 0.3, 0.1}}, {"glossinessFactor", 0.5}}},
      {"rough", {{"diffuseFactor", {0.5, 0.5, 0.5, 1.0}}, {"specularFactor", {0.2, 0.2, 0.2}}, {"glossinessFactor", 0.1}}},
      {"diffuse_texture", {{"diffuseTexture", {{"index", diffuseTex}}}, {"specularFactor", {0.05, 0.05, 0.05}}, {"glossinessFactor", 0.6}}},
      {"sg_texture", {{"diffuseFactor", {0.3, 0.3, 0.3, 1.0}}, {"specularGlossinessTexture", {{"index", sgTex}}}}},
      {"both_textures", {{"diffuseTexture", {{"index", diffuseTex}}}, {"specularGlossinessTexture", {{"index", sgTex}}}}},
      {"both_scaled", {{"diffuseTexture", {{"index", diffuseTex}}}, {"diffuseFactor", {1.0, 1.0, 1.0, 1.0}},
                       {"specularGlossinessTexture", {{"index", sgTex}}}, {"specularFactor", {0.5, 0.5, 0.5}}, {"glossinessFactor", 0.8}}}};
  for (int k = 0; k < 8; ++k) {
    nlohmann::json material;
    material["name"] = spheres[k].name;
    material["extensions"]["KHR_materials_pbrSpecularGlossiness"] = spheres[k].sg;
    nlohmann::json node;
    node["name"] = std::string("sphere_") + spheres[k].name;
    node["mesh"] = w.AddMesh(sphere, w.AddMaterial(material));
    node["translation"] = {(k % 4 - 1.5) * 1.0, (0.5 - k / 4) * 1.0, 0.0};
    w.AddRootNode(node);
  }
  w.Json()["extensionsUsed"] = {"KHR_materials_pbrSpecularGlossiness"};
  w.Json()["extensionsRequired"] = {"KHR_materials_pbrSpecularGlossiness"};
  return w;
}

GltfWriter BuildIridescenceScene() {
  GltfWriter w;
  const int sphere = w.AddGeometry(MakeUvSphere(64, 32, 0.45f));
  // Checkers (linear): the strength texture's R 1 / 0; the thickness texture's G 0.2 / 0.8
  // (240 / 660 nm between a minimum of 100 and a maximum of 800).
  const int strengthTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {255, 0, 0, 255}, {0, 0, 0, 255}), "iridescence_strength"));
  const int thicknessTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {0, 51, 0, 255}, {0, 204, 0, 255}), "iridescence_thickness"));
  struct Sphere {
    const char* name;
    bool metal;
    nlohmann::json film;  // null: no film
  };
  const Sphere spheres[] = {
      {"dielectric", false, nullptr},
      {"film_1.3_400", false, {{"iridescenceFactor", 1.0}}},
      {"film_1.5_250", false, {{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.5}, {"iridescenceThicknessMaximum", 250.0}}},
      {"thickness_texture", false, {{"iridescenceFactor", 1.0}, {"iridescenceThicknessMinimum", 100.0}, {"iridescenceThicknessMaximum", 800.0},
                                    {"iridescenceThicknessTexture", {{"index", thicknessTex}}}}},
      {"metal", true, nullptr},
      {"metal_film_1.8_300", true, {{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.8}, {"iridescenceThicknessMaximum", 300.0}}},
      {"strength_texture", true, {{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.8}, {"iridescenceThicknessMaximum", 300.0},
                                  {"iridescenceTexture", {{"index", strengthTex}}}}},
      {"half_strength", true, {{"iridescenceFactor", 0.5}, {"iridescenceIor", 1.8}, {"iridescenceThicknessMaximum", 300.0}}}};
  for (int k = 0; k < 8; ++k) {
    const Sphere& s = spheres[k];
    nlohmann::json material;
    material["name"] = s.name;
    material["pbrMetallicRoughness"] = {{"baseColorFactor", s.metal ? nlohmann::json{0.9, 0.9, 0.9, 1.0} : nlohmann::json{0.05, 0.05, 0.08, 1.0}},
                                        {"metallicFactor", s.metal ? 1.0 : 0.0}, {"roughnessFactor", 0.25}};
    if (!s.film.is_null()) material["extensions"]["KHR_materials_iridescence"] = s.film;
    nlohmann::json node;
    node["name"] = std::string("sphere_") + s.name;
    node["mesh"] = w.AddMesh(sphere, w.AddMaterial(material));
    node["translation"] = {(k % 4 - 1.5) * 1.0, (0.5 - k / 4) * 1.0, 0.0};
    w.AddRootNode(node);
  }
  w.Json()["extensionsUsed"] = {"KHR_materials_iridescence"};
  return w;
}

GltfWriter BuildAnisotropyScene() {
  GltfWriter w;
  MeshData uv = MakeUvSphere(64, 32, 0.45f);
  const int sphere = w.AddGeometry(uv);
  // The same sphere with TANGENT along its meridians (dP/dv) rather than the u direction the
  // renderer derives from TEXCOORD_0.
  for (std::size_t i = 0; i < uv.normals.size(); ++i) {
    const glm::vec3 n = uv.normals[i];
    const float s = std::sqrt(n.x * n.x + n.z * n.z);
    const glm::vec3 t = s > 1e-6f ? glm::vec3(n.y * n.x / s, -s, n.y * n.z / s) : glm::vec3(1, 0, 0);
    uv.tangents.push_back(glm::vec4(t, 1.0f));
  }
  const int meridians = w.AddGeometry(uv);
  // Checkers (linear): directions +x / +y in the tangent frame at strength 1 (R, G; B), and
  // the direction +x at strength 1 / 0.
  const int directionTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {255, 128, 255, 255}, {128, 255, 255, 255}), "anisotropy_direction"));
  const int strengthTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {255, 128, 255, 255}, {255, 128, 0, 255}), "anisotropy_strength"));
  struct Sphere {
    const char* name;
    bool metal, tangents;
    nlohmann::json aniso;  // null: isotropic
  };
  const Sphere spheres[] = {
      {"metal", true, false, nullptr},
      {"strength_0.5", true, false, {{"anisotropyStrength", 0.5}}},
      {"strength_1.0", true, false, {{"anisotropyStrength", 1.0}}},
      {"rotation_90", true, false, {{"anisotropyStrength", 0.8}, {"anisotropyRotation", 1.5707963}}},
      {"direction_texture", true, false, {{"anisotropyStrength", 0.8}, {"anisotropyTexture", {{"index", directionTex}}}}},
      {"strength_texture", true, false, {{"anisotropyStrength", 0.8}, {"anisotropyTexture", {{"index", strengthTex}}}}},
      {"dielectric", false, false, {{"anisotropyStrength", 0.8}}},
      {"tangents", true, true, {{"anisotropyStrength", 0.8}}}};
  for (int k = 0; k < 8; ++k) {
    const Sphere& s = spheres[k];
    nlohmann::json material;
    material["name"] = s.name;
    material["pbrMetallicRoughness"] = {{"baseColorFactor", s.metal ? nlohmann::json{0.9, 0.9, 0.9, 1.0} : nlohmann::json{0.3, 0.05, 0.05, 1.0}},
                                        {"metallicFactor", s.metal ? 1.0 : 0.0}, {"roughnessFactor", 0.3}};
    if (!s.aniso.is_null()) material["extensions"]["KHR_materials_anisotropy"] = s.aniso;
    nlohmann::json node;
    node["name"] = std::string("sphere_") + s.name;
    node["mesh"] = w.AddMesh(s.tangents ? meridians : sphere, w.AddMaterial(material));
    node["translation"] = {(k % 4 - 1.5) * 1.0, (0.5 - k / 4) * 1.0, 0.0};
    w.AddRootNode(node);
  }
  w.Json()["extensionsUsed"] = {"KHR_materials_anisotropy"};
  return w;
}

GltfWriter BuildTransmissionScene() {
  GltfWriter w;
  const int sphere = w.AddGeometry(MakeUvSphere(64, 32, 0.45f));
  // The backdrop: an unlit checker (orange / blue, 16 cells) 1.5 behind the spheres, which
  // the transmissive ones show through them.
  const int backdropTex = w.AddTexture(w.AddImage(MakeChecker(256, 16, {255, 140, 20, 255}, {30, 90, 255, 255}), "backdrop"));
  nlohmann::json backdrop;
  backdrop["name"] = "backdrop";
  backdrop["pbrMetallicRoughness"] = {{"baseColorTexture", {{"index", backdropTex}}}};
  backdrop["extensions"]["KHR_materials_unlit"] = nlohmann::json::object();
  const int plane = w.AddGeometry(MakePlane(6.0f, 1.0f));
  w.AddRootNode({{"name", "backdrop"}, {"mesh", w.AddMesh(plane, w.AddMaterial(backdrop), "backdrop")}, {"translation", {0.0, 0.0, -1.5}},
                 {"rotation", {0.7071068, 0.0, 0.0, 0.7071068}}});
  // Checkers (linear): transmission R 1 / 0; thickness G 1 / 0.2.
  const int transmissionTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {255, 0, 0, 255}, {0, 0, 0, 255}), "transmission"));
  const int thicknessTex = w.AddTexture(w.AddImage(MakeChecker(64, 8, {0, 255, 0, 255}, {0, 51, 0, 255}), "thickness"));
  struct Sphere {
    const char* name;
    std::array<double, 4> base;
    double roughness;
    nlohmann::json transmission, volume, dispersion;  // null: absent
  };
  const nlohmann::json clear = {{"transmissionFactor", 1.0}};
  const nlohmann::json thick = {{"thicknessFactor", 0.9}};
  const Sphere spheres[] = {
      {"opaque", {1.0, 1.0, 1.0, 1.0}, 0.0, nullptr, nullptr, nullptr},
      {"clear", {1.0, 1.0, 1.0, 1.0}, 0.0, clear, nullptr, nullptr},
      {"rough_0.4", {1.0, 1.0, 1.0, 1.0}, 0.4, clear, nullptr, nullptr},
      {"transmission_texture", {1.0, 1.0, 1.0, 1.0}, 0.0, {{"transmissionFactor", 1.0}, {"transmissionTexture", {{"index", transmissionTex}}}},
       nullptr, nullptr},
      {"base_color_tint", {0.3, 0.9, 0.4, 1.0}, 0.0, clear, nullptr, nullptr},
      {"attenuation", {1.0, 1.0, 1.0, 1.0}, 0.0, clear,
       {{"thicknessFactor", 0.9}, {"attenuationColor", {0.9, 0.3, 0.2}}, {"attenuationDistance", 0.5}}, nullptr},
      {"thickness_texture", {1.0, 1.0, 1.0, 1.0}, 0.0, clear,
       {{"thicknessFactor", 0.9}, {"thicknessTexture", {{"index", thicknessTex}}}, {"attenuationColor", {0.3, 0.5, 0.9}}, {"attenuationDistance", 0.5}},
       nullptr},
      {"dispersion", {1.0, 1.0, 1.0, 1.0}, 0.0, clear, thick, {{"dispersion", 5.0}}}};
  for (int k = 0; k < 8; ++k) {
    const Sphere& s = spheres[k];
    nlohmann::json material;
    material["name"] = s.name;
    material["pbrMetallicRoughness"] = {{"baseColorFactor", {s.base[0], s.base[1], s.base[2], s.base[3]}}, {"metallicFactor", 0.0},
                                        {"roughnessFactor", s.roughness}};
    if (!s.transmission.is_null()) material["extensions"]["KHR_materials_transmission"] = s.transmission;
    if (!s.volume.is_null()) material["extensions"]["KHR_materials_volume"] = s.volume;
    if (!s.dispersion.is_null()) material["extensions"]["KHR_materials_dispersion"] = s.dispersion;
    nlohmann::json node;
    node["name"] = std::string("sphere_") + s.name;
    node["mesh"] = w.AddMesh(sphere, w.AddMaterial(material));
    node["translation"] = {(k % 4 - 1.5) * 1.0, (0.5 - k / 4) * 1.0, 0.0};
    w.AddRootNode(node);
  }
  w.Json()["extensionsUsed"] = {"KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_dispersion", "KHR_materials_unlit"};
  return w;
}

GltfWriter BuildExtensionSheetScene() {
  using json = nlohmann::json;
  GltfWriter w;
  const int sphere = w.AddGeometry(MakeUvSphere(64, 32, 0.42f));
  // A grey / white checker behind the spheres (unlit), which the transmissive ones show.
  const int backdropTex = w.AddTexture(w.AddImage(MakeChecker(256, 24, {200, 200, 200, 255}, {90, 90, 90, 255}), "backdrop"));
  json backdrop = {{"name", "backdrop"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", backdropTex}}}}}};
  backdrop["extensions"]["KHR_materials_unlit"] = json::object();
  w.AddRootNode({{"name", "backdrop"}, {"mesh", w.AddMesh(w.AddGeometry(MakePlane(8.0f, 1.0f)), w.AddMaterial(backdrop), "backdrop")},
                 {"translation", {0.0, 0.0, -1.2}}, {"rotation", {0.7071068, 0.0, 0.0, 0.7071068}}});
  auto pbr = [](std::array<double, 3> c, double metallic, double roughness) {
    return json{{"baseColorFactor", {c[0], c[1], c[2], 1.0}}, {"metallicFactor", metallic}, {"roughnessFactor", roughness}};
  };
  struct Sphere {
    const char* name;
    json material;
  };
  auto with = [&](const char* ext, json body, json base) {
    json m = {{"pbrMetallicRoughness", std::move(base)}};
    m["extensions"][ext] = std::move(body);
    return m;
  };
  const Sphere spheres[] = {
      {"KHR_materials_clearcoat", with("KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}, {"clearcoatRoughnessFactor", 0.05}}, pbr({0.6, 0.05, 0.05}, 0.0, 0.7))},
      {"KHR_materials_specular", with("KHR_materials_specular", {{"specularColorFactor", {8.0, 4.0, 1.0}}}, pbr({0.05, 0.05, 0.1}, 0.0, 0.3))},
      {"KHR_materials_ior", with("KHR_materials_ior", {{"ior", 2.4}}, pbr({0.05, 0.2, 0.1}, 0.0, 0.15))},
      {"KHR_materials_sheen", with("KHR_materials_sheen", {{"sheenColorFactor", {1.0, 0.6, 0.8}}, {"sheenRoughnessFactor", 0.4}}, pbr({0.1, 0.05, 0.2}, 0.0, 0.8))},
      {"KHR_materials_iridescence", with("KHR_materials_iridescence", {{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.8}, {"iridescenceThicknessMaximum", 300.0}},
                                         pbr({0.9, 0.9, 0.9}, 1.0, 0.2))},
      {"KHR_materials_anisotropy", with("KHR_materials_anisotropy", {{"anisotropyStrength", 0.8}}, pbr({0.9, 0.9, 0.9}, 1.0, 0.3))},
      {"KHR_materials_transmission", with("KHR_materials_transmission", {{"transmissionFactor", 1.0}}, pbr({1.0, 1.0, 1.0}, 0.0, 0.1))},
      {"KHR_materials_volume", [&] {
         json m = with("KHR_materials_transmission", {{"transmissionFactor", 1.0}}, pbr({1.0, 1.0, 1.0}, 0.0, 0.0));
         m["extensions"]["KHR_materials_volume"] = {{"thicknessFactor", 0.8}, {"attenuationColor", {0.3, 0.6, 0.9}}, {"attenuationDistance", 0.4}};
         return m;
       }()},
      {"KHR_materials_dispersion", [&] {
         json m = with("KHR_materials_transmission", {{"transmissionFactor", 1.0}}, pbr({1.0, 1.0, 1.0}, 0.0, 0.0));
         m["extensions"]["KHR_materials_volume"] = {{"thicknessFactor", 0.8}};
         m["extensions"]["KHR_materials_dispersion"] = {{"dispersion", 8.0}};
         return m;
       }()},
      {"KHR_materials_pbrSpecularGlossiness",
       {{"extensions", {{"KHR_materials_pbrSpecularGlossiness", {{"diffuseFactor", {0.05, 0.05, 0.05, 1.0}}, {"specularFactor", {1.0, 0.77, 0.34}},
                                                                 {"glossinessFactor", 0.75}}}}}}},
      {"KHR_materials_emissive_strength", [&] {
         json m = with("KHR_materials_emissive_strength", {{"emissiveStrength", 1.5}}, pbr({0.1, 0.1, 0.1}, 0.0, 0.5));
         m["emissiveFactor"] = {0.2, 0.6, 1.0};
         return m;
       }()},
      {"KHR_materials_unlit", with("KHR_materials_unlit", json::object(), pbr({0.95, 0.55, 0.1}, 0.0, 1.0))}};
  // KHR_materials_variants: the last sphere's "red" variant (selected with --variant red).
  const int red = w.AddMaterial({{"name", "variant red"}, {"pbrMetallicRoughness", pbr({0.8, 0.05, 0.05}, 0.0, 0.4)}});
  w.Json()["extensions"]["KHR_materials_variants"] = {{"variants", {{{"name", "red"}}}}};
  const int n = int(sizeof spheres / sizeof spheres[0]);
  for (int k = 0; k < n; ++k) {
    json material = spheres[k].material;
    material["name"] = spheres[k].name;
    const int mesh = w.AddMesh(sphere, w.AddMaterial(material), spheres[k].name);
    if (k == n - 1) {
      w.Json()["meshes"][std::size_t(mesh)]["primitives"][0]["extensions"]["KHR_materials_variants"]["mappings"] = {{{"material", red}, {"variants", {0}}}};
    }
    w.AddRootNode({{"name", std::string("sphere_") + spheres[k].name}, {"mesh", mesh}, {"translation", {(k % 6 - 2.5) * 1.0, (0.5 - k / 6) * 1.0, 0.0}}});
  }
  const int light = w.AddLight({{"type", "directional"}, {"intensity", 2.0}, {"color", {1.0, 1.0, 1.0}}});
  w.AddRootNode({{"name", "key"}, {"extensions", {{"KHR_lights_punctual", {{"light", light}}}}}, {"rotation", {-0.2705981, 0.2705981, 0.0, 0.9238795}}});
  w.Json()["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_materials_specular", "KHR_materials_ior", "KHR_materials_sheen",
                                "KHR_materials_iridescence", "KHR_materials_anisotropy", "KHR_materials_transmission", "KHR_materials_volume",
                                "KHR_materials_dispersion", "KHR_materials_pbrSpecularGlossiness", "KHR_materials_emissive_strength",
                                "KHR_materials_unlit", "KHR_materials_variants", "KHR_lights_punctual"};
  return w;
}

}  // namespace hdgltf::scenegen

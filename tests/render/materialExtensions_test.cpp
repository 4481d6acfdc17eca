// The material extensions as render tests on generated scenes (materialScene.h): each
// extension's inputs given by texture must render as the same values given by factor, and
// differently from a plausible mis-mapping (channel, color space) or from the extension
// ignored. The exact-integral tests (exactIbl_test.cpp) measure their lighting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "materialScene.h"

using namespace hdgltf;
using namespace hdgltf::test;
using namespace hdgltf::test::material;
using nlohmann::json;

TEST(Material, SheenLayerFactorsTexturesAndItsTableOnlyWhenUsed) {
  auto sheen = [](json body) { return Dielectric(Ext("KHR_materials_sheen", std::move(body))); };
  Scene none;
  none.material = Dielectric();
  Scene zero;  // a sheen color of zero disables the layer
  zero.material = sheen({{"sheenColorFactor", {0.0, 0.0, 0.0}}, {"sheenRoughnessFactor", 0.5}});
  Scene full;
  full.material = sheen({{"sheenColorFactor", {1.0, 1.0, 1.0}}, {"sheenRoughnessFactor", 1.0}});
  const Image n = Render(none), z = Render(zero), f = Render(full);
  EXPECT_LT(MaxDiff(n, z), 1e-6);
  EXPECT_GT(MeanDiff(n, f), kDiffer);
  // The table is computed and uploaded only for a program that has the layer.
  EXPECT_EQ(n.sheenTableUploads, 0);
  EXPECT_EQ(z.sheenTableUploads, 0);
  EXPECT_EQ(f.sheenTableUploads, 1);
  // The quad tilted 70 degrees away from the view, where the sheen shows.
  const json tilt = {{"rotation", {0.5735764, 0.0, 0.0, 0.8191520}}};
  // The roughness matters.
  Scene smooth, rough;
  smooth.node = rough.node = tilt;
  smooth.material = sheen({{"sheenColorFactor", {1.0, 1.0, 1.0}}, {"sheenRoughnessFactor", 0.3}});
  rough.material = sheen({{"sheenColorFactor", {1.0, 1.0, 1.0}}, {"sheenRoughnessFactor", 1.0}});
  EXPECT_GT(MeanDiff(Render(smooth), Render(rough)), kSame / 2);

  // Color = factor x texture.rgb (sRGB), roughness = factor x texture.a (raw, not G).
  const int byte = LinearToSrgbByte(0.3);
  const double lin = SrgbToLinear(byte / 255.0), raw = byte / 255.0;
  Scene tex;
  tex.node = tilt;
  tex.images = {Solid(byte, byte, 255, 128)};
  tex.material = sheen({{"sheenColorFactor", {1.0, 0.5, 1.0}}, {"sheenColorTexture", TexIndex(0)},
                        {"sheenRoughnessFactor", 0.9}, {"sheenRoughnessTexture", TexIndex(0)}});
  Scene factors;
  factors.node = tilt;
  factors.material = sheen({{"sheenColorFactor", {lin, 0.5 * lin, 1.0}}, {"sheenRoughnessFactor", 0.9 * 128 / 255.0}});
  Scene rawColor;
  rawColor.node = tilt;
  rawColor.material = sheen({{"sheenColorFactor", {raw, 0.5 * raw, 1.0}}, {"sheenRoughnessFactor", 0.9 * 128 / 255.0}});
  Scene roughFromG;
  roughFromG.node = tilt;
  roughFromG.material = sheen({{"sheenColorFactor", {lin, 0.5 * lin, 1.0}}, {"sheenRoughnessFactor", 0.9 * byte / 255.0}});
  const Image t = Render(tex);
  const double same = MeanDiff(t, Render(factors)), rawDiff = MeanDiff(t, Render(rawColor)), gDiff = MeanDiff(t, Render(roughFromG));
  std::printf("sheen texture vs factors %.2e, vs raw color %.2e, vs roughness from G %.2e\n", same, rawDiff, gDiff);
  EXPECT_LT(same, kSame / 4);
  EXPECT_GT(rawDiff, 4 * same);
  EXPECT_GT(gDiff, 4 * same);
  EXPECT_GT(rawDiff, kSame / 4);
  EXPECT_GT(gDiff, kSame / 4);
}

// KHR_materials_pbrSpecularGlossiness: c_diff = diffuse (1 - max(F0)), F0 = specular (x the
// texture's sRGB RGB), roughness = 1 - glossiness (x its linear A), on the dielectric of the
// metallic-roughness BRDF. It must render as the metallic-roughness material with
// KHR_materials_specular that spells those inputs out (F0 = 0.04 x specularColor).
TEST(Material, SpecularGlossinessIsTheDielectricItSpellsOut) {
  auto specGloss = [](json body) { return Ext("KHR_materials_pbrSpecularGlossiness", std::move(body)); };
  auto spelledOut = [](glm::vec3 base, double alpha, double roughness, glm::vec3 f0) {
    return Pbr({{"baseColorFactor", {base.r, base.g, base.b, alpha}}, {"metallicFactor", 0.0}, {"roughnessFactor", roughness}},
               Ext("KHR_materials_specular", {{"specularFactor", 1.0}, {"specularColorFactor", {f0.r / 0.04, f0.g / 0.04, f0.b / 0.04}}}));
  };
  // Factors only.
  const glm::vec3 diffuse(0.6f, 0.3f, 0.2f), f0(0.3f, 0.2f, 0.1f);
  Scene sgf, mr, noKeep, glossAsRough, ignored;
  sgf.material = specGloss({{"diffuseFactor", {0.6, 0.3, 0.2, 1.0}}, {"specularFactor", {0.3, 0.2, 0.1}}, {"glossinessFactor", 0.6}});
  mr.material = spelledOut(diffuse * 0.7f, 1.0, 0.4, f0);
  noKeep.material = spelledOut(diffuse, 1.0, 0.4, f0);        // c_diff without 1 - max(F0)
  glossAsRough.material = spelledOut(diffuse * 0.7f, 1.0, 0.6, f0);  // glossiness read as roughness
  ignored.material = json::object();                           // the extension ignored: default material
  const Image s = Render(sgf);
  const double same = MaxDiff(s, Render(mr)), keep = MeanDiff(s, Render(noKeep)), gloss = MeanDiff(s, Render(glossAsRough)),
               none = MeanDiff(s, Render(ignored));
  std::printf("spec-gloss factors vs spelled out: max %.2e; vs no 1-max(F0) %.2e, glossiness as roughness %.2e, ignored %.2e\n", same, keep,
              gloss, none);
  EXPECT_LT(same, 1e-5);
  EXPECT_GT(keep, kDiffer);
  EXPECT_GT(gloss, kSame);
  EXPECT_GT(none, kDiffer);

  // Textures: diffuse RGBA (sRGB), specular-glossiness RGB (sRGB) and A (linear).
  const int d = LinearToSrgbByte(0.5), r = LinearToSrgbByte(0.25), g = LinearToSrgbByte(0.5), b = LinearToSrgbByte(0.1), a = 200;
  auto lin = [](int byte) { return float(SrgbToLinear(byte / 255.0)); };
  Scene tex;
  tex.images = {Solid(d, d, d, 255), Solid(r, g, b, a)};
  tex.material = specGloss({{"diffuseFactor", {1.0, 1.0, 0.5, 1.0}}, {"diffuseTexture", TexIndex(0)}, {"specularFactor", {1.0, 0.5, 1.0}},
                            {"glossinessFactor", 0.9}, {"specularGlossinessTexture", TexIndex(1)}});
  const glm::vec3 texF0 = glm::vec3(1.0f, 0.5f, 1.0f) * glm::vec3(lin(r), lin(g), lin(b));
  const float texKeep = 1.0f - std::max(texF0.r, std::max(texF0.g, texF0.b));
  const glm::vec3 texDiffuse = glm::vec3(1.0f, 1.0f, 0.5f) * lin(d);
  const double texRough = 1.0 - 0.9 * a / 255.0;
  Scene factors, rawF0, keepOfFactor;
  factors.material = spelledOut(texDiffuse * texKeep, 1.0, texRough, texF0);
  const glm::vec3 rawSpec = glm::vec3(1.0f, 0.5f, 1.0f) * glm::vec3(r, g, b) / 255.0f;
  rawF0.material = spelledOut(texDiffuse * (1.0f - std::max(rawSpec.r, std::max(rawSpec.g, rawSpec.b))), 1.0, texRough, rawSpec);
  keepOfFactor.material = spelledOut(texDiffuse * 0.0f, 1.0, texRough, texF0);  // 1 - max(specularFactor) alone
  const Image t = Render(tex);
  const double tSame = MeanDiff(t, Render(factors)), tRaw = MeanDiff(t, Render(rawF0)), tKeep = MeanDiff(t, Render(keepOfFactor));
  std::printf("spec-gloss textures vs factors %.2e; vs raw specular %.2e, vs 1 - max(specularFactor) %.2e\n", tSame, tRaw, tKeep);
  EXPECT_LT(tSame, kSame / 4);
  EXPECT_GT(tRaw, 4 * tSame);
  EXPECT_GT(tRaw, kSame / 4);
  EXPECT_GT(tKeep, kDiffer);
}

// KHR_materials_iridescence: strength = factor x texture.R, thickness = mix(minimum, maximum,
// texture.G) or the maximum without it (both textures linear), the film's IOR; a strength or
// a thickness of zero is no film. Over a metal (the film replaces its whole Fresnel) and a
// dielectric (its specular and the diffuse's Fresnel loss).
TEST(Material, IridescenceFilmFactorsTexturesAndOnlyWhenUsed) {
  auto metal = [](json extra = json::object()) {
    return Pbr({{"baseColorFactor", {0.7, 0.7, 0.7, 1}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.4}}, std::move(extra));
  };
  auto film = [](json body) { return Ext("KHR_materials_iridescence", std::move(body)); };
  Scene none, zero, thin, full;
  none.material = metal();
  zero.material = metal(film({{"iridescenceFactor", 0.0}, {"iridescenceIor", 1.8}}));
  thin.material = metal(film({{"iridescenceFactor", 1.0}, {"iridescenceThicknessMaximum", 0.0}}));
  full.material = metal(film({{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.8}, {"iridescenceThicknessMaximum", 300.0}}));
  const Image n = Render(none), f = Render(full);
  const double zeroDiff = MaxDiff(n, Render(zero)), thinDiff = MaxDiff(n, Render(thin)), filmDiff = MeanDiff(n, f);
  std::printf("iridescence: strength 0 %.2e, thickness 0 %.2e, a film %.2e\n", zeroDiff, thinDiff, filmDiff);
  EXPECT_LT(zeroDiff, 1e-6);
  EXPECT_LT(thinDiff, 1e-5);
  EXPECT_GT(filmDiff, kDiffer);
  // The film's IOR matters, and so does the base under it.
  Scene lowIor;
  lowIor.material = metal(film({{"iridescenceFactor", 1.0}, {"iridescenceIor", 1.3}, {"iridescenceThicknessMaximum", 300.0}}));
  EXPECT_GT(MeanDiff(f, Render(lowIor)), kDiffer);
  Scene plastic, plasticFilm;
  plastic.material = Dielectric();
  plasticFilm.material = Dielectric(film({{"iridescenceFactor", 1.0}, {"iridescenceThicknessMaximum", 250.0}}));
  const double dielectricDiff = MeanDiff(Render(plastic), Render(plasticFilm));
  std::printf("iridescence over a dielectric %.2e\n", dielectricDiff);
  EXPECT_GT(dielectricDiff, kSame);

  // Strength = factor x texture.R (not G); thickness from texture.G (not R, not sRGB).
  const sg::Rgba8Image texel = Solid(128, 64, 255, 200);
  const double strength = 128 / 255.0, g = 64 / 255.0;
  auto thickness = [](double t) { return 100.0 + (600.0 - 100.0) * t; };
  Scene tex, factors, strengthFromG, thicknessFromR, thicknessSrgb;
  tex.images = {texel};
  tex.material = metal(film({{"iridescenceFactor", 1.0}, {"iridescenceTexture", TexIndex(0)}, {"iridescenceIor", 1.8},
                             {"iridescenceThicknessMinimum", 100.0}, {"iridescenceThicknessMaximum", 600.0},
                             {"iridescenceThicknessTexture", TexIndex(0)}}));
  auto spelled = [&](double s, double t) {
    return metal(film({{"iridescenceFactor", s}, {"iridescenceIor", 1.8}, {"iridescenceThicknessMaximum", t}}));
  };
  factors.material = spelled(strength, thickness(g));
  strengthFromG.material = spelled(g, thickness(g));
  thicknessFromR.material = spelled(strength, thickness(strength));
  thicknessSrgb.material = spelled(strength, thickness(SrgbToLinear(g)));
  const Image t = Render(tex);
  const double same = MeanDiff(t, Render(factors)), sG = MeanDiff(t, Render(strengthFromG)), tR = MeanDiff(t, Render(thicknessFromR)),
               tS = MeanDiff(t, Render(thicknessSrgb));
  std::printf("iridescence textures vs factors %.2e; strength from G %.2e, thickness from R %.2e, thickness sRGB %.2e\n", same, sG, tR, tS);
  EXPECT_LT(same, kSame / 4);
  for (double d : {sG, tR, tS}) {
    EXPECT_GT(d, 4 * same);
    EXPECT_GT(d, kSame);
  }
}

// KHR_materials_anisotropy: strength = anisotropyStrength x texture.B; the direction at
// anisotropyRotation from the tangent toward the bitangent, plus the texture's direction
// (2 rg - 1, linear) in that frame; the frame is TANGENT's, or without it the one the UVs
// give (t = dP/du, b = the image's up). Over a metal under one light.
TEST(Material, AnisotropyLobeFactorsTexturesAndTheTangentFrame) {
  auto metal = [](json extra = json::object()) {
    return Pbr({{"baseColorFactor", {0.8, 0.8, 0.8, 1}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.3}}, std::move(extra));
  };
  auto aniso = [](json body) { return Ext("KHR_materials_anisotropy", std::move(body)); };
  Scene none, zero, strong, turned;
  none.material = metal();
  zero.material = metal(aniso({{"anisotropyStrength", 0.0}, {"anisotropyRotation", 1.0}}));
  strong.material = metal(aniso({{"anisotropyStrength", 0.8}}));
  turned.material = metal(aniso({{"anisotropyStrength", 0.8}, {"anisotropyRotation", 1.5707963}}));
  const Image n = Render(none), s = Render(strong), t = Render(turned);
  const double zeroDiff = MaxDiff(n, Render(zero)), strongDiff = MeanDiff(n, s), turnDiff = MeanDiff(s, t);
  std::printf("anisotropy: strength 0 %.2e, strength 0.8 %.2e, rotated 90 degrees %.2e\n", zeroDiff, strongDiff, turnDiff);
  EXPECT_LT(zeroDiff, 1e-6);
  EXPECT_GT(strongDiff, kDiffer);
  EXPECT_GT(turnDiff, kDiffer / 2);

  // TANGENT along +y is the derived frame (t = +x) turned by 90 degrees; without it (the
  // attribute ignored) the lobe would lie along +x.
  Scene tangent;
  tangent.mesh.tangents.assign(4, {0.0f, 1.0f, 0.0f, 1.0f});
  tangent.material = metal(aniso({{"anisotropyStrength", 0.8}}));
  const double tangentSame = MeanDiff(Render(tangent), t);
  std::printf("anisotropy: TANGENT +y vs rotation 90 degrees %.2e\n", tangentSame);
  EXPECT_LT(tangentSame, kSame / 4);

  // The texture: direction (2 rg - 1) rotated by anisotropyRotation, strength x B (not R).
  const int r = 204, g = 230, b = 128;
  const double angle = std::atan2(2.0 * g / 255.0 - 1.0, 2.0 * r / 255.0 - 1.0), strength = 0.9 * b / 255.0;
  Scene tex, factors, unsignedDirection, strengthFromR;
  tex.images = {Solid(r, g, b)};
  tex.material = metal(aniso({{"anisotropyStrength", 0.9}, {"anisotropyRotation", 0.3}, {"anisotropyTexture", TexIndex(0)}}));
  factors.material = metal(aniso({{"anisotropyStrength", strength}, {"anisotropyRotation", angle + 0.3}}));
  unsignedDirection.material = metal(aniso({{"anisotropyStrength", strength}, {"anisotropyRotation", std::atan2(double(g), double(r)) + 0.3}}));
  strengthFromR.material = metal(aniso({{"anisotropyStrength", 0.9 * r / 255.0}, {"anisotropyRotation", angle + 0.3}}));
  const Image ti = Render(tex);
  const double same = MeanDiff(ti, Render(factors)), dir = MeanDiff(ti, Render(unsignedDirection)), str = MeanDiff(ti, Render(strengthFromR));
  std::printf("anisotropy texture vs factors %.2e; direction not remapped %.2e, strength from R %.2e\n", same, dir, str);
  EXPECT_LT(same, kSame / 4);
  for (double d : {dir, str}) {
    EXPECT_GT(d, 4 * same);
    EXPECT_GT(d, kSame / 2);
  }
}

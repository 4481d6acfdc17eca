// The material extensions as render tests on generated scenes (materialScene.h): each
// extension's inputs given by texture must render as the same values given by factor, and
// differently from a plausible mis-mapping (channel, color space) or from the extension
// ignored. The exact-integral tests (exactIbl_test.cpp) measure their lighting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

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

// KHR_materials_transmission / _volume / _dispersion over an unlit backdrop: a transmissive
// quad shows what lies behind it (tinted by its base color, less its Fresnel reflection),
// transmission = factor x texture.R and thickness = factor x texture.G (linear); a volume
// attenuates by Beer-Lambert, refracts a tilted view through its thickness (far less at IOR 1),
// and disperses the channels.
namespace {
json Glass(json transmission, json extra = json::object(), double roughness = 0.0, std::array<double, 3> base = {1, 1, 1}) {
  extra["extensions"]["KHR_materials_transmission"] = std::move(transmission);
  return Pbr({{"baseColorFactor", {base[0], base[1], base[2], 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", roughness}}, extra);
}
json Clear() { return json{{"transmissionFactor", 1.0}}; }
json Volume(json body) { return Ext("KHR_materials_volume", std::move(body)); }
// The mean of the 8 x 8 pixels at the centre.
glm::dvec3 Centre(const Image& im) {
  glm::dvec3 sum(0.0);
  for (int y = kSize / 2 - 4; y < kSize / 2 + 4; ++y) {
    for (int x = kSize / 2 - 4; x < kSize / 2 + 4; ++x) sum += glm::dvec3(im.At(x, y));
  }
  return sum / 64.0;
}
Scene OverBackdrop(json material, glm::vec3 backdrop = glm::vec3(1.0f, 0.55f, 0.1f)) {
  Scene s;
  s.material = std::move(material);
  s.backdrop = true;
  s.backdropColor = backdrop;
  s.node = {{"scale", {0.6, 0.6, 1.0}}};
  return s;
}
}  // namespace

TEST(Material, TransmissionShowsTheSceneBehindThroughFactorsTexturesAndVolumes) {
  const glm::vec3 orange(1.0f, 0.55f, 0.1f);
  const Image opaque = Render(OverBackdrop(Dielectric())), glass = Render(OverBackdrop(Glass(Clear())));
  const glm::dvec3 o = Centre(opaque), g = Centre(glass);
  std::printf("transmission: opaque centre (%.3f %.3f %.3f), clear glass (%.3f %.3f %.3f)\n", o.x, o.y, o.z, g.x, g.y, g.z);
  // Clear glass passes about 1 - F0 = 0.96 of the backdrop (plus a faint reflection); the
  // opaque dielectric is grey.
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(g[c], 0.96 * orange[c], 0.04) << c;
  }
  EXPECT_GT(o.z, 0.5 * o.x);  // grey (the sky tints it blue), not orange
  EXPECT_EQ(opaque.transmissionCaptures, 0.0);
  EXPECT_EQ(glass.transmissionCaptures, 1.0);
  // The base color tints what passes; transmission 0.5 keeps half the diffuse base.
  const glm::dvec3 tinted = Centre(Render(OverBackdrop(Glass(Clear(), json::object(), 0.0, {0.2, 1.0, 0.2}))));
  EXPECT_NEAR(tinted.x / g.x, 0.2, 0.05);
  EXPECT_NEAR(tinted.y / g.y, 1.0, 0.05);
  const glm::dvec3 half = Centre(Render(OverBackdrop(Glass({{"transmissionFactor", 0.5}})))),
                   whiteGlass = Centre(Render(OverBackdrop(Glass({{"transmissionFactor", 0.0}}))));
  std::printf("transmission: tinted (%.3f %.3f %.3f), half (%.3f %.3f %.3f)\n", tinted.x, tinted.y, tinted.z, half.x, half.y, half.z);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(half[c], 0.5 * (g[c] + whiteGlass[c]), 0.01) << c;

  // transmission = factor x texture.R, thickness = factor x texture.G: the texture renders as
  // its factors, and not as the other channel or as sRGB.
  const sg::Rgba8Image texel = Solid(128, 64, 255);
  const double r = 128 / 255.0, gch = 64 / 255.0;
  Scene tex = OverBackdrop(Glass({{"transmissionFactor", 1.0}, {"transmissionTexture", TexIndex(0)}}));
  tex.images = {texel};
  const Image t = Render(tex);
  const double same = MeanDiff(t, Render(OverBackdrop(Glass({{"transmissionFactor", r}})))),
               fromG = MeanDiff(t, Render(OverBackdrop(Glass({{"transmissionFactor", gch}})))),
               srgb = MeanDiff(t, Render(OverBackdrop(Glass({{"transmissionFactor", SrgbToLinear(r)}}))));
  std::printf("transmission texture vs factor %.2e; from G %.2e, sRGB %.2e\n", same, fromG, srgb);
  EXPECT_LT(same, kSame / 4);
  EXPECT_GT(fromG, 4 * same);
  EXPECT_GT(srgb, 4 * same);
  EXPECT_GT(fromG, kSame);
  EXPECT_GT(srgb, kSame);

  // Beer-Lambert: through thickness 0.5 (the node's units, at normal incidence) with an
  // attenuation distance of 0.5, the transmitted light keeps attenuationColor.
  const json attenuated = Volume({{"thicknessFactor", 0.5}, {"attenuationColor", {1.0, 0.5, 0.25}}, {"attenuationDistance", 0.5}});
  const glm::vec3 white(1.0f);
  const glm::dvec3 thin = Centre(Render(OverBackdrop(Glass(Clear()), white))), att = Centre(Render(OverBackdrop(Glass(Clear(), attenuated), white)));
  std::printf("volume: thin (%.3f %.3f %.3f), attenuated (%.3f %.3f %.3f)\n", thin.x, thin.y, thin.z, att.x, att.y, att.z);
  EXPECT_NEAR(att.x / thin.x, 1.0, 0.03);
  EXPECT_NEAR(att.y / thin.y, 0.5, 0.04);
  EXPECT_NEAR(att.z / thin.z, 0.25, 0.04);
  Scene thickTex = OverBackdrop(Glass(Clear(), Volume({{"thicknessFactor", 1.0}, {"thicknessTexture", TexIndex(0)},
                                                         {"attenuationColor", {1.0, 0.5, 0.25}}, {"attenuationDistance", 0.5}})), white);
  thickTex.images = {texel};
  const Image tt = Render(thickTex);
  auto thickness = [&](double d) {
    return Render(OverBackdrop(Glass(Clear(), Volume({{"thicknessFactor", d}, {"attenuationColor", {1.0, 0.5, 0.25}}, {"attenuationDistance", 0.5}})), white));
  };
  const double thickSame = MeanDiff(tt, thickness(gch)), thickFromR = MeanDiff(tt, thickness(r));
  std::printf("thickness texture vs factor %.2e; from R %.2e\n", thickSame, thickFromR);
  EXPECT_LT(thickSame, kSame / 4);
  EXPECT_GT(thickFromR, 4 * thickSame);
  EXPECT_GT(thickFromR, kSame);

  // Refraction: a quad turned 35 degrees about Y over a checker backdrop. A volume shifts the
  // backdrop by its refracted path, not at IOR 1 (the ray goes straight through), and
  // dispersion separates the channels.
  sg::Rgba8Image checker = sg::MakeChecker(64, 8, {255, 255, 255, 255}, {0, 0, 0, 255});
  auto tilted = [&](json material) {
    Scene s = OverBackdrop(std::move(material), white);
    s.images = {checker};
    s.backdropImage = 0;
    s.node = {{"scale", {0.6, 0.6, 1.0}}, {"rotation", {0.0, 0.3007058, 0.0, 0.9537170}}};
    s.light = false;
    return Render(s);
  };
  auto volume = [](double ior, double dispersion) {
    json e = Volume({{"thicknessFactor", 1.0}});
    e["extensions"]["KHR_materials_ior"] = {{"ior", ior}};
    if (dispersion > 0.0) e["extensions"]["KHR_materials_dispersion"] = {{"dispersion", dispersion}};
    return e;
  };
  auto ior = [](double v) { return Ext("KHR_materials_ior", {{"ior", v}}); };
  const Image thinIor1 = tilted(Glass(Clear(), ior(1.0))), straight = tilted(Glass(Clear(), volume(1.0, 0.0)));
  const Image refracted = tilted(Glass(Clear(), volume(1.5, 0.0))), dispersed = tilted(Glass(Clear(), volume(1.5, 10.0)));
  const double straightDiff = MeanDiff(thinIor1, straight), refractDiff = MeanDiff(straight, refracted),
               dispersionDiff = MeanDiff(refracted, dispersed);
  std::printf("refraction: IOR 1 volume vs thin %.2e; IOR 1.5 vs IOR 1 volume %.2e; dispersion 10 %.2e\n", straightDiff, refractDiff, dispersionDiff);
  // (At IOR 1 the path runs along the view ray, which under this orthographic camera still
  // leans by the pixel's offset over the camera distance: a shift, not none.)
  EXPECT_GT(refractDiff, straightDiff);
  EXPECT_GT(refractDiff, 2 * kDiffer);
  EXPECT_GT(dispersionDiff, kSame);
  // Rough transmission blurs the checker behind: less contrast at the centre.
  auto contrast = [](const Image& im) {
    double lo = 1e9, hi = -1e9;
    for (int y = kSize / 2 - 6; y < kSize / 2 + 6; ++y) {
      for (int x = kSize / 2 - 6; x < kSize / 2 + 6; ++x) lo = std::min(lo, double(im.At(x, y).g)), hi = std::max(hi, double(im.At(x, y).g));
    }
    return hi - lo;
  };
  const double sharp = contrast(thinIor1), blurred = contrast(tilted(Glass(Clear(), ior(1.0), 0.6)));
  std::printf("rough transmission: contrast %.3f smooth, %.3f at roughness 0.6\n", sharp, blurred);
  EXPECT_LT(blurred, 0.5 * sharp);
}

TEST(Material, TransmissionPassRunsOnlyWhenADrawTransmits) {
  // A transmission of 0 is no transmission: the same pixels, no capture of the scene behind.
  const Image none = Render(OverBackdrop(Dielectric())), zero = Render(OverBackdrop(Dielectric(Ext("KHR_materials_transmission", {{"transmissionFactor", 0.0}}))));
  EXPECT_LT(MaxDiff(none, zero), 1e-6);
  EXPECT_EQ(none.transmissionCaptures, 0.0);
  EXPECT_EQ(zero.transmissionCaptures, 0.0);
  // A volume without transmission changes nothing either (the extension acts through it).
  const Image volumeOnly = Render(OverBackdrop(Dielectric(Ext("KHR_materials_volume", {{"thicknessFactor", 1.0}, {"attenuationColor", {1.0, 0.2, 0.2}}}))));
  EXPECT_LT(MaxDiff(none, volumeOnly), 1e-6);
  EXPECT_EQ(volumeOnly.transmissionCaptures, 0.0);
  // With MSAA a transmissive draw still takes one capture per frame.
  const Image msaa = Render(OverBackdrop(Glass(Clear())), 4);
  EXPECT_EQ(msaa.transmissionCaptures, 1.0);
}

// The reference mode traces a volume through its mesh (volumeTraceGlsl.cpp): the hierarchy is
// built for a volume's draw in the reference mode only, and the traced image departs from the
// screen-space model's (the fast path's, and the reference's with tracing off): a glass ball
// in the default sky over ground turns the sky over, which no screen-space shift does.
TEST(Material, ReferenceModeTracesOnlyVolumes) {
  Scene solid;
  solid.material = Glass(Clear(), Volume({{"thicknessFactor", 1.6}}));
  solid.mesh = sg::MakeUvSphere(64, 32, 0.8f);
  solid.light = false;
  Scene thin = solid;
  thin.material = Glass(Clear());
  const Image fast = Render(solid), thinReference = Render(thin, 1, 16);
  EXPECT_EQ(fast.volumeTraceBuilds, 0.0);
  EXPECT_EQ(thinReference.volumeTraceBuilds, 0.0);
  const Image traced = Render(solid, 1, 16), screenSpace = Render(solid, 1, 16, false);
  EXPECT_EQ(traced.volumeTraceBuilds, 1.0);
  EXPECT_EQ(screenSpace.volumeTraceBuilds, 0.0);
  const double modelDiff = MeanDiff(traced, screenSpace), sameModel = MeanDiff(fast, screenSpace);
  std::printf("volume: traced vs screen-space reference %.3e, fast vs screen-space reference %.3e\n", modelDiff, sameModel);
  EXPECT_GT(modelDiff, 2.0 * sameModel);
}

// hdgltf_scenegen extensions (docs/materials.md's sheet): one sphere per material extension
// loads without a warning, compiles each extension's feature only where its sphere uses it,
// takes the transmission capture once, and renders every sphere apart from the backdrop.
TEST(Material, ExtensionSheetRendersEveryExtensionWithoutAWarning) {
  cli::Host host(BuildRegistry());
  auto ok = host.Open(FromWriter(sg::BuildExtensionSheetScene(), "extensions"), {});
  ASSERT_TRUE(ok) << ok.error().ToString();
  for (const Diagnostic& d : host.GetSceneDelegate()->GetDiagnostics()) ADD_FAILURE() << d.ToString();
  auto r = host.CreateRenderer();
  ASSERT_TRUE(r) << r.error().ToString();
  cli::RenderOptions o;
  o.width = 240;
  o.height = 80;
  o.displayColor = false;
  o.aovs = {"color", "primId"};
  o.orbit = glm::dvec3(0.0, 90.0, 5.0);
  o.yfovDegrees = 30.0;
  auto frame = host.Render(o);
  ASSERT_TRUE(frame) << frame.error().ToString();
  auto stats = host.GetRenderDelegate()->GetRenderStats();
  EXPECT_EQ(ValueGetOr(stats["errors"], std::string("?")), "");
  EXPECT_EQ(ValueGetOr(stats["transmissionCaptures"], -1.0), 1.0);
  EXPECT_EQ(ValueGetOr(stats["sheenTableUploads"], -1), 1);
  // Every sphere is in view: the prim ids at the spheres' centres are twelve different ones.
  const std::vector<float>& ids = frame->aovs.at(1).pixels;
  std::set<float> seen;
  const double pxPerUnit = 80.0 / (2.0 * 5.0 * std::tan(15.0 * 3.14159265358979 / 180.0));
  for (int k = 0; k < 12; ++k) {
    const int x = int(std::lround(120 + (k % 6 - 2.5) * pxPerUnit)), y = int(std::lround(40 - (0.5 - k / 6) * pxPerUnit));
    seen.insert(ids[std::size_t(y) * 240 + x]);
  }
  EXPECT_EQ(seen.size(), 12u);
}

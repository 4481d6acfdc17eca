// The glTF material rules, each as a render test on a generated scene. Most are equivalence
// tests: a property given one way (texture, extension, vertex color) must render the same as
// the value given another way (factor), and differently from a plausible mis-mapping
// (swapped channels, sRGB vs raw decode, wrong UV set). All comparisons read the linear
// (scene-referred) color AOV.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/quaternion.hpp>

#include "host.h"
#include "materialScene.h"
#include "hdgltf/schema/tokens.h"

using namespace hdgltf;
using namespace hdgltf::test;
using nlohmann::json;
namespace sg = hdgltf::scenegen;
using namespace hdgltf::test::material;

TEST(Material, DefaultMaterialIsTheSpecDefaults) {
  Scene none;
  none.withMaterial = false;
  Scene empty;
  Scene explicitDefaults;
  explicitDefaults.material = Pbr({{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 1.0}, {"roughnessFactor", 1.0}});
  Scene dielectric;
  dielectric.material = Pbr({{"metallicFactor", 0.0}});
  const Image a = Render(none), b = Render(empty), c = Render(explicitDefaults), d = Render(dielectric);
  EXPECT_LT(MaxDiff(a, b), 1e-6);
  EXPECT_LT(MaxDiff(a, c), 1e-6);
  EXPECT_GT(MeanDiff(a, d), kDiffer);  // metallic defaults to 1, not 0
}

TEST(Material, BaseColorTextureIsSrgbAndMultipliesTheFactor) {
  const glm::dvec3 target(0.6, 0.25, 0.05);
  const glm::ivec3 bytes(LinearToSrgbByte(target.r), LinearToSrgbByte(target.g), LinearToSrgbByte(target.b));
  const glm::dvec3 decoded(SrgbToLinear(bytes.r / 255.0), SrgbToLinear(bytes.g / 255.0), SrgbToLinear(bytes.b / 255.0));
  Scene tex;
  tex.images = {Solid(bytes.r, bytes.g, bytes.b)};
  tex.material = Pbr({{"baseColorTexture", {{"index", 0}}}, {"baseColorFactor", {0.5, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}});
  Scene factor;
  factor.material = Pbr({{"baseColorFactor", {decoded.r * 0.5, decoded.g, decoded.b, 1.0}}, {"metallicFactor", 0.0}});
  Scene raw;  // what decoding the texture as raw data would give
  raw.material = Pbr({{"baseColorFactor", {bytes.r / 255.0 * 0.5, bytes.g / 255.0, bytes.b / 255.0, 1.0}}, {"metallicFactor", 0.0}});
  const Image a = Render(tex), b = Render(factor), c = Render(raw);
  EXPECT_LT(MeanDiff(a, b), kSame);
  EXPECT_GT(MeanDiff(a, c), kDiffer);
}

TEST(Material, MetallicRoughnessTextureReadsRoughnessFromGAndMetallicFromB) {
  Scene tex;  // R is ignored by the spec: set it to something misleading
  tex.images = {Solid(255, 64, 230)};
  tex.material = Pbr({{"baseColorFactor", {0.8, 0.5, 0.3, 1}}, {"metallicRoughnessTexture", {{"index", 0}}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.8}});
  Scene factor;
  factor.material = Pbr({{"baseColorFactor", {0.8, 0.5, 0.3, 1}}, {"metallicFactor", 230 / 255.0}, {"roughnessFactor", 64 / 255.0 * 0.8}});
  Scene swapped;
  swapped.material = Pbr({{"baseColorFactor", {0.8, 0.5, 0.3, 1}}, {"metallicFactor", 64 / 255.0}, {"roughnessFactor", 230 / 255.0 * 0.8}});
  Scene srgb;  // decoding the data texture as sRGB would darken both channels
  srgb.material = Pbr({{"baseColorFactor", {0.8, 0.5, 0.3, 1}}, {"metallicFactor", SrgbToLinear(230 / 255.0)}, {"roughnessFactor", SrgbToLinear(64 / 255.0) * 0.8}});
  const Image a = Render(tex), b = Render(factor), c = Render(swapped), d = Render(srgb);
  EXPECT_LT(MeanDiff(a, b), kSame);
  EXPECT_GT(MeanDiff(a, c), kDiffer);
  EXPECT_GT(MeanDiff(a, d), kDiffer);
}


TEST(Material, NormalMapIsRawScaledAndInTangentSpace) {
  const sg::Rgba8Image texel = NormalTexel(0.55, -0.3);
  for (double scale : {1.0, 0.5}) {
    for (bool tangents : {false, true}) {
      SCOPED_TRACE("scale " + std::to_string(scale) + (tangents ? " with TANGENT" : " derivative frame"));
      Scene mapped;
      mapped.images = {texel};
      mapped.material = Dielectric({{"normalTexture", {{"index", 0}, {"scale", scale}}}});
      if (tangents) mapped.mesh.tangents.assign(4, {1, 0, 0, 1});
      // The same normal as a vertex attribute: tangent +X (u), bitangent +Y (up = -v), normal +Z.
      Scene attribute;
      attribute.material = Dielectric();
      const glm::dvec3 n = DecodedNormal(texel, scale);
      attribute.mesh.normals.assign(4, glm::vec3(n));
      Scene flat;
      flat.material = Dielectric();
      const Image a = Render(mapped), b = Render(attribute), c = Render(flat);
      EXPECT_LT(MeanDiff(a, b), kSame);
      EXPECT_GT(MeanDiff(a, c), kDiffer);
    }
  }
  // Decoding the normal map as sRGB would bend the normal elsewhere.
  Scene mapped;
  mapped.images = {texel};
  mapped.material = Dielectric({{"normalTexture", {{"index", 0}}}});
  Scene srgb;
  srgb.material = Dielectric();
  glm::dvec3 wrong(SrgbToLinear(texel.pixels[0] / 255.0) * 2 - 1, SrgbToLinear(texel.pixels[1] / 255.0) * 2 - 1,
                   SrgbToLinear(texel.pixels[2] / 255.0) * 2 - 1);
  srgb.mesh.normals.assign(4, glm::vec3(glm::normalize(wrong)));
  EXPECT_GT(MeanDiff(Render(mapped), Render(srgb)), kDiffer);
}

TEST(Material, MirroredUvsKeepTheNormalMapFrame) {
  // u mirrored: the tangent points -X, so +x in tangent space is -X in the world. A map with
  // x negated on mirrored UVs must equal the unmirrored map (derivative frame and TANGENT).
  for (bool tangents : {false, true}) {
    SCOPED_TRACE(tangents ? "TANGENT" : "derivative frame");
    Scene plain;
    plain.images = {NormalTexel(0.5, 0.2)};
    plain.material = Dielectric({{"normalTexture", {{"index", 0}}}});
    Scene mirrored = plain;
    mirrored.images = {NormalTexel(-0.5, 0.2)};
    for (auto& uv : mirrored.mesh.uvs) uv.x = 1.0f - uv.x;
    if (tangents) {
      plain.mesh.tangents.assign(4, {1, 0, 0, 1});
      mirrored.mesh.tangents.assign(4, {-1, 0, 0, -1});  // bitangent = cross(N, T) * w = +Y
    }
    Scene wrong = mirrored;  // the unmirrored texel on mirrored UVs tilts the other way
    wrong.images = {NormalTexel(0.5, 0.2)};
    const Image a = Render(plain), b = Render(mirrored), c = Render(wrong);
    EXPECT_LT(MeanDiff(a, b), kSame);
    EXPECT_GT(MeanDiff(a, c), kDiffer);
  }
}

TEST(Material, OcclusionReadsRScalesIndirectLightByStrength) {
  for (double strength : {1.0, 0.5}) {
    SCOPED_TRACE("strength " + std::to_string(strength));
    Scene occluded;  // no lights: only the environment, which occlusion scales
    occluded.light = false;
    occluded.images = {Solid(128, 255, 255)};
    occluded.material = Dielectric({{"occlusionTexture", {{"index", 0}, {"strength", strength}}}});
    Scene open = occluded;
    open.images.clear();
    open.material = Dielectric();
    const Image a = Render(occluded), b = Render(open);
    const double occ = 1.0 + strength * (128 / 255.0 - 1.0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.At(20, 20)[c], occ * b.At(20, 20)[c], 1e-4) << c;
  }
  // Direct light is not occluded.
  Scene lit;
  lit.images = {Solid(0, 0, 0)};
  lit.material = Dielectric({{"occlusionTexture", {{"index", 0}}}});
  Scene litNoEnvOcc = lit;
  litNoEnvOcc.light = false;
  EXPECT_GT(MeanLuma(Render(lit)) - MeanLuma(Render(litNoEnvOcc)), 0.05);
}

TEST(Material, EmissiveFactorTextureAndStrength) {
  Scene base;
  base.material = Dielectric();
  Scene factor;
  factor.material = Dielectric({{"emissiveFactor", {0.5, 0.25, 0.125}}});
  const Image b = Render(base), f = Render(factor);
  // Emission adds exactly its linear value.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(f.At(20, 20)[c] - b.At(20, 20)[c], 0.5 / (1 << c), 1e-4);
  Scene tex;  // sRGB texture x factor
  tex.images = {Solid(LinearToSrgbByte(0.5), LinearToSrgbByte(0.5), LinearToSrgbByte(0.5))};
  tex.material = Dielectric({{"emissiveTexture", {{"index", 0}}}, {"emissiveFactor", {1.0, 0.5, 0.25}}});
  EXPECT_LT(MeanDiff(Render(tex), f), kSame);
  Scene strength;  // KHR_materials_emissive_strength
  json strengthMat = Dielectric(Ext("KHR_materials_emissive_strength", {{"emissiveStrength", 2.0}}));
  strengthMat["emissiveFactor"] = {0.25, 0.125, 0.0625};
  strength.material = strengthMat;
  EXPECT_LT(MeanDiff(Render(strength), f), 1e-5);
}

TEST(Material, VertexColorMultipliesBaseColor) {
  Scene colored;
  colored.mesh.colors.assign(4, {0.5f, 0.25f, 1.0f, 1.0f});
  colored.material = Pbr({{"baseColorFactor", {0.8, 0.8, 0.4, 1}}, {"metallicFactor", 0.0}});
  Scene factor;
  factor.material = Pbr({{"baseColorFactor", {0.4, 0.2, 0.4, 1}}, {"metallicFactor", 0.0}});
  Scene ignored;
  ignored.material = colored.material;
  EXPECT_LT(MeanDiff(Render(colored), Render(factor)), 1e-4);
  EXPECT_GT(MeanDiff(Render(colored), Render(ignored)), kDiffer);
}

TEST(Material, TexCoordSelectsTheUvSet) {
  Scene set1;
  set1.images = {Pattern()};
  set1.mesh.uvs1 = set1.mesh.uvs;
  for (auto& uv : set1.mesh.uvs) uv = {0.9f, 0.9f};  // TEXCOORD_0: one blue texel everywhere
  set1.material = Pbr({{"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}, {"metallicFactor", 0.0}});
  set1.sampler = 1;
  Scene set0;
  set0.images = {Pattern()};
  set0.sampler = 1;
  set0.material = Pbr({{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}});
  Scene wrong = set1;
  wrong.material = set0.material;
  EXPECT_LT(MeanDiff(Render(set1), Render(set0)), 1e-5);
  EXPECT_GT(MeanDiff(Render(wrong), Render(set0)), kDiffer);
}

TEST(Material, SamplerWrapModesRepeatClampMirror) {
  // UVs over [0, 2] with one image, against UVs over [0, 1] with the image the wrap mode
  // implies laid out explicitly (nearest filtering: texel-exact).
  const sg::Rgba8Image p = Pattern();
  auto layout = [&](auto texel) {
    sg::Rgba8Image img;
    img.width = img.height = 16;
    for (int y = 0; y < 16; ++y) {
      for (int x = 0; x < 16; ++x) {
        const glm::ivec2 t = texel(x, y);
        const std::uint8_t* c = &p.pixels[std::size_t(t.y * 8 + t.x) * 4];
        img.pixels.insert(img.pixels.end(), c, c + 4);
      }
    }
    return img;
  };
  const sg::Rgba8Image repeat = layout([](int x, int y) { return glm::ivec2(x % 8, y % 8); });
  const sg::Rgba8Image clamp = layout([](int x, int y) { return glm::ivec2(std::min(x, 7), std::min(y, 7)); });
  const sg::Rgba8Image mirror = layout([](int x, int y) { return glm::ivec2(x < 8 ? x : 15 - x, y < 8 ? y : 15 - y); });
  struct Case {
    int sampler;
    const sg::Rgba8Image* expected;
  };
  std::vector<Image> wrapped;
  for (const Case& c : {Case{2, &repeat}, Case{1, &clamp}, Case{3, &mirror}}) {
    SCOPED_TRACE("sampler " + std::to_string(c.sampler));
    Scene twice;
    twice.images = {p};
    twice.sampler = c.sampler;
    twice.light = false;
    twice.material = Pbr({{"baseColorTexture", TexIndex(0)}, {"metallicFactor", 0.0}}, Ext("KHR_materials_unlit", json::object()));
    for (auto& uv : twice.mesh.uvs) uv *= 2.0f;
    Scene laidOut = twice;
    laidOut.images = {*c.expected};
    laidOut.sampler = 1;
    laidOut.mesh = FacingQuad();
    wrapped.push_back(Render(twice));
    EXPECT_LT(MeanDiff(wrapped.back(), Render(laidOut)), 2e-3);
  }
  EXPECT_GT(MeanDiff(wrapped[0], wrapped[1]), kDiffer);
  EXPECT_GT(MeanDiff(wrapped[0], wrapped[2]), kDiffer);
  EXPECT_GT(MeanDiff(wrapped[1], wrapped[2]), kDiffer);
}

TEST(Material, TextureTransformEqualsTransformedUvs) {
  // KHR_texture_transform uv' = T(offset) R(rotation) S(scale) uv, computed here on the CPU
  // and baked into the UVs of the comparison quad.
  const glm::vec2 offset(0.2f, -0.1f), scale(0.7f, 1.3f);
  const float rotation = 0.6f;
  for (bool override1 : {false, true}) {
    SCOPED_TRACE(override1 ? "texCoord override" : "set 0");
    Scene transformed;
    transformed.images = {Pattern()};
    transformed.sampler = 1;
    json ext = {{"offset", {offset.x, offset.y}}, {"rotation", rotation}, {"scale", {scale.x, scale.y}}};
    if (override1) {
      ext["texCoord"] = 1;
      transformed.mesh.uvs1 = transformed.mesh.uvs;
      for (auto& uv : transformed.mesh.uvs) uv = {0.9f, 0.9f};
    }
    transformed.material = Pbr({{"baseColorTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", ext}}}}}, {"metallicFactor", 0.0}});
    Scene baked;
    baked.images = {Pattern()};
    baked.sampler = 1;
    baked.material = Pbr({{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}});
    const float c = std::cos(rotation), s = std::sin(rotation);
    for (auto& uv : baked.mesh.uvs) {
      const glm::vec2 st(uv.x * scale.x, uv.y * scale.y);
      uv = glm::vec2(c * st.x - s * st.y, s * st.x + c * st.y) + offset;
    }
    Scene untransformed = baked;
    untransformed.mesh = FacingQuad();
    const Image a = Render(transformed), b = Render(baked), u = Render(untransformed);
    EXPECT_LT(MeanDiff(a, b), 4e-3);  // nearest sampling: a few texel-edge pixels may differ
    EXPECT_GT(MeanDiff(a, u), 5 * kDiffer);
  }
}

TEST(Material, UnlitOutputsBaseColor) {
  Scene unlit;
  unlit.material = Pbr({{"baseColorFactor", {0.6, 0.3, 0.1, 1}}}, Ext("KHR_materials_unlit", json::object()));
  const Image a = Render(unlit);
  const glm::vec4 p = a.At(20, 20);
  EXPECT_NEAR(p.r, 0.6, 1e-5);
  EXPECT_NEAR(p.g, 0.3, 1e-5);
  EXPECT_NEAR(p.b, 0.1, 1e-5);
}

TEST(Material, IorSetsDielectricF0AndSpecularColorScalesIt) {
  // F0 = ((ior - 1)/(ior + 1))^2: ior 2 gives 1/9 = (0.04 x 2.7778); the same as ior 1.5 with
  // specularColorFactor 2.7778 (KHR_materials_specular's F0 color; values above 1 are allowed).
  Scene ior;
  ior.material = Dielectric(Ext("KHR_materials_ior", {{"ior", 2.0}}));
  Scene color;
  const double k = (1.0 / 9.0) / 0.04;
  color.material = Dielectric(Ext("KHR_materials_specular", {{"specularColorFactor", {k, k, k}}}));
  Scene plain;
  plain.material = Dielectric();
  Scene explicit15;
  explicit15.material = Dielectric(Ext("KHR_materials_ior", {{"ior", 1.5}}));
  const Image a = Render(ior), b = Render(color), c = Render(plain);
  EXPECT_LT(MeanDiff(a, b), 1e-5);
  EXPECT_GT(MeanDiff(a, c), kDiffer / 4);
  EXPECT_LT(MeanDiff(Render(explicit15), c), 1e-6);
}

TEST(Material, SpecularWeightFromAlphaAndSpecularColorTextureIsSrgb) {
  auto spec = [](json body) { return Dielectric(Ext("KHR_materials_specular", std::move(body))); };
  Scene weightTex;
  weightTex.images = {Solid(255, 0, 0, 64)};  // weight in A; RGB must be ignored
  weightTex.material = spec({{"specularTexture", TexIndex(0)}, {"specularFactor", 0.9}});
  Scene weightFactor;
  weightFactor.material = spec({{"specularFactor", 0.9 * 64 / 255.0}});
  Scene none;
  none.material = spec({{"specularFactor", 0.0}});
  Scene full;
  full.material = Dielectric();
  EXPECT_LT(MeanDiff(Render(weightTex), Render(weightFactor)), kSame);
  EXPECT_GT(MeanDiff(Render(none), Render(full)), kDiffer / 4);

  const int byte = LinearToSrgbByte(0.3);
  const double lin = SrgbToLinear(byte / 255.0), raw = byte / 255.0;
  Scene colorTex;
  colorTex.images = {Solid(byte, byte, byte)};
  colorTex.material = spec({{"specularColorTexture", TexIndex(0)}, {"specularColorFactor", {2.0, 1.0, 1.0}}});
  Scene colorFactor;
  colorFactor.material = spec({{"specularColorFactor", {2.0 * lin, lin, lin}}});
  Scene colorRaw;
  colorRaw.material = spec({{"specularColorFactor", {2.0 * raw, raw, raw}}});
  EXPECT_LT(MeanDiff(Render(colorTex), Render(colorFactor)), kSame / 4);
  EXPECT_GT(MeanDiff(Render(colorTex), Render(colorRaw)), kSame);
}

TEST(Material, ClearcoatLayerFactorsTexturesAndNormal) {
  auto coat = [](json body) { return Dielectric(Ext("KHR_materials_clearcoat", std::move(body))); };
  Scene none;
  none.material = Dielectric();
  Scene zero;
  zero.material = coat({{"clearcoatFactor", 0.0}});
  Scene full;
  full.material = coat({{"clearcoatFactor", 1.0}, {"clearcoatRoughnessFactor", 0.1}});
  const Image n = Render(none), z = Render(zero), f = Render(full);
  EXPECT_LT(MaxDiff(n, z), 1e-6);
  EXPECT_GT(MeanDiff(n, f), kDiffer / 2);

  Scene tex;  // factor x texture.R (weight), factor x texture.G (roughness); other channels misleading
  tex.images = {Solid(128, 255, 0), Solid(0, 77, 255)};
  tex.material = coat({{"clearcoatFactor", 1.0}, {"clearcoatTexture", {{"index", 0}}},
                       {"clearcoatRoughnessFactor", 0.8}, {"clearcoatRoughnessTexture", {{"index", 1}}}});
  Scene factors;
  factors.material = coat({{"clearcoatFactor", 128 / 255.0}, {"clearcoatRoughnessFactor", 0.8 * 77 / 255.0}});
  EXPECT_LT(MeanDiff(Render(tex), Render(factors)), kSame);

  Scene bumped;
  bumped.images = {NormalTexel(0.0, 0.6)};  // tilted up: the coat reflects more sky
  bumped.material = coat({{"clearcoatFactor", 1.0}, {"clearcoatRoughnessFactor", 0.1}, {"clearcoatNormalTexture", {{"index", 0}}}});
  EXPECT_GT(MeanDiff(Render(bumped), f), kDiffer / 4);
}

TEST(Material, AlphaModesOpaqueMaskBlend) {
  auto withAlpha = [](const char* mode, double alpha, double cutoff) {
    Scene s;
    s.light = false;
    s.material = Pbr({{"baseColorFactor", {0.9, 0.2, 0.1, alpha}}, {"metallicFactor", 0.0}}, {{"alphaMode", mode}, {"alphaCutoff", cutoff}});
    return Render(s);
  };
  Scene solidScene;
  solidScene.light = false;
  solidScene.material = Pbr({{"baseColorFactor", {0.9, 0.2, 0.1, 1.0}}, {"metallicFactor", 0.0}});
  const Image solid = Render(solidScene);
  Scene empty;
  empty.light = false;
  empty.mesh.positions.assign(4, glm::vec3(0.0f, 0.0f, -50.0f));  // off screen: the background
  const Image background = Render(empty);
  EXPECT_LT(MaxDiff(withAlpha("OPAQUE", 0.3, 0.5), solid), 1e-6);   // OPAQUE ignores alpha
  EXPECT_LT(MaxDiff(withAlpha("MASK", 0.3, 0.5), background), 1e-6);  // below the cutoff: discarded
  EXPECT_LT(MaxDiff(withAlpha("MASK", 0.3, 0.2), solid), 1e-6);       // above: opaque
  // BLEND: premultiplied over the background.
  const Image blend = withAlpha("BLEND", 0.3, 0.5);
  const glm::vec4 b = blend.At(20, 20), s = solid.At(20, 20), g = background.At(20, 20);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(b[c], 0.3 * s[c] + 0.7 * g[c], 1e-4) << c;
}

TEST(Material, DoubleSidedBackFacesAreLitWithTheReversedNormal) {
  Scene single;
  single.backView = true;
  single.material = Dielectric();
  Scene twoSided = single;
  twoSided.material["doubleSided"] = true;
  Scene empty;
  empty.backView = true;
  empty.mesh.positions.assign(4, glm::vec3(0.0f, 0.0f, -50.0f));
  // Seen from behind with the light behind the camera, the reversed normal faces the light:
  // like the front face seen from the front under the mirrored light.
  single.lightDir = twoSided.lightDir = {0.4f, -0.5f, 0.75f};
  Scene front;
  front.material = Dielectric();
  front.lightDir = {-0.4f, -0.5f, -0.75f};
  const Image a = Render(single), b = Render(twoSided), bg = Render(empty), f = Render(front);
  EXPECT_LT(MaxDiff(a, bg), 1e-6);  // culled
  EXPECT_GT(MeanDiff(b, bg), kDiffer);
  EXPECT_LT(std::abs(MeanLuma(b) - MeanLuma(f)), 2e-3);
}

TEST(Material, MirroredNodesLightCorrectly) {
  // A sphere with a pattern, mirrored in X, under a light from the camera: the image must be
  // the horizontal flip of the unmirrored one (winding flips, normals follow).
  Scene plain;
  plain.mesh = sg::MakeUvSphere(48, 24, 1.0f);
  plain.images = {Pattern()};
  plain.material = Pbr({{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}});
  plain.lightDir = {0.0f, 0.0f, -1.0f};
  plain.node = {{"rotation", {0.0, 0.2588190, 0.0, 0.9659258}}};
  Scene mirrored = plain;
  // S(-1, 1, 1) * R_y(-30 deg) (column-major): the mirror image in X of R_y(-30 deg).
  mirrored.node = {{"matrix", {-0.8660254, 0, 0.5, 0, 0, 1, 0, 0, 0.5, 0, 0.8660254, 0, 0, 0, 0, 1}}};
  Scene reference = plain;
  reference.node = {{"rotation", {0.0, -0.2588190, 0.0, 0.9659258}}};
  const Image m = Render(mirrored), r = Render(reference);
  Image flipped = r;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      for (int c = 0; c < 4; ++c) flipped.rgba[(std::size_t(y) * kSize + x) * 4 + c] = r.rgba[(std::size_t(y) * kSize + (kSize - 1 - x)) * 4 + c];
    }
  }
  EXPECT_LT(MeanDiff(m, flipped), 3e-3);
  EXPECT_GT(MeanDiff(m, r), kDiffer);
}

namespace {
sg::MeshData Lines(bool normals) {
  sg::MeshData m;
  m.mode = 1;  // LINES
  // On pixel centers (pixel k spans 2.5 k / 40 - 1.25 ...), so each line covers one row/column.
  m.positions = {{-1.2f, 0.03125f, 0.0f}, {1.2f, 0.03125f, 0.0f}, {0.03125f, -1.2f, 0.0f}, {0.03125f, 1.2f, 0.0f}};
  m.colors.assign(4, {0.2f, 0.6f, 0.9f, 1.0f});
  if (normals) m.normals.assign(4, {0, 0, 1});
  return m;
}
}  // namespace

TEST(Material, LinesAndPointsAreOnePixelUnlitWithoutNormals) {
  Scene lines;
  lines.mesh = Lines(false);
  lines.material = Pbr({{"metallicFactor", 0.0}});
  const Image a = Render(lines);
  // Without NORMAL: unlit, base color x COLOR_0, exactly.
  int covered = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const glm::vec4 p = a.At(x, y);
      if (std::abs(p.r - 0.2f) < 1e-5f && std::abs(p.g - 0.6f) < 1e-5f && std::abs(p.b - 0.9f) < 1e-5f) ++covered;
    }
  }
  // Two 1-pixel lines across the image (the crossing counted once): about 2 * kSize - 1.
  EXPECT_GE(covered, 2 * kSize - 8);
  EXPECT_LE(covered, 2 * kSize);
  // With NORMAL: lit (not the flat color).
  Scene litLines = lines;
  litLines.mesh = Lines(true);
  EXPECT_GT(MeanDiff(Render(litLines), a), 1e-4);

  Scene points;
  points.mesh.mode = 0;
  points.mesh.positions = {{-0.46875f, 0.46875f, 0.0f}, {0.46875f, 0.46875f, 0.0f}, {0.03125f, -0.53125f, 0.0f}};
  points.mesh.normals.clear();
  points.mesh.uvs.clear();
  points.mesh.indices.clear();
  points.mesh.colors.assign(3, {1.0f, 0.5f, 0.0f, 1.0f});
  points.material = Pbr({{"metallicFactor", 0.0}});
  const Image p = Render(points);
  int lit = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const glm::vec4 c = p.At(x, y);
      if (std::abs(c.r - 1.0f) < 1e-5f && std::abs(c.g - 0.5f) < 1e-5f && c.b < 1e-5f) ++lit;
    }
  }
  EXPECT_EQ(lit, 3);  // one pixel each
}

TEST(Material, DegenerateGeometryNeverProducesNanOrInf) {
  // Zero-length normals and tangents, tangent.w = 0, zero-area triangles, repeated UVs, with a
  // normal map (both frames), clearcoat and every light term.
  for (bool tangents : {false, true}) {
    Scene s;
    s.images = {NormalTexel(0.5, 0.5)};
    json m = Dielectric(Ext("KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}, {"clearcoatNormalTexture", TexIndex(0)}}));
    m["normalTexture"] = TexIndex(0);
    s.material = m;
    s.mesh.normals = {{0, 0, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}};
    if (tangents) s.mesh.tangents = {{0, 0, 0, 1}, {1, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 1}};
    s.mesh.uvs = {{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}, {1, 0}};
    // plus a zero-area triangle
    s.mesh.positions.push_back({0.3f, 0.3f, 0.1f});
    s.mesh.positions.push_back({0.3f, 0.3f, 0.1f});
    s.mesh.positions.push_back({0.3f, 0.3f, 0.1f});
    for (int k = 0; k < 3; ++k) {
      s.mesh.normals.push_back({0, 0, 0});
      s.mesh.uvs.push_back({0.1f, 0.1f});
      if (tangents) s.mesh.tangents.push_back({0, 0, 0, 0});
    }
    s.mesh.indices.insert(s.mesh.indices.end(), {4, 5, 6});
    const Image a = Render(s, 4);
    ASSERT_FALSE(a.rgba.empty());
    for (float v : a.rgba) ASSERT_TRUE(std::isfinite(v));
  }
}

#pragma once
// The generated scenes and renders the material tests share (material_test.cpp,
// materialExtensions_test.cpp): a facing quad under one directional light, a material given
// as glTF JSON with its images, rendered to the linear color AOV at kSize x kSize.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "host.h"
#include "../support/renderHelpers.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::test::material {

using nlohmann::json;
namespace sg = hdgltf::scenegen;


constexpr int kSize = 40;

// A 2 x 2 quad in the XY plane facing +Z; UV (0,0) at the top left (glTF convention).
inline sg::MeshData FacingQuad() {
  sg::MeshData m;
  m.positions = {{-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}};
  m.normals.assign(4, {0, 0, 1});
  m.uvs = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

inline sg::Rgba8Image Solid(int r, int g, int b, int a = 255) {
  sg::Rgba8Image img;
  img.width = img.height = 4;
  for (int i = 0; i < 16; ++i) img.pixels.insert(img.pixels.end(), {std::uint8_t(r), std::uint8_t(g), std::uint8_t(b), std::uint8_t(a)});
  return img;
}
// An asymmetric pattern (for UV mapping tests): red left half, green/blue quadrants right.
inline sg::Rgba8Image Pattern() {
  sg::Rgba8Image img;
  img.width = img.height = 8;
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      glm::u8vec4 c = x < 4 ? glm::u8vec4(220, 30, 30, 255) : y < 4 ? glm::u8vec4(30, 200, 40, 255) : glm::u8vec4(30, 40, 210, 255);
      if (x == 1 && y == 1) c = {255, 255, 255, 255};
      img.pixels.insert(img.pixels.end(), {c.r, c.g, c.b, c.a});
    }
  }
  return img;
}

inline double SrgbToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
inline int LinearToSrgbByte(double v) {
  const double s = v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return int(std::lround(s * 255.0));
}

struct Scene {
  json material = json::object();  ///< may reference textures 0..images.size()-1 (one per image)
  std::vector<sg::Rgba8Image> images;
  int sampler = 0;                  ///< 0 = linear/repeat, 1 = nearest/clamp, 2 = nearest/repeat, 3 = nearest/mirror
  sg::MeshData mesh = FacingQuad();
  json node = json::object();       ///< extra node properties (scale, rotation)
  bool light = true;                ///< a directional light from the upper left
  glm::vec3 lightDir{-0.4f, -0.5f, -0.75f};
  bool withMaterial = true;
  bool backView = false;            ///< camera behind the quad (looking +Z)
  /// An unlit 3 x 3 quad 1 behind the object (KHR_materials_transmission tests): its color,
  /// times image `backdropImage` of `images` when >= 0. No backdrop when `backdrop` is false.
  bool backdrop = false;
  glm::vec3 backdropColor{1.0f};
  int backdropImage = -1;
};

inline sg::GltfWriter Build(const Scene& s) {
  sg::GltfWriter w;
  for (const auto& img : s.images) {
    const int image = w.AddImage(img, "img" + std::to_string(&img - s.images.data()));
    if (s.sampler == 1) w.AddTexture(image, 9728, 9728, 33071, 33071);
    else if (s.sampler == 2) w.AddTexture(image, 9728, 9728, 10497, 10497);
    else if (s.sampler == 3) w.AddTexture(image, 9728, 9728, 33648, 33648);
    else w.AddTexture(image, 9729, 9729, 10497, 10497);  // no mipmaps: constant lookups stay exact
  }
  const int mat = s.withMaterial ? w.AddMaterial(s.material) : -1;
  if (s.backdrop) {
    json unlit = {{"name", "backdrop"}, {"pbrMetallicRoughness", {{"baseColorFactor", {s.backdropColor.r, s.backdropColor.g, s.backdropColor.b, 1.0}}}}};
    if (s.backdropImage >= 0) unlit["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", s.backdropImage}};
    unlit["extensions"]["KHR_materials_unlit"] = json::object();
    w.AddRootNode({{"name", "backdrop"}, {"mesh", w.AddMesh(w.AddGeometry(FacingQuad()), w.AddMaterial(unlit))}, {"translation", {0.0, 0.0, -1.0}},
                   {"scale", {1.5, 1.5, 1.0}}});
  }
  json node = s.node;
  node["name"] = "object";
  node["mesh"] = w.AddMesh(w.AddGeometry(s.mesh), mat);
  w.AddRootNode(node);
  const int cam = w.AddCamera({{"type", "orthographic"}, {"orthographic", {{"xmag", 1.25}, {"ymag", 1.25}, {"znear", 0.1}, {"zfar", 20.0}}}});
  if (s.backView) {
    w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, -4.0}}, {"rotation", {0.0, 1.0, 0.0, 0.0}}});
  } else {
    w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, 4.0}}});
  }
  if (s.light) {
    const glm::quat q = glm::rotation(glm::vec3(0, 0, -1), glm::normalize(s.lightDir));
    const int light = w.AddLight({{"type", "directional"}, {"intensity", 2.0}, {"color", {1.0, 1.0, 1.0}}});
    w.AddRootNode({{"name", "light"}, {"extensions", {{"KHR_lights_punctual", {{"light", light}}}}}, {"rotation", {q.x, q.y, q.z, q.w}}});
  }
  return w;
}

struct Image {
  std::vector<float> rgba;  // linear color AOV, rows top to bottom
  std::string errors;
  int sheenTableUploads = 0;  // render stat: the sheen albedo table computed and uploaded
  double transmissionCaptures = 0;  // render stat: captures of the opaque scene behind transmissive draws
  double volumeTraceBuilds = 0;     // render stat: meshes put in a hierarchy for the reference's volume tracing
  glm::vec4 At(int x, int y) const {
    const std::size_t i = (std::size_t(y) * kSize + x) * 4;
    return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
  }
};

// `reference` > 0: the reference mode at that many samples per pixel; `traceVolumes` its
// render setting referenceTracesVolumes.
inline Image Render(const Scene& s, int msaa = 1, int reference = 0, bool traceVolumes = true) {
  Image out;
  cli::Host host(BuildRegistry());
  auto ok = host.Open(FromWriter(Build(s), "material"), {});
  EXPECT_TRUE(ok) << (ok ? "" : ok.error().ToString());
  if (!ok) return out;
  auto r = host.CreateRenderer();
  EXPECT_TRUE(r) << (r ? "" : r.error().ToString());
  if (!r) return out;
  host.GetRenderDelegate()->SetRenderSetting(RenderSettingsTokens().defaultLighting, false);
  cli::RenderOptions o;
  o.width = o.height = kSize;
  o.msaa = msaa;
  o.referenceSamples = reference;
  o.referenceTracesVolumes = traceVolumes;
  o.camera = "0";
  o.displayColor = false;
  auto frame = host.Render(o);
  EXPECT_TRUE(frame) << (frame ? "" : frame.error().ToString());
  if (!frame) return out;
  out.rgba = frame->aovs.at(0).pixels;
  out.errors = ValueGetOr(host.GetRenderDelegate()->GetRenderStats()["errors"], std::string());
  out.sheenTableUploads = ValueGetOr(host.GetRenderDelegate()->GetRenderStats()["sheenTableUploads"], -1);
  out.transmissionCaptures = ValueGetOr(host.GetRenderDelegate()->GetRenderStats()["transmissionCaptures"], -1.0);
  out.volumeTraceBuilds = ValueGetOr(host.GetRenderDelegate()->GetRenderStats()["volumeTraceBuilds"], -1.0);
  EXPECT_EQ(out.errors, "");
  for (const Diagnostic& d : host.GetSceneDelegate()->GetDiagnostics()) ADD_FAILURE() << d.ToString();
  return out;
}

// Mean absolute RGB difference over the pixels the quad covers in both (alpha > 0).
inline double MeanDiff(const Image& a, const Image& b) {
  if (a.rgba.size() != b.rgba.size() || a.rgba.empty()) return 1e9;
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    for (int c = 0; c < 3; ++c) sum += std::abs(double(a.rgba[p + c]) - b.rgba[p + c]);
    ++n;
  }
  return sum / double(n * 3);
}
inline double MaxDiff(const Image& a, const Image& b) {
  if (a.rgba.size() != b.rgba.size() || a.rgba.empty()) return 1e9;
  double m = 0.0;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(double(a.rgba[p + c]) - b.rgba[p + c]));
  }
  return m;
}
inline double MeanLuma(const Image& a) {
  double sum = 0.0;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) sum += (a.rgba[p] + a.rgba[p + 1] + a.rgba[p + 2]) / 3.0;
  return sum / double(a.rgba.size() / 4);
}

constexpr double kSame = 2e-3;   // equivalent renders (8-bit texel quantization, filtering)
constexpr double kDiffer = 1e-2; // a mis-mapping changes the image by more than this

inline json Pbr(const json& pbr, json extra = json::object()) {
  extra["pbrMetallicRoughness"] = pbr;
  return extra;
}

// A constant tangent-space normal (x tilted) as texel bytes.
inline sg::Rgba8Image NormalTexel(double x, double y) {
  const double z = std::sqrt(std::max(0.0, 1.0 - x * x - y * y));
  return Solid(int(std::lround((x * 0.5 + 0.5) * 255)), int(std::lround((y * 0.5 + 0.5) * 255)), int(std::lround((z * 0.5 + 0.5) * 255)));
}
inline glm::dvec3 DecodedNormal(const sg::Rgba8Image& texel, double scale) {
  glm::dvec3 n(texel.pixels[0] / 255.0 * 2 - 1, texel.pixels[1] / 255.0 * 2 - 1, texel.pixels[2] / 255.0 * 2 - 1);
  n.x *= scale;
  n.y *= scale;
  return glm::normalize(n);
}
inline json Ext(const char* name, json body) {
  json e = json::object();
  e["extensions"][name] = std::move(body);
  return e;
}
inline json TexIndex(int i) { return json{{"index", i}}; }
inline json Dielectric(json extra = json::object()) { return Pbr({{"baseColorFactor", {0.7, 0.7, 0.7, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.4}}, extra); }

}  // namespace hdgltf::test::material

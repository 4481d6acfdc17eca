// Fidelity: our default render against the Khronos glTF Sample Renderer's, stored in
// testenv/baselines/khronos/ by testenv/khronos/run.sh (the same scene, camera and
// environment; its output is Khronos PBR Neutral then pow(1/2.2), our "Khronos SR Compat"
// view). Compared over the pixels the asset covers. ctest label `fidelity`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <OpenImageIO/imageio.h>
#include <glm/trigonometric.hpp>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "../support/renderHelpers.h"
#include "gltfWriter.h"
#include "host.h"
#include "imageOutput.h"
#include "renderMetrics.h"
#include "../support/imageCompare.h"

using namespace hdgltf;
namespace fs = std::filesystem;

namespace {

const fs::path kCorpus = HDGLTF_CORPUS_DIR;
const fs::path kKhronos = HDGLTF_KHRONOS_BASELINE_DIR;

struct Scene {
  const char* name;
  SceneSource source;
};

// RGBA floats in [0, 1], top row first; empty on failure.
std::vector<float> ReadPng(const fs::path& path, int& w, int& h) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return {};
  w = in->spec().width;
  h = in->spec().height;
  const int nc = in->spec().nchannels;
  std::vector<float> px(std::size_t(w) * h * nc);
  if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, px.data())) return {};
  std::vector<float> rgba(std::size_t(w) * h * 4, 1.0f);
  for (std::size_t p = 0; p < std::size_t(w) * h; ++p) {
    for (int c = 0; c < 3; ++c) rgba[p * 4 + c] = px[p * nc + std::min(c, nc - 1)];
  }
  return rgba;
}

const std::vector<float>& Aov(const cli::Frame& f, const std::string& name) {
  for (const auto& a : f.aovs) {
    if (a.name == name) return a.pixels;
  }
  static const std::vector<float> none;
  return none;
}

void CompareWithKhronos(const std::string& name, const SceneSource& source, bool multiScatter, cli::FrameError& e) {
  const fs::path env = kCorpus / "gltf-transform/royal_esplanade_1k.hdr";
  if (!fs::exists(env)) GTEST_SKIP() << "corpus absent: " << env;
  const fs::path png = kKhronos / (name + ".png"), meta = kKhronos / (name + ".json");
  ASSERT_TRUE(fs::exists(png) && fs::exists(meta)) << "missing Khronos baseline " << png << " (render it with testenv/khronos/run.sh)";
  nlohmann::json j;
  std::ifstream(meta) >> j;
  const glm::dvec3 eye(j["eye"][0].get<double>(), j["eye"][1].get<double>(), j["eye"][2].get<double>());
  const glm::dvec3 target(j["target"][0].get<double>(), j["target"][1].get<double>(), j["target"][2].get<double>());
  // Its camera as a model-viewer orbit: theta from +Z toward +X, phi from +Y.
  const glm::dvec3 d = eye - target;
  const double r = glm::length(d);
  cli::RenderOptions o;
  o.width = j["width"].get<int>();
  o.height = j["height"].get<int>();
  o.orbit = glm::dvec3(glm::degrees(std::atan2(d.x, d.z)), glm::degrees(std::acos(d.y / r)), r);
  o.target = target;
  o.yfovDegrees = glm::degrees(j["yfovRadians"].get<double>());
  o.environmentMap = env.string();
  o.environmentRotation = float(j["environmentRotation"].get<double>() - 90.0);  // see docs/rendering.md
  o.view = "Khronos SR Compat";
  o.aovs = {"color", "primId"};
  o.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);  // as the Khronos render: silhouettes blend with black
  o.iblMultiScatter = multiScatter;
  cli::Host host(test::BuildRegistry());
  ASSERT_TRUE(host.Open(source, {}));
  ASSERT_TRUE(host.CreateRenderer());
  auto frame = host.Render(o);
  ASSERT_TRUE(frame) << frame.error().ToString();
  int w = 0, h = 0;
  const std::vector<float> khronos = ReadPng(png, w, h);
  ASSERT_EQ(w, o.width);
  ASSERT_EQ(h, o.height);
  e = cli::CompareFrames({}, Aov(*frame, "displayColor"), {}, khronos, Aov(*frame, "primId"), w);
  // Artifacts: ours and |ours - Khronos| x 4, for a look at where they differ.
  {
    const std::vector<float>& ours = Aov(*frame, "displayColor");
    std::vector<float> diff(ours.size(), 1.0f);
    for (std::size_t i = 0; i < ours.size(); ++i) {
      if (i % 4 != 3) diff[i] = std::min(1.0f, 4.0f * std::abs(ours[i] - khronos[i]));
    }
    const std::string stem = (fs::path(test::ArtifactsDir()) / ("fidelity_" + name + (multiScatter ? "_ms" : ""))).string();
    (void)io::WriteImage(stem + ".png", w, h, {{"displayColor", {"R", "G", "B", "A"}, 4, ours}}, {}, "srgb");
    (void)io::WriteImage(stem + ".diff.png", w, h, {{"displayColor", {"R", "G", "B", "A"}, 4, diff}}, {}, "srgb");
  }
  ASSERT_GT(e.covered, std::size_t(w) * h / 20);
  std::printf("%s%s vs Khronos Sample Renderer: mean |diff| %.2f/255 over %zu covered pixels, max %.0f/255, YIQ %.1f dB (interior %.1f dB)\n",
              name.c_str(), multiScatter ? " (--ibl-multiscatter)" : "", e.meanAbs8, e.covered, e.maxAbs8, e.yiqDb,
              e.yiqDbInterior);
}

// Both variants: the default (single-scattering glTF BRDF) and --ibl-multiscatter (the
// Khronos renderer's environment term). The bounds are the differences measured at c175ce3
// (the energy-exact environment, which moved the fast path toward the exact integral and
// the sphere grid and alpha quads away from the Khronos renderer: 14.05 -> 15.38 and
// 4.38 -> 5.58/255; DamagedHelmet 11.27 -> 10.28) and re-measured with the per-pixel
// specular lobe (DamagedHelmet 10.78, sphere grid 15.68, alpha 5.58), plus 0.5/255, so a regression (an
// orientation, color or BRDF change) fails. The truth is the exact integral
// (exactIbl_test.cpp); why the gap remains: docs/rendering.md#cross-check.
void Check(const std::string& name, const SceneSource& source, double maxDefault, double maxMultiScatter) {
  cli::FrameError single, multi;
  CompareWithKhronos(name, source, false, single);
  if (::testing::Test::IsSkipped() || ::testing::Test::HasFatalFailure()) return;
  CompareWithKhronos(name, source, true, multi);
  EXPECT_LE(single.meanAbs8, maxDefault) << name;
  EXPECT_LE(multi.meanAbs8, maxMultiScatter) << name << " --ibl-multiscatter";
}

SceneSource Generated(const scenegen::GltfWriter& w, const std::string& name) { return test::FromWriter(w, name); }

}  // namespace

TEST(Fidelity, DamagedHelmetAgainstTheKhronosSampleRenderer) {
  const fs::path helmet = kCorpus / "gltf-transform/DamagedHelmet.glb";
  if (!fs::exists(helmet)) GTEST_SKIP() << "corpus absent: " << helmet;
  SceneSource s;
  s.path = helmet.string();
  Check("damaged_helmet", s, 11.2, 10.8);
}

TEST(Fidelity, SphereGridAgainstTheKhronosSampleRenderer) {
  Check("sphere_grid", Generated(scenegen::BuildSphereGridScene(), "sphere_grid"), 16.2, 10.1);
}

TEST(Fidelity, AlphaModesAgainstTheKhronosSampleRenderer) {
  Check("alpha_modes", Generated(scenegen::BuildAlphaModesScene(), "alpha_modes"), 6.1, 5.6);
}

// KHR_materials_sheen (hdgltf_scenegen sheen): the bound is the difference measured when the
// layer was first executed, plus 0.5/255 (docs/rendering.md#sheen: where the two renderers'
// sheen differs, measured column against column so the base layer's own gap cancels).
TEST(Fidelity, SheenAgainstTheKhronosSampleRenderer) {
  Check("sheen", Generated(scenegen::BuildSheenScene(), "sheen"), 15.6, 13.4);
}
// KHR_materials_pbrSpecularGlossiness (hdgltf_scenegen specgloss): the bound is the difference
// measured when the extension was first executed, plus 0.5/255. The Khronos renderer leaves
// out the specification's c_diff = diffuse (1 - max(F0)) (its diffuse is the diffuse color),
// so its diffuse spheres are brighter (docs/rendering.md#specular-glossiness).
TEST(Fidelity, SpecularGlossinessAgainstTheKhronosSampleRenderer) {
  Check("specular_glossiness", Generated(scenegen::BuildSpecularGlossinessScene(), "specular_glossiness"), 24.7, 22.9);
}
// KHR_materials_iridescence (hdgltf_scenegen iridescence): the bound is the difference measured
// when the film was first executed, plus 0.5/255. The Khronos renderer evaluates the film's
// Fresnel once, at N.V, where the BRDF (and so the exact integral) takes it at each
// direction's V.H (docs/rendering.md#iridescence).
TEST(Fidelity, IridescenceAgainstTheKhronosSampleRenderer) {
  Check("iridescence", Generated(scenegen::BuildIridescenceScene(), "iridescence"), 5.1, 4.6);
}
// KHR_materials_anisotropy (hdgltf_scenegen anisotropy): the bound is the difference measured
// when the lobe was first executed, plus 0.5/255. It is large because the Khronos renderer's
// anisotropic environment term is far from the exact integral (brushed metal under
// royal_esplanade: MAD 20.8/255 along the tangent, 53.0/255 and 46/255 dark rotated 90
// degrees, where our fast path is within 2.6/255; docs/rendering.md#anisotropy). The
// --ibl-multiscatter image lands at 14.25/255 or at 15.33 depending on how llvmpipe compiles
// code that does not run in it (the anisotropic lobe's energy set written through hdSetPoint
// or spelled out moves it, as the extended lights' uniforms do), both at 28.46-28.47 by
// default: the bound holds the larger; the cause is not found.
TEST(Fidelity, AnisotropyAgainstTheKhronosSampleRenderer) {
  Check("anisotropy", Generated(scenegen::BuildAnisotropyScene(), "anisotropy"), 29.0, 15.8);
}

// KHR_materials_transmission / _volume / _dispersion (hdgltf_scenegen transmission): the bound
// is the difference measured when transmission was first executed (5.67/255), plus 0.5/255.
// Both renderers read a capture of the opaque scene at the exit point of the refracted path;
// the rough sphere differs most (the Khronos renderer blurs a 1024^2 capture by its mip chain
// alone, docs/rendering.md#transmission).
TEST(Fidelity, TransmissionAgainstTheKhronosSampleRenderer) {
  Check("transmission", Generated(scenegen::BuildTransmissionScene(), "transmission"), 6.2, 6.3);
}

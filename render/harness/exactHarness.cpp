#include "exactHarness.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include <glm/geometric.hpp>
#include <tbb/parallel_for.h>

#include "colorConfig.h"
#include "gltfWriter.h"
#include "host.h"
#include "imageInput.h"
#include "imageOutput.h"

namespace hdgltf::harness {
namespace {

namespace fs = std::filesystem;
using gl::exact::Material;

constexpr double kRotation = -90.0;  // the renderer then reads the image unrotated

double Luminance(const glm::dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

nlohmann::json MaterialJson(const Material& m) {
  nlohmann::json j;
  j["name"] = m.name;
  if (m.specularGlossiness) {
    // c_diff = diffuse (1 - max(F0)), F0 = specular, alpha = (1 - glossiness)^2 (the dielectric
    // of F0 = 0.04 x specularColor).
    const double q = (m.ior - 1.0) / (m.ior + 1.0);
    std::array<double, 3> f0;
    for (int c = 0; c < 3; ++c) f0[c] = std::min(q * q * m.specularColor[c], 1.0);
    const double keep = 1.0 - std::max(f0[0], std::max(f0[1], f0[2]));
    const double d = keep > 0.0 ? 1.0 / keep : 0.0;
    j["extensions"]["KHR_materials_pbrSpecularGlossiness"] = {
        {"diffuseFactor", {m.baseColor[0] * d, m.baseColor[1] * d, m.baseColor[2] * d, 1.0}},
        {"specularFactor", {f0[0], f0[1], f0[2]}},
        {"glossinessFactor", 1.0 - m.roughness}};
    return j;
  }
  j["pbrMetallicRoughness"] = {{"baseColorFactor", {m.baseColor[0], m.baseColor[1], m.baseColor[2], 1.0}},
                               {"metallicFactor", m.metallic},
                               {"roughnessFactor", m.roughness}};
  if (m.specularWeight != 1.0 || m.specularColor != std::array<double, 3>{1, 1, 1}) {
    j["extensions"]["KHR_materials_specular"] = {{"specularFactor", m.specularWeight},
                                                 {"specularColorFactor", {m.specularColor[0], m.specularColor[1], m.specularColor[2]}}};
  }
  if (m.ior != 1.5) j["extensions"]["KHR_materials_ior"] = {{"ior", m.ior}};
  if (m.HasSheen()) {
    j["extensions"]["KHR_materials_sheen"] = {{"sheenColorFactor", {m.sheenColor[0], m.sheenColor[1], m.sheenColor[2]}},
                                              {"sheenRoughnessFactor", m.sheenRoughness}};
  }
  if (m.iridescence > 0.0) {
    j["extensions"]["KHR_materials_iridescence"] = {{"iridescenceFactor", m.iridescence},
                                                    {"iridescenceIor", m.iridescenceIor},
                                                    {"iridescenceThicknessMaximum", m.iridescenceThickness}};
  }
  if (m.anisotropyStrength > 0.0) {
    j["extensions"]["KHR_materials_anisotropy"] = {{"anisotropyStrength", m.anisotropyStrength},
                                                   {"anisotropyRotation", m.anisotropyRotation}};
  }
  if (m.transmission > 0.0) j["extensions"]["KHR_materials_transmission"] = {{"transmissionFactor", m.transmission}};
  if (m.clearcoat > 0.0) {
    j["extensions"]["KHR_materials_clearcoat"] = {{"clearcoatFactor", m.clearcoat}, {"clearcoatRoughnessFactor", m.clearcoatRoughness}};
  }
  if (m.thickness > 0.0) {
    j["extensions"]["KHR_materials_volume"] = {{"thicknessFactor", m.thickness}};
    if (m.attenuationDistance > 0.0) {
      j["extensions"]["KHR_materials_volume"]["attenuationDistance"] = m.attenuationDistance;
      j["extensions"]["KHR_materials_volume"]["attenuationColor"] = {m.attenuationColor[0], m.attenuationColor[1], m.attenuationColor[2]};
    }
  }
  return j;
}

scenegen::GltfWriter SphereScene(const Material& m, double distance, double yfov) {
  scenegen::GltfWriter w;
  const int geo = w.AddGeometry(scenegen::MakeUvSphere(192, 96, 1.0f));
  w.AddRootNode({{"name", "sphere"}, {"mesh", w.AddMesh(geo, w.AddMaterial(MaterialJson(m)), "sphere")}});
  const int cam = w.AddCamera({{"type", "perspective"}, {"perspective", {{"yfov", yfov}, {"znear", 0.1}, {"zfar", 20.0}, {"aspectRatio", 1.0}}}});
  w.AddRootNode({{"name", "camera"}, {"camera", cam}, {"translation", {0.0, 0.0, distance}}});
  // Listed only when there are any (a null extensionsUsed is not valid glTF).
  nlohmann::json used = nlohmann::json::array();
  if (m.specularGlossiness) used.push_back("KHR_materials_pbrSpecularGlossiness");
  else if (m.specularWeight != 1.0 || m.specularColor != std::array<double, 3>{1, 1, 1}) used.push_back("KHR_materials_specular");
  if (m.ior != 1.5) used.push_back("KHR_materials_ior");
  if (m.HasSheen()) used.push_back("KHR_materials_sheen");
  if (m.iridescence > 0.0) used.push_back("KHR_materials_iridescence");
  if (m.anisotropyStrength > 0.0) used.push_back("KHR_materials_anisotropy");
  if (m.transmission > 0.0) used.push_back("KHR_materials_transmission");
  if (m.clearcoat > 0.0) used.push_back("KHR_materials_clearcoat");
  if (m.thickness > 0.0) used.push_back("KHR_materials_volume");
  if (!used.empty()) w.Json()["extensionsUsed"] = used;
  return w;
}

ErrorStats Compare(const std::vector<glm::dvec3>& fast, const std::vector<glm::dvec3>& exact,
                   const color::CpuTransform& compat, const color::CpuTransform& standard) {
  ErrorStats s;
  const std::size_t n = fast.size();
  if (n == 0) return s;
  double sumF = 0, sumE = 0;
  std::vector<double> rel(n);
  double madC = 0, madS = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double yf = Luminance(fast[i]), ye = Luminance(exact[i]);
    sumF += yf;
    sumE += ye;
    rel[i] = std::abs(yf - ye) / std::max(ye, 1e-12);
    for (int view = 0; view < 2; ++view) {
      const color::CpuTransform& t = view == 0 ? compat : standard;
      const glm::vec3 df = t.Apply(glm::vec3(fast[i])), de = t.Apply(glm::vec3(exact[i]));
      double d = 0;
      for (int c = 0; c < 3; ++c) d += std::abs(double(std::clamp(df[c], 0.0f, 1.0f)) - std::clamp(de[c], 0.0f, 1.0f));
      (view == 0 ? madC : madS) += d / 3.0;
    }
  }
  s.meanRatio = sumE > 0 ? sumF / sumE : 0;
  double relSum = 0;
  for (double r : rel) relSum += r;
  s.relMean = relSum / n;
  std::sort(rel.begin(), rel.end());
  s.relMedian = rel[n / 2];
  s.relP99 = rel[std::min(n - 1, std::size_t(0.99 * n))];
  s.madCompat = madC / n * 255.0;
  s.madStandard = madS / n * 255.0;
  return s;
}

// Mean signed display difference x 255 (view: Khronos SR Compat) of `values` (display
// values in 0..1, RGB) from the exact linear answers.
double DisplayBias(const std::vector<glm::dvec3>& display, const std::vector<glm::dvec3>& exact, const color::CpuTransform& compat,
                   double* mad) {
  double bias = 0.0, abs = 0.0;
  for (std::size_t i = 0; i < display.size(); ++i) {
    const glm::vec3 de = compat.Apply(glm::vec3(exact[i]));
    for (int c = 0; c < 3; ++c) {
      const double d = display[i][c] - std::clamp(double(de[c]), 0.0, 1.0);
      bias += d;
      abs += std::abs(d);
    }
  }
  const double n = std::max<double>(1.0, double(display.size()) * 3.0);
  if (mad) *mad = abs / n * 255.0;
  return bias / n * 255.0;
}

}  // namespace

std::string CaseFileStem(const std::string& name) {
  std::string s = name;
  for (char& ch : s) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-') ch = '_';
  }
  return s;
}

Expected<HarnessEnvironment> LoadHarnessEnvironment(const std::string& name, const std::string& file) {
  auto img = io::ReadRgbImage(file);
  if (!img) return img.error();
  HarnessEnvironment e;
  e.name = name;
  e.file = file;
  e.image = {img->width, img->height, std::move(img->pixels)};
  e.real = true;
  return e;
}

std::vector<HarnessEnvironment> SyntheticEnvironments(int width, int height) {
  using namespace gl::exact;
  std::vector<HarnessEnvironment> out;
  out.push_back({"uniform", {}, MakeUniformEnvironment(width, height, glm::vec3(1.0f)), false});
  out.push_back({"gradient", {}, MakeGradientEnvironment(width, height, glm::vec3(1.6f, 1.8f, 2.2f), glm::vec3(0.1f, 0.08f, 0.06f)), false});
  // Suns on a dim sky: near the zenith, mid elevation, near the horizon; 1 to 40 texels across.
  // The total sun power is held near that of royal_esplanade's (about 60 % of the energy).
  const struct { const char* name; double theta; int size; } suns[] = {
      {"sun zenith 1px", 10.0, 1}, {"sun zenith 3px", 10.0, 3}, {"sun mid 3px", 45.0, 3}, {"sun mid 10px", 45.0, 10},
      {"sun horizon 3px", 80.0, 3}, {"sun mid 40px", 45.0, 40}};
  for (const auto& s : suns) {
    const double omega = TexelSolidAngle(int(s.theta / 180.0 * height), width, height) * s.size * s.size;
    const float radiance = float(2.0 * 4.0 * 3.14159265358979 * 0.2 / omega * 0.25);
    out.push_back({s.name, {}, MakeSunEnvironment(width, height, glm::vec3(0.2f, 0.25f, 0.3f), s.theta, 0.25, s.size, glm::vec3(radiance)), false});
  }
  return out;
}

std::vector<Material> HarnessMaterials() {
  auto make = [](const char* kind, std::array<double, 3> base, double metallic, double roughness) {
    char name[64];
    std::snprintf(name, sizeof name, "%s r%.2f", kind, roughness);
    Material m;
    m.name = name;
    m.baseColor = base;
    m.metallic = metallic;
    m.roughness = roughness;
    return m;
  };
  std::vector<Material> m;
  Material lambert;
  lambert.name = "lambert";
  lambert.specularWeight = 0.0;
  m.push_back(lambert);
  const double roughness[] = {0.0, 0.05, 0.1, 0.3, 0.6, 0.8, 1.0};
  for (double r : roughness) m.push_back(make("dielectric", {0.8, 0.8, 0.8}, 0.0, r));
  for (double r : roughness) m.push_back(make("metal", {1.0, 1.0, 1.0}, 1.0, r));
  m.push_back(make("gold", {1.0, 0.766, 0.336}, 1.0, 0.3));
  // KHR_materials_sheen over a rough dielectric (velvet: base 0.2, sheen 1) and over a metal.
  for (double sr : {0.3, 0.8}) {
    Material velvet = make("velvet", {0.2, 0.2, 0.2}, 0.0, 0.8);
    velvet.sheenColor = {1.0, 1.0, 1.0};
    velvet.sheenRoughness = sr;
    velvet.name = "velvet sheen r" + std::string(sr == 0.3 ? "0.30" : "0.80");
    m.push_back(velvet);
  }
  Material sheenMetal = make("metal", {1.0, 0.766, 0.336}, 1.0, 0.5);
  sheenMetal.sheenColor = {0.6, 0.6, 1.0};
  sheenMetal.sheenRoughness = 0.5;
  sheenMetal.name = "sheen over gold r0.50";
  m.push_back(sheenMetal);
  // KHR_materials_pbrSpecularGlossiness: a tinted specular over a blue diffuse, and a
  // "metal" of the workflow (no diffuse, gold F0), both dielectrics of a colored F0.
  Material tinted = make("specgloss tinted", {0.1, 0.15, 0.4}, 0.0, 0.3);
  tinted.specularColor = {12.5, 7.5, 2.5};  // F0 (0.5, 0.3, 0.1)
  tinted.specularGlossiness = true;
  tinted.name = "specgloss tinted r0.30";
  m.push_back(tinted);
  Material sgGold = make("specgloss gold", {0.0, 0.0, 0.0}, 0.0, 0.2);
  sgGold.specularColor = {25.0, 19.15, 8.4};  // F0 (1, 0.766, 0.336)
  sgGold.specularGlossiness = true;
  sgGold.name = "specgloss gold r0.20";
  m.push_back(sgGold);
  // KHR_materials_iridescence: a soap-film-like layer (IOR 1.3, 400 nm) over a dark
  // dielectric, and a film of IOR 1.8, 300 nm over a glossy metal.
  Material filmDielectric = make("iridescent dielectric", {0.05, 0.05, 0.05}, 0.0, 0.3);
  filmDielectric.iridescence = 1.0;
  m.push_back(filmDielectric);
  Material filmMetal = make("iridescent metal", {0.9, 0.9, 0.9}, 1.0, 0.2);
  filmMetal.iridescence = 1.0;
  filmMetal.iridescenceIor = 1.8;
  filmMetal.iridescenceThickness = 300.0;
  m.push_back(filmMetal);
  // KHR_materials_anisotropy: a brushed metal along the sphere's tangent (the UV sphere's u),
  // and a dielectric whose direction is rotated 0.5 rad toward the bitangent.
  Material brushed = make("brushed metal", {0.95, 0.95, 0.95}, 1.0, 0.3);
  brushed.anisotropyStrength = 0.8;
  m.push_back(brushed);
  Material across = brushed;
  across.anisotropyRotation = 1.5707963267948966;
  across.name = "brushed metal r0.30 rotated 90";
  m.push_back(across);
  Material anisoDielectric = make("anisotropic dielectric", {0.1, 0.2, 0.5}, 0.0, 0.4);
  anisoDielectric.anisotropyStrength = 0.6;
  anisoDielectric.anisotropyRotation = 0.5;
  m.push_back(anisoDielectric);
  // KHR_materials_transmission, thin-walled: clear glass (smooth and glossy) and a frosted,
  // tinted one, half transmissive.
  for (double r : {0.0, 0.2}) {
    Material glass = make("thin glass", {1.0, 1.0, 1.0}, 0.0, r);
    glass.transmission = 1.0;
    m.push_back(glass);
  }
  Material frosted = make("frosted tinted glass", {0.9, 0.5, 0.3}, 0.0, 0.5);
  frosted.transmission = 0.6;
  m.push_back(frosted);
  // KHR_materials_volume: solid smooth glass spheres (the exact answer traced through the
  // sphere), clear and attenuated toward blue; the fast path is given the sphere's mean chord,
  // 4/3, as the thickness.
  Material solid = make("solid glass", {1.0, 1.0, 1.0}, 0.0, 0.0);
  solid.transmission = 1.0;
  solid.thickness = 4.0 / 3.0;
  m.push_back(solid);
  Material blueSolid = solid;
  blueSolid.name = "solid blue glass r0.00";
  blueSolid.attenuationColor = {0.4, 0.7, 0.95};
  blueSolid.attenuationDistance = 1.0;
  m.push_back(blueSolid);
  // KHR_materials_clearcoat: a glossy coat alone (over a black base without specular: a
  // glossy dielectric lobe with nothing under it), over a rough red paint (what the base
  // keeps under the coat's Fresnel at V.H), and a rough coat over a glossy metal (the coat's
  // lobe and the base's read the environment at different widths).
  auto coated = [&](const char* name, std::array<double, 3> base, double metallic, double baseRoughness, double coatRoughness) {
    Material c = make(name, base, metallic, baseRoughness);
    c.clearcoat = 1.0;
    c.clearcoatRoughness = coatRoughness;
    char full[96];
    std::snprintf(full, sizeof full, "%s coat r%.2f", c.name.c_str(), coatRoughness);
    c.name = full;
    return c;
  };
  m.push_back(coated("clear", {0.0, 0.0, 0.0}, 0.0, 1.0, 0.1));
  m.back().specularWeight = 0.0;
  m.back().name = "clear coat r0.10 over black";
  m.push_back(coated("red paint", {0.6, 0.05, 0.05}, 0.0, 0.5, 0.1));
  m.push_back(coated("metal", {1.0, 1.0, 1.0}, 1.0, 0.1, 0.5));
  return m;
}

struct ExactHarness::State {
  HarnessOptions options;
  fs::path tmp;
  color::CpuTransform compat, standard;
  gl::exact::SphereView view;
  std::vector<std::pair<int, int>> pixels;  // the compared lattice
  std::vector<glm::dvec3> normals, views;
  ~State() {
    std::error_code ec;
    if (!tmp.empty()) fs::remove_all(tmp, ec);
  }
};

// The compared pixels of one case, one row each (HarnessOptions::dumpDir).
static Expected<void> DumpPixels(const std::string& dumpDir, const gl::exact::SphereView& view, const std::vector<std::pair<int, int>>& pixels,
                          const color::CpuTransform& compat, const std::string& env, const std::string& material,
                          const std::vector<glm::dvec3>& fast, const std::vector<glm::dvec3>& exact) {
  const fs::path dir = fs::path(dumpDir) / CaseFileStem(env);
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path file = dir / (CaseFileStem(material) + ".tsv");
  std::FILE* f = ec ? nullptr : std::fopen(file.string().c_str(), "w");
  if (!f) return MakeError(ErrorCode::ImageIO, file.string() + ": cannot write the pixel dump");
  std::fprintf(f, "# x\ty\tNdotV\texact_r\texact_g\texact_b\tfast_r\tfast_g\tfast_b\tdisplay_mad_x255\n");
  for (std::size_t i = 0; i < fast.size(); ++i) {
    glm::dvec3 n, v;
    view.Pixel(pixels[i].first, pixels[i].second, n, v);
    const glm::vec3 df = compat.Apply(glm::vec3(fast[i])), de = compat.Apply(glm::vec3(exact[i]));
    double d = 0;
    for (int c = 0; c < 3; ++c) d += std::abs(double(std::clamp(df[c], 0.0f, 1.0f)) - std::clamp(de[c], 0.0f, 1.0f));
    std::fprintf(f, "%d\t%d\t%.5f\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.6g\t%.4f\n", pixels[i].first, pixels[i].second, glm::dot(n, v),
                 exact[i].x, exact[i].y, exact[i].z, fast[i].x, fast[i].y, fast[i].z, d / 3.0 * 255.0);
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok) return MakeError(ErrorCode::ImageIO, file.string() + ": cannot write the pixel dump");
  return {};
}

ExactHarness::ExactHarness() = default;
ExactHarness::~ExactHarness() = default;

Expected<void> ExactHarness::Init(const HarnessOptions& options) {
  _s = std::make_unique<State>();
  _s->options = options;
  auto cfg = color::ColorConfig::Load("");
  if (!cfg) return cfg.error();
  const std::string linear = color::FindLinearRec709(*cfg);
  auto compat = cfg->GetDisplayTransformCpu(linear, "sRGB", "Khronos SR Compat");
  if (!compat) return compat.error();
  auto standard = cfg->GetDisplayTransformCpu(linear, "sRGB", "Standard");
  if (!standard) return standard.error();
  _s->compat = *compat;
  _s->standard = *standard;
  _s->view.width = _s->view.height = options.size;
  const int stride = std::max(1, options.stride);
  for (int y = stride / 2; y < options.size; y += stride) {
    for (int x = stride / 2; x < options.size; x += stride) {
      glm::dvec3 n, v;
      if (!_s->view.Pixel(x, y, n, v) || glm::dot(n, v) <= options.minNdotV) continue;
      _s->pixels.push_back({x, y});
      _s->normals.push_back(n);
      _s->views.push_back(v);
    }
  }
  // One folder per harness: another one's destructor (which removes its folder) must not take
  // this one's environment files with it.
  static std::atomic<int> instances{0};
  _s->tmp = fs::temp_directory_path() / ("hdgltf-exact-" + std::to_string(::getpid()) + "-" + std::to_string(instances++));
  fs::create_directories(_s->tmp);
  return {};
}

Expected<std::vector<CaseResult>> ExactHarness::Run(const HarnessEnvironment& env, const std::vector<Material>& materials) {
  State& s = *_s;
  // The file the renderer reads: synthetic environments are written as float EXR.
  std::string file = env.file;
  if (file.empty()) {
    file = (s.tmp / "env.exr").string();
    io::ImageLayer layer{"color", {"R", "G", "B"}, 3, env.image.rgb};
    if (auto ok = io::WriteImage(file, env.image.width, env.image.height, {layer}, {}, ""); !ok) return ok.error();
  }
  // The exact answers, every material per pixel in one pass over the texels: at the pixel
  // centres, and where the fast path shades every MSAA sample, the mean over the driver's
  // sample positions (what its resolved pixel averages), taken once its first frame says
  // where they are.
  const gl::exact::ExactIntegrator exact(env.image, gl::exact::WorldToImage(kRotation), 1.0);
  std::vector<std::vector<glm::dvec3>> exactPx, exactSamples;
  auto centres = [&]() -> const std::vector<std::vector<glm::dvec3>>& {
    if (exactPx.empty()) {
      exactPx.resize(s.pixels.size());
      tbb::parallel_for(std::size_t(0), s.pixels.size(), [&](std::size_t i) {
        exactPx[i] = exact.Radiance(materials, s.normals[i], s.views[i], gl::exact::UvSphereTangent(s.normals[i]));
      });
    }
    return exactPx;
  };
  const bool perSample = s.options.msaa > 1 && s.options.sampleShading;
  auto atSamples = [&](const std::vector<glm::vec2>& positions) -> const std::vector<std::vector<glm::dvec3>>& {
    if (exactSamples.empty()) {
      exactSamples.resize(s.pixels.size());
      tbb::parallel_for(std::size_t(0), s.pixels.size(), [&](std::size_t i) {
        std::vector<glm::dvec3> sum(materials.size(), glm::dvec3(0.0));
        int taken = 0;
        for (const glm::vec2& p : positions) {
          glm::dvec3 n, v;
          // GL's positions count up from the pixel's lower edge; the view's rows run down.
          if (!s.view.Pixel(s.pixels[i].first, s.pixels[i].second, n, v, p.x, 1.0 - p.y)) continue;
          const std::vector<glm::dvec3> l = exact.Radiance(materials, n, v, gl::exact::UvSphereTangent(n));
          for (std::size_t k = 0; k < l.size(); ++k) sum[k] += l[k];
          ++taken;
        }
        for (glm::dvec3& l : sum) l /= double(std::max(taken, 1));
        exactSamples[i] = std::move(sum);
      });
    }
    return exactSamples;
  };

  std::vector<CaseResult> out;
  for (std::size_t k = 0; k < materials.size(); ++k) {
    const fs::path glb = s.tmp / "sphere.glb";
    if (!SphereScene(materials[k], s.view.distance, s.view.yfov).Write(glb.string())) {
      return MakeError(ErrorCode::ImageIO, glb.string() + ": cannot write the harness scene");
    }
    if (!s.options.exportDir.empty()) {
      std::error_code ec;
      fs::create_directories(s.options.exportDir, ec);
      fs::copy_file(glb, fs::path(s.options.exportDir) / (CaseFileStem(materials[k].name) + ".glb"), fs::copy_options::overwrite_existing, ec);
      if (ec) return MakeError(ErrorCode::ImageIO, s.options.exportDir + ": cannot export the harness scene: " + ec.message());
    }
    cli::RenderOptions ro;
    ro.width = ro.height = s.options.size;
    ro.msaa = s.options.msaa;
    ro.sampleShading = s.options.sampleShading;
    ro.aovs = {"color"};
    ro.displayColor = false;
    ro.environmentMap = file;
    ro.environmentRotation = float(kRotation);
    ro.environmentCubeSize = s.options.cubeSize;
    ro.environmentSamples = s.options.samples;
    ro.environmentSpecularSamples = s.options.specularSamples;
    CaseResult r;
    r.environment = env.name;
    r.material = materials[k].name;
    r.real = env.real;
    r.pixels = int(s.pixels.size());
    std::vector<glm::dvec3> exactK;
    auto exactOf = [&](const std::vector<std::vector<glm::dvec3>>& all) {
      std::vector<glm::dvec3> e(s.pixels.size());
      for (std::size_t i = 0; i < s.pixels.size(); ++i) e[i] = all[i][k];
      return e;
    };
    for (int pass = 0; pass < (s.options.referenceSamples > 0 ? 2 : 1); ++pass) {
      cli::Host host(s.options.registry ? *s.options.registry : PluginRegistry::GetInstance());
      if (auto ok = host.Open(SceneSource{glb.string(), nullptr, {}}, {}); !ok) return ok.error();
      if (auto ok = host.CreateRenderer(); !ok) return ok.error();
      cli::RenderOptions o = ro;
      if (pass == 1) o.referenceSamples = s.options.referenceSamples;
      o.referenceTracesVolumes = s.options.referenceTracesVolumes;
      // At the pixel centres, where the exact answer is taken (a mirror or a lens maps a
      // pixel's footprint onto a wide cone of the environment: averaged over it, a small
      // bright source is seen by pixels whose centres miss it).
      o.referencePixelJitter = false;
      const auto t0 = std::chrono::steady_clock::now();
      auto frame = host.Render(o);
      if (!frame) return frame.error();
      if (pass == 0) r.renderMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const cli::Frame::Aov* color = nullptr;
      for (const auto& a : frame->aovs) {
        if (a.name == "color") color = &a;
      }
      if (!color) return MakeError(ErrorCode::Unsupported, "harness: no color AOV");
      std::vector<glm::dvec3> px(s.pixels.size());
      for (std::size_t i = 0; i < s.pixels.size(); ++i) {
        const float* c = &color->pixels[(std::size_t(s.pixels[i].second) * s.options.size + s.pixels[i].first) * color->channels];
        px[i] = glm::dvec3(c[0], c[1], c[2]);
      }
      std::vector<glm::vec2> positions;
      if (pass == 0 && perSample) {
        const auto stats = host.GetRenderDelegate()->GetRenderStats();
        auto it = stats.find("samplePositions");
        if (it != stats.end()) {
          if (const auto* p = ValueGet<ValueArray<glm::vec2>>(it->second)) positions = p->vector();
        }
      }
      const bool footprint = positions.size() > 1;
      exactK = exactOf(footprint ? atSamples(positions) : centres());
      if (pass == 0) r.exactPoints = footprint ? int(positions.size()) : 1;
      const ErrorStats e = Compare(px, exactK, s.compat, s.standard);
      if (pass == 0) {
        r.fast = e;
        std::vector<glm::dvec3> display(px.size());
        for (std::size_t i = 0; i < px.size(); ++i) {
          const glm::vec3 d = s.compat.Apply(glm::vec3(px[i]));
          display[i] = glm::clamp(glm::dvec3(d), 0.0, 1.0);
        }
        r.fastBias = DisplayBias(display, exactK, s.compat, nullptr);
        if (!s.options.dumpDir.empty()) {
          if (auto ok = DumpPixels(s.options.dumpDir, s.view, s.pixels, s.compat, env.name, materials[k].name, px, exactK); !ok) return ok.error();
        }
      } else {
        r.reference = e;
        r.hasReference = true;
        r.referenceSamples = frame->referenceSamples;
      }
    }
    // Another renderer's image of the same scene, where one was made.
    if (!s.options.externalDir.empty()) {
      const fs::path png = fs::path(s.options.externalDir) / CaseFileStem(env.name) / (CaseFileStem(materials[k].name) + ".png");
      if (fs::exists(png)) {
        auto img = io::ReadRgbImage(png.string());
        if (!img) return img.error();
        if (img->width != s.options.size || img->height != s.options.size) {
          return MakeError(ErrorCode::InvalidValue, "harness: the external image is not " + std::to_string(s.options.size) + " pixels square",
                           png.string());
        }
        std::vector<glm::dvec3> display(s.pixels.size());
        for (std::size_t i = 0; i < s.pixels.size(); ++i) {
          const float* p = &img->pixels[(std::size_t(s.pixels[i].second) * std::size_t(img->width) + std::size_t(s.pixels[i].first)) * 3];
          display[i] = glm::dvec3(p[0], p[1], p[2]);
        }
        r.externalBias = DisplayBias(display, exactOf(centres()), s.compat, &r.externalMad);
        r.hasExternal = true;
      }
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace hdgltf::harness

#pragma once
// The exact-integral harness: renders a unit sphere of one material under an environment
// with the GL fast path (and optionally the reference mode) and compares its pixels with the
// exact integral (render/gl/exactIntegral.h) at the same points (below). Used by
// `hdgltf bench render --exact` and by tests/render/exactIbl_test.cpp.
//   ExactHarness harness;
//   if (auto ok = harness.Init({}); !ok) ...;
//   auto env = LoadHarnessEnvironment("royal", "royal_esplanade_1k.hdr");
//   auto rows = harness.Run(*env, HarnessMaterials());
//
// Scene (docs/rendering.md#exact-integral): a 192 x 96 UV sphere of radius 1 at the origin, a
// perspective camera on +Z at 3.2 (yfov 0.7 rad), size x size pixels, one sample per pixel (options.msaa),
// the environment at rotation -90 degrees (the image read unrotated). Compared: interior
// pixels (exact n.v > minNdotV) on a stride x stride lattice, against the exact answer at
// the pixel centre, or shaded per MSAA sample, its mean over the driver's sample positions.
#include <memory>
#include <string>
#include <vector>

#include "exactIntegral.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/result.h"

namespace hdgltf::harness {

struct HarnessEnvironment {
  std::string name;
  std::string file;            ///< what the renderer reads (a synthetic one is written to a temp EXR)
  gl::exact::EquirectImage image;  ///< the same pixels, for the exact integral
  bool real = false;           ///< a captured HDRI (the 1 % / 1/255 targets apply)
};

/// Reads an HDRI with the renderer's own reader.
Expected<HarnessEnvironment> LoadHarnessEnvironment(const std::string& name, const std::string& file);
/// The synthetic set: uniform, vertical gradient, suns at three elevations and four sizes.
std::vector<HarnessEnvironment> SyntheticEnvironments(int width = 256, int height = 128);

/// The material set: Lambert; dielectric (base 0.8) and metal (base 1) at roughness 0, 0.05,
/// 0.1, 0.3, 0.6, 0.8, 1; gold (colored F0) at 0.3; three sheen layers (velvet r0.30/r0.80, sheen
/// over gold); two KHR_materials_pbrSpecularGlossiness dielectrics of a colored F0 (tinted r0.30,
/// gold r0.20), written as that extension; two KHR_materials_iridescence films (over a dark
/// dielectric r0.30 and a grey metal r0.20); KHR_materials_anisotropy lobes (brushed metal
/// r0.30 along the tangent at strength 0.8, and rotated 90 degrees; anisotropic dielectric
/// r0.40, strength 0.6, rotated 0.5 rad).
std::vector<gl::exact::Material> HarnessMaterials();

struct ErrorStats {
  double meanRatio = 0;      ///< mean fast luminance / mean exact luminance
  double relMean = 0, relMedian = 0, relP99 = 0;  ///< per-pixel |dY| / Y_exact
  double madCompat = 0;      ///< mean |display difference| x 255, "Khronos SR Compat" view
  double madStandard = 0;    ///< the same in the "Standard" view
};

struct CaseResult {
  std::string environment, material;
  bool real = false;
  int pixels = 0;
  /// Points per pixel the fast path's exact answer averages: the MSAA sample positions when
  /// every sample is shaded (HarnessOptions::msaa, sampleShading), else 1 (the centre).
  int exactPoints = 1;
  double renderMs = 0;
  ErrorStats fast;
  bool hasReference = false;
  ErrorStats reference;
  int referenceSamples = 0;
  /// The other renderer's image (HarnessOptions::externalDir), in display values: the mean
  /// absolute and the mean signed difference x 255 from the exact answer in the same view.
  bool hasExternal = false;
  double externalMad = 0, externalBias = 0;
  /// The fast path's mean signed display difference x 255 (its bias in that view).
  double fastBias = 0;
};

/// "metal r0.30" -> "metal_r0.30": the file stem of a material's (or environment's) files.
std::string CaseFileStem(const std::string& name);

struct HarnessOptions {
  int size = 128;
  int stride = 4;
  double minNdotV = 0.3;
  int referenceSamples = 0;  ///< > 0: also render the reference mode at this many samples
  bool referenceTracesVolumes = true;  ///< false: the reference reads volumes through the fast path's screen-space model
  int cubeSize = 128, samples = 64;  ///< the fast path's environment knobs
  int specularSamples = 64;          ///< its specular samples per shaded sample (0: the split sum)
  int msaa = 1;                      ///< samples per pixel (`hdgltf render` uses 4)
  bool sampleShading = true;         ///< with msaa > 1: shade every sample (false: once per pixel, `--msaa-pixel-shading`)
  /// Non-empty: each case's sphere scene is also written to this folder as MATERIAL.glb
  /// (CaseFileStem), for another renderer to render (testenv/khronos/exact.sh).
  std::string exportDir;
  /// Non-empty: each case's compared pixels are written to DIR/ENV/MATERIAL.tsv, one row a
  /// pixel: x, y, N.V at its centre, the exact and the fast linear RGB, and the mean absolute
  /// display difference x 255 (Khronos SR Compat), for finding where a case's error lies.
  std::string dumpDir;
  /// Non-empty: images another renderer made of those scenes, ENV/MATERIAL.png in this
  /// folder, display-referred in the `Khronos SR Compat` view's encoding (8 bits), compared
  /// with the exact answer at the same pixels where present (CaseResult::external).
  std::string externalDir;
  PluginRegistry* registry = nullptr;  ///< held weakly; null: PluginRegistry::GetInstance()
};

class ExactHarness {
 public:
  ExactHarness();
  ~ExactHarness();
  Expected<void> Init(const HarnessOptions& options);
  /// Every material under `env`; one pass of the exact integral serves all materials.
  Expected<std::vector<CaseResult>> Run(const HarnessEnvironment& env, const std::vector<gl::exact::Material>& materials);

 private:
  struct State;
  std::unique_ptr<State> _s;
};

}  // namespace hdgltf::harness

#pragma once
// GlEnvironment: image-based lighting resources on the GPU, built from an equirectangular
// image (or the default sky-over-ground environment) and cached until a setting changes.
//   GlEnvironment env;
//   if (auto ok = env.Prepare(settings, toWorking); !ok) ...;
//   env.Bind(firstUnit);   // then set the samplers' uniforms to firstUnit + kUnit...
//
// Orientation (documented in docs/rendering.md): a world direction d is rotated about +Y by
// the environment rotation (plus 90 degrees, so that rotation 0 matches the Khronos Sample
// Renderer's default of 90), giving e; the image is looked up at
//   u = 0.5 + atan2(e.z, e.x) / (2 pi),  v = acos(e.y) / pi  (v = 0 is the image's top row).
//
// What is built (only what the render uses; docs/rendering.md#image-based-lighting):
// - the equirect image (float, mipmapped): background, mirrors (roughness 0 reads it
//   directly, blended with the sampled lobe up to the source cube's texel, or with the split
//   sum's glossy chain up to its first level) and the reference mode;
// - on the CPU (ComputeEnvironmentData, in the background from Prefetch): the environment's
//   lights, its brightest blocks (a sun), taken out of the image and shaded per pixel with
//   the exact BRDF; from what remains, an energy-exact source cube (cubeSize, full mip chain;
//   the per-pixel specular lobe reads it, environmentGlsl.cpp hdEnvSpecularSampled)
//   and 64 x 32 coarse cells with their energies and centroids;
// - for the split sum (environmentSpecularSamples 0, --ibl-multiscatter) and clearcoat:
//   the glossy chain: mip m of size max(cubeSize / 2, 16) / 2^m, down to 16 x 16, prefiltered with GGX
//   importance samples (Hammersley, `samples` per texel, each read from the source mip that
//   matches its solid angle) at the alpha whose lobe spans about one of its texels;
// - the rough layers: a cube-map array, 6 layers of 16 x 16 from the chain's last roughness
//   to 1, prefiltered the same way;
// - a 16 x 16 diffuse irradiance cubemap summed exactly over the coarse cells;
// - the split-sum BRDF table with the diffuse Fresnel term (GenerateBrdfLut, lutSize^2);
// - for the reference mode only: the luminance CDFs that importance-sample the environment.
#include <future>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "environmentCube.h"
#include "glResources.h"
#include "hdgltf/schema/result.h"

namespace hdgltf::gl {

struct EnvironmentSettings {
  std::string file;     ///< .hdr/.exr (any image OIIO reads); empty: the default environment
  int cubeSize = 128;   ///< source cube size (power of two, 16..2048); the glossy chain starts at half
  int samples = 64;     ///< importance samples per prefiltered texel (specular and diffuse)
  int lutSize = 64;     ///< BRDF table size (its samples: kBrdfLutSamples per entry)
  bool reference = false;  ///< also build the sampling CDFs for the reference mode
  bool operator==(const EnvironmentSettings& o) const {
    return file == o.file && cubeSize == o.cubeSize && samples == o.samples && lutSize == o.lutSize &&
           reference == o.reference;
  }
};

/// The split-sum BRDF table of `size` (GenerateBrdfLut at kBrdfLutSamples): the default
/// size's built in at build time, others computed on first use and cached per process.
std::vector<glm::vec3> BrdfLut(int size);

/// The default environment when no --env is given: a soft blue sky over a warm ground
/// (linear Rec.709; the horizon blends over +-0.02 in the direction's y), as an equirect image.
std::vector<float> DefaultEnvironmentImage(int width, int height);

/// What the GPU resources are built from, on the CPU: the lights taken out of the image
/// (ExtractEnvironmentLights), and from what remains the energy-exact source cube and the
/// coarse cells the wide lobes are summed over. The source cube's A holds the luminance of
/// the extended lights' texels over the largest; `extendedColor` is the RGB of one unit of A
/// (their RGB energy per unit of luminance energy times that largest; 0 without one), so that
/// A x extendedColor is their radiance. `compactSpread` is, per texel of the image, the spread
/// alpha of the compact (not extended) light that took it, 0 elsewhere (the image's A on the
/// GPU holds those texels' luminance, so that a lobe's mirror-like part can leave a share of
/// them to the lights; cleared once uploaded); `compactLightSpread` the compact lights'
/// spread, their energy-weighted mean, which sets that share.
struct EnvironmentData {
  std::vector<EnvironmentLight> lights;
  CubeLevels cube;
  std::vector<EnvironmentPatch> patches;
  glm::vec3 extendedColor{0.0f};
  std::vector<float> compactSpread;
  float compactLightSpread = 0.0f;
};
EnvironmentData ComputeEnvironmentData(std::vector<float> rgb, int width, int height, int cubeSize);
/// Applies a linear color conversion (linear Rec.709 -> working space) to every radiance in `d`.
void ToWorkingSpace(EnvironmentData& d, const glm::mat3& toWorking);

/// Environment rotation about +Y (degrees) as the matrix taking world directions to the
/// image's frame (see the orientation note above).
glm::mat3 EnvironmentRotation(float degrees);

class GlEnvironment {
 public:
  // Texture units (offsets from the first unit given to Bind).
  static constexpr int kUnitSpecular = 0, kUnitIrradiance = 1, kUnitLut = 2, kUnitEquirect = 3, kUnitMarginal = 4,
                       kUnitConditional = 5, kUnitDensity = 6, kUnitRough = 7, kUnitSource = 8, kUnitCount = 9;

  /// Builds what `s` needs, reusing whatever is unchanged (the decoded image, the table).
  /// `toWorking` converts the image (linear Rec.709) into the working space.
  /// Errors: unreadable or oversized image file, shader compile failure.
  Expected<void> Prepare(const EnvironmentSettings& s, const glm::mat3& toWorking);
  /// Starts the CPU part of a later Prepare(s) in the background: reading (or generating)
  /// the image with its cube data, and the BRDF table (no GL). Prepare takes the results
  /// when they match.
  void Prefetch(const EnvironmentSettings& s);
  /// Binds the textures to units firstUnit + kUnit*.
  void Bind(int firstUnit) const;

  /// Lights taken out of the image (ExtractEnvironmentLights' maxLights) and the extended
  /// ones' parts (its maxParts); the shaders' HD_MAX_ENV_LIGHTS is their sum.
  static constexpr int kMaxLights = 32;
  static constexpr int kMaxLightParts = 48;
  int GetSpecularMipCount() const { return _mipCount; }
  /// The energy-exact source cube (the image less its lights): size and mip levels.
  int GetSourceSize() const { return _settings.cubeSize; }
  int GetSourceLevels() const { return int(_data.cube.levels.size()); }
  /// GGX alpha of each mip of the glossy chain (increasing); the rough layers run from
  /// roughness sqrt(last) to 1 in GetRoughLayers() steps.
  const std::vector<float>& GetGlossyAlphas() const { return _glossyAlphas; }
  int GetRoughLayers() const;
  /// The environment's lights (image frame, working space; intensity not applied).
  const std::vector<EnvironmentLight>& GetLights() const { return _data.lights; }
  /// RGB (working space) of the extended lights per unit of the source cube's A.
  glm::vec3 GetExtendedColor() const { return _data.extendedColor; }
  /// The compact lights' spread alpha (energy-weighted mean; 0 without one).
  float GetCompactLightSpread() const { return _data.compactLightSpread; }
  /// W*H / (2 pi^2 * sum of weight * sin(theta)): pdf = weight * sin(theta_row)/sin(theta) * this,
  /// where a texel's weight is the largest luminance of its 3x3 neighbourhood (the density
  /// texture), so the bilinearly filtered radiance never exceeds what the density expects.
  float GetPdfScale() const { return _pdfScale; }
  int GetWidth() const { return _width; }
  int GetHeight() const { return _height; }
  /// Milliseconds the last Prepare spent building GPU resources (0 when all was cached).
  double GetLastPrepareMs() const { return _lastPrepareMs; }
  int GetBuildCount() const { return _builds; }
  /// Estimated memory it holds, CPU and GPU (the image and its mips, the source cube with its
  /// CPU copy, the prefiltered maps): what an environment cache budgets for.
  std::size_t GetResidentBytes() const;

 private:
  Expected<void> EnsurePrograms();
  void UploadEquirect();
  void BuildCubes(int cubeSize, int samples);
  void BuildCdf();

  EnvironmentSettings _settings;
  bool _valid = false;
  glm::mat3 _toWorking{1.0f};
  std::string _loadedFile = "\x01";  // what _image holds
  int _width = 0, _height = 0;
  std::vector<float> _image;  // RGB, working space
  struct LoadedImage {
    Expected<void> status;
    int width = 0, height = 0;
    std::vector<float> pixels;
    EnvironmentData data;   // built for dataCubeSize (0: not built)
    int dataCubeSize = 0;
  };
  struct Pending {
    std::string file;
    int lutSize = 0;
    std::future<LoadedImage> image;              // invalid when the image is loaded already
    std::future<std::vector<glm::vec3>> lut;     // invalid when the table is built
  };
  std::optional<Pending> _pending;
  /// Reads `file`; with cubeSize > 0 also builds its EnvironmentData (in linear Rec.709).
  static LoadedImage LoadImage(const std::string& file, int cubeSize);
  int _lutSizeBuilt = 0;
  int _mipCount = 1;
  std::vector<float> _glossyAlphas{1.0f};
  float _roughStart = 1.0f;
  float _pdfScale = 0.0f;
  double _lastPrepareMs = 0.0;
  int _builds = 0;
  bool _cdfBuilt = false;
  EnvironmentData _data;
  int _dataCubeSize = 0;  // what _data was built for (0: not built)
  TextureHandle _equirect, _source, _specular, _irradiance, _lut, _marginal, _conditional, _density, _patchEnergy, _patchDir, _rough;
  ProgramHandle _filter;
  FramebufferHandle _fbo;
  VertexArrayHandle _vao;
};

}  // namespace hdgltf::gl

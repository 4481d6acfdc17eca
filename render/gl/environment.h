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
// What is built (only what the render uses):
// - the equirect image (float, mipmapped): background, the reference mode and the cube source;
// - a source cubemap (cubeSize, full mip chain) resampled from it;
// - the GGX-prefiltered specular cubemap: mip m holds perceptual roughness m / (mips - 1),
//   mips run down to 16x16 (as the Khronos renderer's). Below roughness 0.5 each texel
//   integrates `samples` GGX importance samples (Hammersley), each read from the source mip
//   whose texel solid angle matches the sample's PDF (no fireflies from undersampling a
//   bright texel); from 0.5 up, lobes are wide enough to sum D(h) N.L over every texel of
//   the image downsampled to 64 texels across, exactly, with solid-angle weights;
// - a 32x32 diffuse irradiance cubemap, summed the same exact way (no sampling pattern, so
//   a sun counts with its energy wherever it is);
// - the split-sum BRDF table (GenerateBrdfLut, lutSize x lutSize);
// - for the reference mode only: the luminance CDFs that importance-sample the environment.
#include <future>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>

#include "glResources.h"
#include "hdgltf/schema/result.h"

namespace hdgltf::gl {

struct EnvironmentSettings {
  std::string file;     ///< .hdr/.exr (any image OIIO reads); empty: the default environment
  int cubeSize = 128;   ///< base size of the specular cubemap (power of two, 16..2048)
  int samples = 64;     ///< importance samples per prefiltered texel (specular and diffuse)
  int lutSize = 64;     ///< BRDF table size (its samples: 256 per entry)
  bool reference = false;  ///< also build the sampling CDFs for the reference mode
  bool operator==(const EnvironmentSettings& o) const {
    return file == o.file && cubeSize == o.cubeSize && samples == o.samples && lutSize == o.lutSize &&
           reference == o.reference;
  }
};

/// The default environment when no --env is given: a soft blue sky over a warm ground
/// (linear Rec.709; the horizon blends over +-0.02 in the direction's y), as an equirect image.
std::vector<float> DefaultEnvironmentImage(int width, int height);

/// Environment rotation about +Y (degrees) as the matrix taking world directions to the
/// image's frame (see the orientation note above).
glm::mat3 EnvironmentRotation(float degrees);

class GlEnvironment {
 public:
  // Texture units (offsets from the first unit given to Bind).
  static constexpr int kUnitSpecular = 0, kUnitIrradiance = 1, kUnitLut = 2, kUnitEquirect = 3, kUnitMarginal = 4,
                       kUnitConditional = 5, kUnitDensity = 6, kUnitCount = 7;

  /// Builds what `s` needs, reusing whatever is unchanged (the decoded image, the table).
  /// `toWorking` converts the image (linear Rec.709) into the working space.
  /// Errors: unreadable or oversized image file, shader compile failure.
  Expected<void> Prepare(const EnvironmentSettings& s, const glm::mat3& toWorking);
  /// Starts the CPU part of a later Prepare(s) in the background: reading the image file and
  /// generating the BRDF table (no GL). Prepare takes the results when they match.
  void Prefetch(const EnvironmentSettings& s);
  /// Binds the textures to units firstUnit + kUnit*.
  void Bind(int firstUnit) const;

  int GetSpecularMipCount() const { return _mipCount; }
  /// W*H / (2 pi^2 * sum of weight * sin(theta)): pdf = weight * sin(theta_row)/sin(theta) * this,
  /// where a texel's weight is the largest luminance of its 3x3 neighbourhood (the density
  /// texture), so the bilinearly filtered radiance never exceeds what the density expects.
  float GetPdfScale() const { return _pdfScale; }
  int GetWidth() const { return _width; }
  int GetHeight() const { return _height; }
  /// Milliseconds the last Prepare spent building GPU resources (0 when all was cached).
  double GetLastPrepareMs() const { return _lastPrepareMs; }
  int GetBuildCount() const { return _builds; }

 private:
  Expected<void> EnsurePrograms();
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
  };
  struct Pending {
    std::string file;
    int lutSize = 0;
    std::future<LoadedImage> image;              // invalid when the file is empty or loaded
    std::future<std::vector<glm::vec2>> lut;     // invalid when the table is built
  };
  std::optional<Pending> _pending;
  static LoadedImage LoadImage(const std::string& file);
  int _lutSizeBuilt = 0;
  int _mipCount = 1;
  float _pdfScale = 0.0f;
  double _lastPrepareMs = 0.0;
  int _builds = 0;
  bool _cdfBuilt = false;
  TextureHandle _equirect, _source, _specular, _irradiance, _lut, _marginal, _conditional, _density;
  ProgramHandle _toCube, _filter;
  FramebufferHandle _fbo;
  VertexArrayHandle _vao;
};

}  // namespace hdgltf::gl

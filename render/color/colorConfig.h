#pragma once
// OpenColorIO behind plain types: load a config (a file, $OCIO, or the one hdgltf ships),
// list displays and views, and build CPU processors and GPU shader programs (GLSL text +
// LUT data) for color-space conversions and display/view transforms. OCIO exceptions become
// Errors here; no OCIO type leaves this module.
//   auto cfg = ColorConfig::Load("");                 // $OCIO, else the shipped config
//   auto view = cfg->GetDisplayTransformCpu("lin_rec709", "sRGB", "Standard");
//   view->Apply(pixels, count, 4);
#include <memory>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>

#include "hdgltf/schema/result.h"

namespace hdgltf::color {

/// A CPU color transform. Thread safe.
class CpuTransform {
 public:
  /// Converts RGB in place (alpha untouched), `channels` 3 or 4 per pixel.
  void Apply(float* pixels, std::size_t pixelCount, int channels) const;
  glm::vec3 Apply(const glm::vec3& rgb) const;
  bool IsNoOp() const { return _noOp; }
  const std::string& GetCacheId() const { return _cacheId; }

 private:
  friend struct CpuTransformFactory;
  std::shared_ptr<const void> _cpu;  // OCIO::ConstCPUProcessorRcPtr
  bool _noOp = false;
  std::string _cacheId;
};

/// What a GPU pass needs to run a transform: GLSL defining `vec4 <functionName>(vec4)`,
/// and the LUT textures it samples (names as the GLSL declares them).
struct GpuShaderProgram {
  std::string glsl;
  std::string functionName;
  std::string cacheId;  ///< OCIO processor cache id: equal ids, same program
  struct Texture3D {
    std::string samplerName;
    int edge = 0;
    bool linear = true;
    std::vector<float> rgb;  ///< edge^3 RGB triplets, red fastest
  };
  struct Texture {
    std::string samplerName;
    int width = 0, height = 0;  ///< height 1 = a 1D LUT laid out as a row
    int channels = 3;           ///< 1 (red) or 3 (RGB)
    bool linear = true;
    std::vector<float> values;
  };
  std::vector<Texture3D> textures3d;
  std::vector<Texture> textures;
};

class ColorConfig {
 public:
  /// `path` empty: $OCIO if set, else ShippedConfigPath(). Missing or broken -> error.
  static Expected<ColorConfig> Load(const std::string& path);
  /// The config hdgltf installs (share/hdgltf/ocio/config.ocio) or builds.
  static std::string ShippedConfigPath();

  const std::string& GetPath() const { return _path; }
  /// OCIO's own validation (roles, references, transforms).
  Expected<void> Validate() const;
  std::vector<std::string> GetDisplays() const;
  std::vector<std::string> GetViews(const std::string& display) const;
  std::string GetDefaultDisplay() const;
  std::string GetDefaultView(const std::string& display) const;
  bool HasColorSpace(const std::string& name) const;
  /// Canonical name of a color space or role ("scene_linear" -> "lin_rec709").
  std::string ResolveColorSpace(const std::string& nameOrRole) const;

  Expected<CpuTransform> GetConversionCpu(const std::string& from, const std::string& to) const;
  /// `display`/`view` empty: the config's defaults.
  Expected<CpuTransform> GetDisplayTransformCpu(const std::string& from, const std::string& display,
                                                const std::string& view) const;
  Expected<GpuShaderProgram> GetDisplayTransformGpu(const std::string& from, const std::string& display,
                                                    const std::string& view) const;
  /// The 3x3 matrix of a conversion that is linear (working-space changes); error otherwise.
  Expected<glm::mat3> GetConversionMatrix(const std::string& from, const std::string& to) const;

 private:
  std::shared_ptr<const void> _config;  // OCIO::ConstConfigRcPtr
  std::string _path;
};

/// Color settings checked against a config: what a renderer needs to run.
struct ColorSettings {
  ColorConfig config;
  std::string workingSpace;  ///< canonical name
  std::string display, view; ///< defaults filled in
  glm::mat3 toWorking{1.0f}; ///< linear Rec.709 (glTF's space) -> working space
  std::string linearRec709;  ///< the config's name for linear Rec.709 (glTF's color space)
};
/// The config's color space for linear Rec.709 / sRGB primaries, by the names common configs
/// use ("lin_rec709", "Linear Rec.709 (sRGB)", "lin_srgb", "Utility - Linear - sRGB"); empty if none.
std::string FindLinearRec709(const ColorConfig& config);
/// Loads `configPath` (see ColorConfig::Load) and checks the working space (empty: the
/// config's scene_linear role; must be a linear conversion from linear Rec.709), display and
/// view (empty: the config's defaults).
Expected<ColorSettings> ResolveColorSettings(const std::string& configPath, const std::string& workingSpace,
                                             const std::string& display, const std::string& view);

}  // namespace hdgltf::color

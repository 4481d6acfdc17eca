#pragma once
// The hdgltf host: opens a scene through the plugin registry (scene delegate chosen by file
// extension from plugInfo.json), renders it with the highest-priority render delegate, and
// writes AOVs with render/io. Knows no plugin type: only schema/ interfaces.
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hdgltf/schema/engine.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/sceneDelegate.h"

namespace hdgltf::cli {

struct RenderOptions {
  int width = 960;
  int height = 540;
  std::string camera;                  ///< glTF camera name or index; empty = automatic
  std::optional<glm::dvec3> orbit;     ///< theta, phi (degrees), radius (model-viewer)
  std::optional<glm::dvec3> target;
  double yfovDegrees = 45.0;
  std::vector<std::string> aovs{"color"};
  int msaa = 4;
  bool sampleShading = true;           ///< with MSAA, shade per sample (render setting sampleShading)
  // Color (OpenColorIO): empty strings mean the config's defaults.
  std::string ocioConfig;              ///< empty: $OCIO, else the shipped config
  std::string display, view;
  std::string workingSpace;            ///< empty: the config's scene_linear role
  bool displayColor = true;            ///< also produce the display-referred "displayColor" AOV
  int refineLevel = -1;                ///< render setting refineLevel (-1: the scene's levels)
  // Image-based lighting and quality knobs (render settings of the same names).
  std::string environmentMap;          ///< equirect .hdr/.exr; empty: the default environment
  float environmentIntensity = 1.0f;
  float environmentRotation = 0.0f;    ///< degrees about +Y
  int environmentCubeSize = 128;
  int environmentSamples = 64;
  int environmentSpecularSamples = 64; ///< specular environment samples per shaded sample (0: the split sum)
  int brdfLutSize = 64;
  int referenceSamples = 0;            ///< > 0: the brute-force reference mode
  float referenceNoiseTarget = 0.0f;   ///< > 0: stop the reference once its relative noise is this low
  bool referenceTracesVolumes = true;  ///< the reference traces volumes through their meshes (render setting referenceTracesVolumes)
  bool referencePixelJitter = true;    ///< the reference's samples spread over each pixel (render setting referencePixelJitter)
  bool iblMultiScatter = false;        ///< the Khronos renderer's IBL energy compensation
  bool allTextureLevels = false;       ///< upload every mip level, also those the view cannot sample
  bool noDepthPrepass = false;         ///< shade every rasterized fragment (render setting depthPrepass off)
  glm::vec4 background{0.0f};          ///< linear RGBA behind the asset; alpha 0: the environment
  int environmentCacheMiB = 0;         ///< other prepared environments kept (render setting environmentCacheMiB)
};

struct Frame {
  int width = 0, height = 0;
  struct Aov {
    std::string name;
    int channels = 0;
    std::vector<float> pixels;  ///< rows top to bottom
  };
  std::vector<Aov> aovs;
  std::string cameraDescription;
  std::string workingSpace;  ///< color space of the scene-linear color AOV
  std::string display, view; ///< of the displayColor AOV
  int referenceSamples = 0;   ///< samples per pixel the reference mode took (0: fast path)
  double referenceNoise = 0;  ///< its estimated noise: RMS standard error of the luminance
  double referenceRelativeNoise = 0;  ///< the same over the covered pixels' mean luminance
};

class Host {
 public:
  explicit Host(PluginRegistry& registry) : _registry(registry) {}
  ~Host();

  /// Loads the scene with the scene delegate plugin registered for its extension. A scene
  /// already open is closed first (its prims removed); the render delegate stays.
  Expected<void> Open(const SceneSource& source, const SceneLoadOptions& options);
  /// Open, with the render delegate made ready meanwhile: the scene loads on another thread
  /// while this one creates the delegate (if there is none yet), gives it `render`'s
  /// settings and lets it prepare what they decide (RenderDelegate::PrefetchResources: the
  /// environment, the color processors). Then UseRenderer and Render(render) as usual. A
  /// delegate that fails to initialize is dropped here; UseRenderer reports why.
  /// `writesImages`: the frame will be written to a file, so the image codec plugin
  /// (OpenImageIO's ~250 libraries, ~0.35 s to load) is loaded meanwhile too.
  Expected<void> OpenForRender(const SceneSource& source, const SceneLoadOptions& options, const RenderOptions& render,
                               bool writesImages = false);
  /// Creates and initializes the render delegate plugin, then populates the index.
  Expected<void> CreateRenderer(const std::string& renderDelegateType = {});
  /// Populates a new index of the open scene with the render delegate this host already
  /// has (its programs, environments and color processors carry over: batch jobs), or
  /// creates the default one.
  Expected<void> UseRenderer();
  Expected<Frame> Render(const RenderOptions& options);

  SceneDelegate* GetSceneDelegate() const { return _scene.get(); }
  RenderDelegate* GetRenderDelegate() const { return _renderer.get(); }
  RenderIndex* GetRenderIndex() const { return _index.get(); }
  const std::string& GetSceneDelegateType() const { return _sceneType; }
  /// World-space bounds of every visible rprim. Cached per prim: a render after an edit
  /// recomputes only the prims the change tracker lists as dirty (transform, visibility,
  /// extent, points, instancing), then unions the cached boxes.
  Range3d ComputeWorldBounds() const;

 private:
  Expected<PrimPath> ResolveCamera(const std::string& spec) const;
  /// The scene delegate for `source`'s extension, loaded (touches no member).
  Expected<std::pair<std::unique_ptr<SceneDelegate>, std::string>> LoadScene(const SceneSource& source,
                                                                               const SceneLoadOptions& options) const;
  Range3d PrimWorldBounds(const PrimPath& id) const;

  PluginRegistry& _registry;
  std::unique_ptr<SceneDelegate> _scene;
  std::unique_ptr<RenderDelegate> _renderer;
  std::unique_ptr<RenderIndex> _index;
  std::unique_ptr<RenderTask> _task;
  Engine _engine;
  std::string _sceneType;
  std::string _file;
  // ComputeWorldBounds's cache: per rprim, its world box; valid for the index of serial
  // _boundsSerial while the tracker's scene state is _boundsState (after the last sync).
  mutable std::unordered_map<PrimPath, Range3d> _primBounds;
  mutable Range3d _bounds;
  mutable std::uint64_t _boundsSerial = 0, _boundsState = 0;
};

}  // namespace hdgltf::cli

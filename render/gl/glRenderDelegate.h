#pragma once
// GlRenderDelegate: executes a render index with OpenGL 4.1+ core through a headless EGL
// context. Prims pull CPU data in Sync (parallel); CommitResources uploads only what changed
// (geometry, textures, material programs) on the GL thread; GlRenderPass draws
// opaque -> mask -> blend (sorted back to front) into color/depth/normal/primId AOVs.
// Programs are cached by ProgramKey (network structure + primitive features) and shared.
//   GlRenderDelegate d; if (auto ok = d.Initialize(); !ok) ...;
#include <algorithm>
#include <atomic>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <glm/mat4x4.hpp>

#include "colorConfig.h"
#include "eglContext.h"
#include "environment.h"
#include "glDisplayTransform.h"
#include "glGeometry.h"
#include "glResources.h"
#include "textureLevels.h"
#include "hdgltf/schema/camera.h"
#include "hdgltf/schema/renderDelegate.h"
#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/sceneDelegate.h"
#include "shaderGen.h"
#include "subdivision.h"

namespace hdgltf::gl {

class GlTexture;
class GlMaterial;
class GlMesh;

/// Shared state the delegate's prims see during Sync (read-only there).
struct GlRenderParam : RenderParam {
  std::map<PrimPath, GlTexture*> textures;  // held weakly; owned by the render index
  const NodeRegistry* registry = nullptr;
  osd::SubdivisionCache* subdivision = nullptr;  // shared refiners and stencils
  const RenderDelegate* delegate = nullptr;      // for render settings (read-only in Sync)
  // What the render passes' cached draw lists and batches depend on. drawVersion changes
  // with anything but a plain prim's transform (membership, geometry, material, visibility,
  // prims created or destroyed); transform-only changes are logged in `moved` (a pass
  // rewrites those instances only). Sync runs in parallel: both are thread safe.
  std::atomic<std::uint64_t> drawVersion{1};
  std::mutex movedMutex;
  struct Moved {
    GlMesh* mesh;
    Range3d before;  // its world bounds before the move (incremental redraw)
  };
  std::vector<Moved> moved;       // since the last trim (CommitResources after a version change)
  std::uint64_t movedBase = 0;    // sequence number of moved[0]
  void MarkDrawChanged() { drawVersion.fetch_add(1, std::memory_order_relaxed); }
  /// Makes the delegate's context current (prims free GL objects in Finalize and their
  /// destructors, while another delegate's context may be current).
  std::function<void()> makeCurrent;
  void MarkMoved(GlMesh* m, const Range3d& before) {
    std::lock_guard lock(movedMutex);
    moved.push_back({m, before});
    // Bounded: past a million entries (edits that never change membership) the passes
    // rebuild instead, and the next commit empties the log.
    if (moved.size() > (std::size_t(1) << 20)) MarkDrawChanged();
  }
};

class GlTexture : public Bprim {
 public:
  using Bprim::Bprim;
  DirtyBits GetInitialDirtyBitsMask() const override { return BprimDirtyBits::AllDirty; }
  void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) override;
  void Finalize(RenderParam* param) override;
  bool IsAvailable() const { return _available; }

  /// (Re)builds the 8-bit sRGB/raw mip chain from _source (other formats: EnsureMipChain).
  void BuildChain();

  std::shared_ptr<const ImageData> _source;  // the decoded image (shared with the scene delegate)
  std::shared_ptr<const ImageData> _image;   // CPU pixels until the mip chain is built
  std::optional<MipChain> _chain;            // upload form; kept while finer levels may be needed
  int _width = 0, _height = 0;              // level 0
  bool _needsUpload = false;
  bool _available = false;  // decoded successfully (stays true after upload)
  int _uploadedBase = -1;   // finest level on the GPU (its level 0); -1: none uploaded
  std::uint8_t _uploadedChannels = 0;  // channels (bit c = R, G, B, A) the GPU copy holds
  TextureHandle _texture;
};

class GlMaterial : public Sprim {
 public:
  using Sprim::Sprim;
  DirtyBits GetInitialDirtyBitsMask() const override { return MaterialDirtyBits::AllDirty; }
  void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) override;
  /// Compiles `net` directly (the fallback material, tests).
  void SetNetwork(const MaterialNetwork& net, const GlRenderParam& param);

  CompiledNetwork _compiled;
  std::vector<std::string> _errors;  // why the network fell back
};

/// Meshes, linear basisCurves (glTF lines) and points: one prim class, three draw modes.
class GlMesh : public Rprim {
 public:
  GlMesh(PrimPath id, PrimitiveKind kind, GlRenderParam* param) : Rprim(id), _kind(kind), _param(param) {
    if (_param) _param->MarkDrawChanged();
  }
  ~GlMesh() override {
    if (_param) _param->MarkDrawChanged();  // passes drop their pointers to this prim
  }
  void Finalize(RenderParam* param) override;
  DirtyBits GetInitialDirtyBitsMask() const override;
  void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) override;

  // CPU state pulled in Sync.
  PrimitiveKind _kind = PrimitiveKind::Triangles;
  std::vector<std::uint32_t> _indices;  // triangles, segments or points; emptied once uploaded
  bool _indicesInGeometry = false;      // _indices moved to the GPU geometry (its srcIndices)
  /// The indices drawn (the geometry's copy once uploaded).
  const std::vector<std::uint32_t>& Indices() const { return _indicesInGeometry && _geometry ? _geometry->srcIndices : _indices; }
  ValueArray<glm::vec3> _points, _normals;
  ValueArray<glm::vec4> _tangents;
  ValueArray<glm::vec2> _st[4];
  ValueArray<glm::vec4> _color0;
  glm::dmat4 _transform{1.0};
  std::vector<glm::dmat4> _instances;  // world transform per instance; empty = not instanced
  Range3d _extent;
  bool _visible = true;
  bool _doubleSided = false;
  bool _leftHanded = false;
  PrimPath _materialId;
  int _primId = 0;
  bool _geometryDirty = true;
  // The control mesh (triangles: until triangulated, kept only for subdivision meshes, which
  // refine from it; lines: their curve topology) and what refinement last said of it. Held
  // apart so that the common prim, a triangle mesh drawn as authored, costs ~290 bytes less
  // (200,000 of them: 57 MiB of pages not faulted in).
  struct Control {
    MeshTopology topology;
    BasisCurvesTopology curves;
    std::string refineWarning;
  };
  std::unique_ptr<Control> _control;
  Control& EnsureControl() {
    if (!_control) _control = std::make_unique<Control>();
    return *_control;
  }
  int _refineLevel = 0;
  bool _adaptive = false;
  // GPU state: shared with every prim of identical content (glGeometry.h).
  std::shared_ptr<GlGeometry> _geometry;
  std::uint32_t _uploadedBits = ~0u;  // EffectiveFeatures bits of the last upload
  GlRenderParam* _param = nullptr;    // held weakly (the delegate's)
};

class GlRenderBuffer : public RenderBuffer {
 public:
  using RenderBuffer::RenderBuffer;
  DirtyBits GetInitialDirtyBitsMask() const override { return BprimDirtyBits::Clean; }
  void Sync(SceneDelegate*, RenderParam*, DirtyBits* dirtyBits) override { *dirtyBits = 0; }
  bool Allocate(int width, int height, AovFormat format, bool multiSampled) override;
  int GetWidth() const override { return _width; }
  int GetHeight() const override { return _height; }
  AovFormat GetFormat() const override { return _format; }
  bool IsMultiSampled() const override { return _multiSampled; }
  const void* Map() override;
  void Unmap() override {}
  void Resolve() override {}

  int _width = 0, _height = 0;
  AovFormat _format = AovFormat::Float32x4;
  bool _multiSampled = false;
  TextureHandle _texture;  // resolved single-sample pixels
  std::vector<std::uint8_t> _cpu;
  std::uint64_t _drawnStamp = 0;  // the frame (GlRenderDelegate::NextFrameStamp) that last drew it
};

struct GlProgram {
  ProgramHandle program;
  std::unordered_map<std::string, GLint> locations;
  GLint Location(const std::string& name);
};

class GlRenderDelegate : public RenderDelegate {
 public:
  /// Render setting environmentSpecularSamples: per-pixel samples of the specular environment
  /// lobe (docs/rendering.md#image-based-lighting); 0 reads the split-sum prefiltered maps.
  static constexpr int kDefaultSpecularSamples = 64;
  GlRenderDelegate();
  ~GlRenderDelegate() override;

  Expected<void> Initialize() override;
  std::vector<Token> GetSupportedRprimTypes() const override;
  std::vector<Token> GetSupportedSprimTypes() const override;
  std::vector<Token> GetSupportedBprimTypes() const override;
  std::unique_ptr<Rprim> CreateRprim(const Token& typeId, const PrimPath& id) override;
  std::unique_ptr<Sprim> CreateSprim(const Token& typeId, const PrimPath& id) override;
  std::unique_ptr<Bprim> CreateBprim(const Token& typeId, const PrimPath& id) override;
  std::unique_ptr<RenderPass> CreateRenderPass(RenderIndex& index) override;
  void CommitResources(RenderIndex& index) override;
  void PrefetchResources() override;
  RenderParam* GetRenderParam() override { return &_param; }
  std::vector<RenderSettingDescriptor> GetRenderSettingDescriptors() const override;
  std::map<std::string, Value> GetRenderStats() const override;

  // Used by the render pass.
  GlProgram* ProgramFor(const GlMaterial& material, const GlMesh& mesh);
  /// The depth pre-pass's program (GenerateDepthShaders), linked on first use; null if it failed.
  GlProgram* DepthProgram();
  const GlMaterial& FallbackMaterial() const { return *_fallbackMaterial; }
  GLuint SamplerFor(const SamplerState& s);
  GlProgram& BackgroundProgram();
  /// Builds the environment the settings name (environmentMap, environmentCubeSize,
  /// environmentSamples, brdfLutSize; referenceSamples > 0 adds the sampling CDFs). Cached.
  Expected<void> PrepareEnvironment();
  /// The environment settings the render settings name now.
  EnvironmentSettings CurrentEnvironmentSettings() const;
  const GlEnvironment& Environment() const { return *_environment; }
  /// Render setting environmentCacheMiB: prepared environments other than the current one
  /// are kept (least recently used first out) while their estimated memory fits this many
  /// MiB (default 0: only the current one, as a single render needs).
  static constexpr int kDefaultEnvironmentCacheMiB = 0;
  /// First of GlEnvironment::kUnitCount texture units reserved for the environment (the
  /// highest units; materials use units from 0).
  int EnvironmentUnit() const { return _environmentUnit; }
  /// The texture unit of the instance cells' camera-relative offsets (glBatches.h): the
  /// one below the environment's.
  int CellUnit() const { return std::max(0, _environmentUnit - 1); }
  /// The texture unit of KHR_materials_sheen's albedo table (sheen.h): the one below the cells'.
  int SheenUnit() const { return std::max(0, _environmentUnit - 2); }
  /// Binds that table to SheenUnit(), uploading it on first use: a scene without a sheen
  /// material never computes or uploads it (render stat sheenTableUploads).
  void BindSheenTable();
  /// The texture unit of the transmission capture (glTransmission.cpp): the one below the sheen table's.
  int TransmissionUnit() const { return std::max(0, _environmentUnit - 3); }
  /// A pass captured the opaque scene behind transmissive draws (render stat transmissionCaptures).
  void CountTransmissionCapture() { ++_transmissionCaptures; }
  /// The texture units of the reference mode's traced volume meshes (glVolumeTrace.cpp): the
  /// two below the capture's, nodes then triangles.
  int TraceNodeUnit() const { return std::max(0, _environmentUnit - 4); }
  int TraceTriangleUnit() const { return std::max(0, _environmentUnit - 5); }
  /// A geometry's triangles were put in a hierarchy for tracing (render stat volumeTraceBuilds).
  void CountVolumeTraceBuild() { ++_volumeTraceBuilds; }
  /// Render setting referenceTracesVolumes (default true).
  bool ReferenceTracesVolumes() const;
  int MaxTextureSize() const { return _maxTextureSize; }
  /// Sets the environment uniforms (samplers, rotation, intensity, mip count) of `p`, as the
  /// last PrepareEnvironment resolved them.
  void SetEnvironmentUniforms(GlProgram& p) const;
  int ReferenceSamples() const;
  /// The reference mode's last result, reported through GetRenderStats().
  void SetReferenceResult(int samples, double noise, double relativeNoise) {
    _referenceSamplesTaken = samples;
    _referenceNoise = noise;
    _referenceRelativeNoise = relativeNoise;
  }
  /// Uploads `t` from mip level `finest` down (finer levels stay on the CPU, or are never
  /// uploaded). Called by the pass with the finest level its view can sample.
  /// Uploads levels finest..n. `channels` (bit c: R, G, B, A) are those the draws read: a
  /// raw texture read in one or two channels is stored as R/RG, swizzled back in the sampler.
  void UploadTexture(GlTexture& t, int finest, std::uint8_t channels = 0xF);
  /// Render setting skipUnsampledTextureLevels (default on).
  bool SkipsUnsampledTextureLevels() const;
  /// Render setting packTextureChannels (default on).
  bool PacksTextureChannels() const;
  void CountDraw(std::size_t instances = 1) {
    ++_drawCalls;
    _instancesDrawn += instances;
  }
  void CountCulled(std::size_t instances) { _instancesCulled += instances; }
  /// Draws of the depth pre-pass (glRenderPass.cpp), all frames: render stat depthPrepassDraws.
  void CountDepthPrepassDraw() { ++_depthPrepassDraws; }
  void CountBatchesBuilt(std::size_t batches) { _batchesBuilt += batches, ++_batchBuilds; }
  void CountInstancesUpdated(std::size_t n) { _instancesUpdated += n; }
  /// Render setting drawBatching (default on): instanced batches for opaque and mask draws.
  bool BatchesDraws() const;
  /// Render setting frustumCulling (default on).
  bool CullsToFrustum() const;
  /// Render setting depthPrepass (default on).
  bool DrawsDepthFirst() const;
  /// Render setting incrementalRedraw (default on): glRedraw.h.
  bool RedrawsIncrementally() const;
  /// A frame drew `pixels` pixels of `total`; `incremental`: only what moved (glRedraw.h).
  /// A number per frame drawn by any pass of this delegate (render buffers record theirs).
  std::uint64_t NextFrameStamp() { return ++_frameStamps; }
  void CountRedraw(std::size_t pixels, bool incremental) {
    _redrawnPixels = pixels;
    _incrementalFrames += incremental;
  }
  GlRenderParam& Param() { return _param; }
  void CountTextureBind() { ++_textureBinds; }
  /// The multisampled targets' sample positions (pixel units from the lower-left corner, as
  /// GL_SAMPLE_POSITION gives them; empty without MSAA): render stat samplePositions.
  void SetSamplePositions(std::vector<glm::vec2> positions) { _samplePositions = std::move(positions); }
  /// Records an error once (shown by hosts through GetRenderStats()["errors"]).
  void ReportError(const std::string& message) {
    if (std::find(_errors.begin(), _errors.end(), message) == _errors.end()) _errors.push_back(message);
  }
  const std::string& GetContextDescription() const { return _context.Describe(); }
  /// Errors met while uploading or compiling (one line each).
  std::vector<std::string> TakeErrors();

  // --- Color (render settings ocioConfig, ocioDisplay, ocioView, workingSpace) -----------
  /// Loads the OCIO config and working-space matrix the settings name (cached by settings
  /// version). Errors: missing/broken config, unknown working space, display or view.
  Expected<void> UpdateColor();
  /// Linear Rec.709 -> working space (identity for lin_rec709).
  const glm::mat3& ToWorking() const { return _toWorking; }
  const std::string& GetWorkingSpace() const { return _workingSpace; }
  /// Runs the display/view transform on the GPU from `input` into the bound framebuffer.
  Expected<void> RunDisplayTransform(GLuint input, int width, int height);
  /// The same GPU path on caller pixels (RGBA float, rows bottom-up), for tests and tools.
  Expected<std::vector<float>> ApplyDisplayTransformOnGpu(const std::vector<float>& rgba, int width, int height);

 private:
  /// The chain in upload form: 8-bit sRGB or raw images as they are (1 and 2 channels
  /// expanded to RGBA), other images as RGBA float in linear Rec.709.
  void EnsureMipChain(GlTexture& t);
  /// OCIO CPU conversion of a texture color space to linear Rec.709 (cached); null = none.
  const color::CpuTransform* TextureConversion(const Token& colorSpace, const PrimPath& texture);
  void UploadMesh(GlMesh& m, const GlMaterial& material);
  PrimFeatures FeaturesOf(const GlMesh& m) const;

  EglContext _context;
  bool _initialized = false;
  GlRenderParam _param;
  osd::SubdivisionCache _subdivision;
  std::unique_ptr<GlMaterial> _fallbackMaterial;
  std::unordered_map<ProgramKey, std::unique_ptr<GlProgram>, ProgramKeyHash> _programs;
  std::unique_ptr<GlProgram> _depthProgram;
  bool _depthProgramTried = false;
  std::vector<std::pair<SamplerState, SamplerHandle>> _samplers;
  std::unique_ptr<GlProgram> _background;
  /// Prepared environments by file and settings, most recently used first; _environment is
  /// the front.
  struct CachedEnvironment {
    std::string key, file;  // key: file and settings
    std::unique_ptr<GlEnvironment> env;
  };
  std::list<CachedEnvironment> _environments;
  GlEnvironment* _environment = nullptr;  // null until the first commit or pass selects one
  std::uint64_t _environmentEvictions = 0;
  int _environmentBuildsRetired = 0;  // builds of evicted environments
  int EnvironmentBuilds() const {
    int n = _environmentBuildsRetired;
    for (const auto& e : _environments) n += e.env->GetBuildCount();
    return n;
  }
  /// Makes the environment of `settings` current (created when absent); evicts past the budget.
  GlEnvironment& SelectEnvironment(const EnvironmentSettings& settings);
  std::uint64_t _indexSerial = 0;  // RenderIndex::GetSerial() of the last commit
  TextureHandle _sheenTable;
  int _sheenTableUploads = 0;
  int _environmentUnit = 10;
  int _maxTextureSize = 16384;
  std::string _environmentError;
  float _envIntensity = 1.0f;
  glm::mat3 _envRotation{1.0f};
  // world, per pass (PrepareEnvironment): direction and spread, energy and extended (0/1)
  std::vector<glm::vec4> _envLightDirSpread, _envLightEnergyExtended;
  bool _iblMultiScatter = false;
  int _envSpecularSamples = kDefaultSpecularSamples;
  int _referenceSamplesTaken = 0;
  double _referenceNoise = 0.0;
  double _referenceRelativeNoise = 0.0;
  std::vector<std::string> _errors;
  std::optional<color::ColorConfig> _colorConfig;
  std::uint64_t _colorSettingsVersion = 0;
  Error _colorError;
  glm::mat3 _toWorking{1.0f};
  std::string _workingSpace = "lin_rec709";
  std::string _display, _view;
  std::map<std::string, color::GpuShaderProgram> _displayPrograms;  // by working|display|view
  GlDisplayTransform _displayTransform;
  std::map<Token, std::optional<color::CpuTransform>> _textureConversions;
  GlGeometryCache _geometries;
  std::uint64_t _committedVersion = 0;  // _param.drawVersion at the last full commit
  std::uint64_t _geometriesShared = 0, _instancesDrawn = 0, _instancesCulled = 0, _batchesBuilt = 0, _batchBuilds = 0, _instancesUpdated = 0;
  std::uint64_t _redrawnPixels = 0, _incrementalFrames = 0, _frameStamps = 0, _depthPrepassDraws = 0;
  std::vector<glm::vec2> _samplePositions;
  std::uint64_t _transmissionCaptures = 0;
  std::uint64_t _volumeTraceBuilds = 0;
  std::uint64_t _programsCompiled = 0, _texturesUploaded = 0, _textureBytesUploaded = 0, _textureLevelsSkipped = 0, _texturesPacked = 0, _meshesUploaded = 0, _drawCalls = 0, _textureBinds = 0;
};

}  // namespace hdgltf::gl

#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "glBatches.h"
#include "glRedraw.h"
#include "glRenderDelegate.h"

namespace hdgltf::gl {

/// Draws every visible mesh of the index: background, opaque and mask (depth write on, as
/// instanced batches, glBatches.h), then transmissive ones (KHR_materials_transmission, which
/// read a capture of the opaque draws, glTransmission.cpp; only when a draw needs it), then
/// blend sorted back to front per primitive (depth write off), with optional MSAA. Batches and draws outside the view frustum are skipped.
/// Rendering is camera-relative: instances are placed relative to their cell's corner, and
/// the cell's offset from the camera is computed in double precision per frame, so
/// far-from-origin assets keep their precision.
/// The draw lists and batches are cached: rebuilt when the delegate's draw version changes
/// (membership, geometry, materials), while a transform edit rewrites only its instances.
/// After transform edits alone, only the pixels the moved prims cover before or after are
/// redrawn (glRedraw.h).
/// The sample positions (window space, in [0, 1) of a pixel, y up) of `count` sample frames:
/// the standard multisample patterns for 2, 4, 8 and 16, Halton (2, 3) points otherwise.
std::vector<glm::vec2> SampleFramePositions(int count);

class GlRenderPass : public RenderPass {
 public:
  GlRenderPass(RenderIndex& index, GlRenderDelegate& delegate) : _index(index), _delegate(delegate) {}
  ~GlRenderPass() override {
    if (_delegate.Param().makeCurrent) _delegate.Param().makeCurrent();  // its buffers die on its context
  }
  void Execute(const RenderPassState& state, const AovBindingVector& aovs) override;

 private:
  using Draw = DrawItem;  // one draw per rprim, or per instance of an instanced rprim
  struct LightUniforms {
    int type;
    glm::vec3 color, position, direction;
    float range;
    glm::vec2 cone;
  };
  std::vector<Draw> CollectDraws() const;
  /// Rebuilds the cached draw lists and batches when the draw version changed, else
  /// rewrites the instances of prims whose transform changed (their world boxes before and
  /// after go to _damage). True when it rebuilt.
  bool UpdateDrawLists();
  /// Uploads the textures the draws bind, each from the finest mip level this view can
  /// sample (render setting skipUnsampledTextureLevels), or again from a finer level when
  /// the view has come closer since the last upload. True when it uploaded any.
  bool PrepareTextures(const RenderPassState& state, const std::vector<Draw>& draws, int width, int height);
  /// True when it created a target (its pixels are undefined until drawn).
  bool EnsureTargets(int width, int height, int samples, const AovBindingVector& aovs);
  /// Scene lights, else (setting) one default key light, in the working space.
  std::vector<LightUniforms> CollectLights(const RenderPassState& state) const;
  /// What a DrawScene call draws: the color pass (every draw, and the transmission capture
  /// first when a draw needs it), the id pass (every draw, no capture), or the capture itself
  /// (opaque and mask draws that do not transmit).
  enum class Phase { Color, Ids, Capture };
  void DrawScene(const RenderPassState& state, Phase phase);
  /// Draws the opaque scene without the background into the transmission capture and builds
  /// its mip chain, then restores the bound framebuffer (glTransmission.cpp). Counted (render
  /// stat transmissionCaptures).
  void CaptureTransmissionScene(const RenderPassState& state);
  /// Reference mode, a transmissive draw: for a volume (CompiledNetwork::usesVolume), binds its
  /// mesh's trace buffers (built on first use, render stat volumeTraceBuilds) and the
  /// camera-relative world -> object matrix; otherwise marks the draw untraced
  /// (glVolumeTrace.cpp). `eye`: the camera position the frame is relative to.
  void BindVolumeTrace(const Draw& d, GlProgram& program, const glm::dvec3& eye);
  /// `behindDepth`: only where the depth buffer still holds the clear value (after the depth
  /// pre-pass: the pixels no opaque prim covers).
  void DrawBackground(const glm::mat4& invViewRotProj, const glm::vec4& clear, bool behindDepth = false);
  /// Whether this frame's color draws begin with the depth pre-pass (DrawScene).
  bool DrawsDepthFirst() const;
  /// Draws the background now, or leaves it to DrawScene to draw after the depth pre-pass
  /// when this frame has one.
  void Background(const glm::mat4& invViewRotProj, const glm::vec4& clear);
  /// The primId AOV (and depth) redrawn single-sampled at the pixel centres into the AOVs'
  /// framebuffer: ids are not averaged.
  void DrawIds(const RenderPassState& state);
  /// One triangle over the viewport, no attributes (the bound program places it).
  void DrawFullScreenTriangle();
  /// Reference mode: `totalSamples` Monte Carlo samples per pixel into the color AOV.
  void RenderReference(const RenderPassState& state, int totalSamples, const std::function<void()>& clear);
  /// Shaded per sample with `count` samples a pixel (glSampleFrames.cpp): `count` frames of the
  /// draws, frame f with the pixel centres moved onto sample position f (SampleFramePositions)
  /// and the specular samples' share f of `count`, averaged into the color and normal AOVs;
  /// `clear` clears the targets and draws the background. Ids at the pixel centres.
  void RenderSampleFrames(const RenderPassState& state, int count, const std::function<void()>& clear);
  bool EnsureAccumulation();
  /// Draws `weight` times the two textures' pixels into the bound framebuffer's first two outputs.
  void Accumulate(GLuint color, GLuint normal, float weight);

  RenderIndex& _index;          // held weakly
  GlRenderDelegate& _delegate;  // held weakly
  FramebufferHandle _fbo, _msFbo;
  RenderbufferHandle _msColor[2], _msDepth;
  bool _msNormal = false;  // the multisampled normal target exists (the normal AOV is asked for)
  TextureHandle _depthFallback;
  VertexArrayHandle _emptyVao;  // full-screen passes draw without attributes
  int _width = 0, _height = 0, _samples = 0;
  GlRenderBuffer* _color = nullptr;
  GlRenderBuffer* _normal = nullptr;
  GlRenderBuffer* _primId = nullptr;
  GlRenderBuffer* _depth = nullptr;
  GlRenderBuffer* _displayColor = nullptr;
  FramebufferHandle _displayFbo;
  std::vector<Draw> _draws;    // every draw (CollectDraws), cached
  std::vector<Draw> _opaque;   // opaque and mask draws not in batches (batching off)
  std::vector<Draw> _blended;  // blend draws (sorted per frame)
  std::vector<Draw> _transmissive;  // opaque and mask draws with transmission, never batched
  bool _captureNeeded = false;      // a draw reads the transmission capture
  FramebufferHandle _captureFbo;
  TextureHandle _captureColor;      // RGBA16F with its mip chain
  RenderbufferHandle _captureDepth;
  int _captureWidth = 0, _captureHeight = 0;
  std::vector<DrawBatch> _batches;
  CellTable _cells;  // of the batches and, per frame, of the single draws
  struct Slot {
    const GlMesh* mesh;
    std::uint32_t batch, instance;
    bool operator<(const Slot& o) const { return mesh < o.mesh; }
  };
  std::vector<Slot> _slots;  // every batched instance, sorted by mesh (a transform edit finds its records)
  std::uint64_t _builtVersion = 0;
  std::uint64_t _builtSettings = ~0ull;
  std::uint64_t _movedApplied = 0;  // moved-log sequence number applied up to
  int _refSamplesPerFrame = 0, _refFrame = 0;  // reference-mode uniforms of the frame drawn
  int _frameShare = 0, _frameShares = 1;       // sample frames: the frame drawn, of how many
  bool _reuseCapture = false;                  // sample frames after the first: the capture stands
  struct PendingBackground {
    glm::mat4 invViewRotProj;
    glm::vec4 clear;
  };
  std::optional<PendingBackground> _pendingBackground;  // drawn by DrawScene after the depth pre-pass
  FramebufferHandle _accumFbo;                 // sample frames: their sum (RGBA32F)
  TextureHandle _accumColor, _accumNormal;
  int _accumWidth = 0, _accumHeight = 0;
  bool _accumHasNormal = false;
  std::unique_ptr<GlProgram> _accumProgram;
  std::vector<LightUniforms> _lights;          // of the frame being drawn
  // Incremental redraw: the last frame's key (valid once a frame was drawn), the world
  // boxes moved prims covered and cover since, and the sub-frustum of this frame's rectangle.
  FrameKey _lastKey;
  bool _haveLast = false;
  std::uint64_t _lastStamp = 0;  // the stamp this pass left on its render buffers
  std::vector<Range3d> _damage;
  std::optional<glm::dmat4> _redrawFrustum;
};

}  // namespace hdgltf::gl

#pragma once
#include <functional>
#include <vector>

#include "glRenderDelegate.h"

namespace hdgltf::gl {

/// Draws every visible mesh of the index: background, opaque and mask (depth write on),
/// then blend sorted back to front per primitive (depth write off), with optional MSAA.
/// Rendering is camera-relative: model matrices are offset by the camera position in double
/// precision before conversion to float, so far-from-origin assets keep their precision.
class GlRenderPass : public RenderPass {
 public:
  GlRenderPass(RenderIndex& index, GlRenderDelegate& delegate) : _index(index), _delegate(delegate) {}
  void Execute(const RenderPassState& state, const AovBindingVector& aovs) override;

 private:
  // One draw per rprim, or per instance of an instanced rprim.
  struct Draw {
    GlMesh* mesh;
    const GlMaterial* material;
    double depth;  // view-space z of the prim's bounds center
    const glm::dmat4* transform;
    bool leftHanded;
  };
  std::vector<Draw> CollectDraws(const RenderPassState& state) const;
  /// Uploads the textures the draws bind, each from the finest mip level this view can
  /// sample (render setting skipUnsampledTextureLevels), or again from a finer level when
  /// the view has come closer since the last upload.
  void PrepareTextures(const RenderPassState& state, const std::vector<Draw>& draws, int width, int height);
  void EnsureTargets(int width, int height, int samples, const AovBindingVector& aovs);
  void DrawScene(const RenderPassState& state, bool colorPass);
  void DrawBackground(const glm::mat4& invViewRotProj, const glm::vec4& clear);
  /// Reference mode: `totalSamples` Monte Carlo samples per pixel into the color AOV.
  void RenderReference(const RenderPassState& state, int totalSamples, const std::function<void()>& clear);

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
  std::vector<Draw> _draws;  // this Execute's draws (CollectDraws)
  int _refSamplesPerFrame = 0, _refFrame = 0;  // reference-mode uniforms of the frame drawn
};

}  // namespace hdgltf::gl

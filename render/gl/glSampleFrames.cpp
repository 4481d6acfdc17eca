// Antialiasing shaded per sample, as sample frames: the S samples of a pixel are S frames of
// the same draws, each with the projection moved so that the pixel centres fall on one of the
// pattern's sample positions, averaged on the GPU (render setting sampleShading with
// msaaSamples S > 1).
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "glRenderPass.h"
#include "glShader.h"

namespace hdgltf::gl {

std::vector<glm::vec2> SampleFramePositions(int count) {
  // The standard multisample patterns of 2, 4, 8 and 16 samples, in 1/16 pixel from the
  // centre, as GL drivers report them (GL_SAMPLE_POSITION: window space; llvmpipe's 4 are
  // these). Other counts: the Halton (2, 3) points the reference mode uses.
  static const std::array<glm::ivec2, 2> k2 = {{{4, 4}, {-4, -4}}};
  static const std::array<glm::ivec2, 4> k4 = {{{-2, -6}, {6, -2}, {-6, 2}, {2, 6}}};
  static const std::array<glm::ivec2, 8> k8 = {{{1, -3}, {-1, 3}, {5, 1}, {-3, -5}, {-5, 5}, {-7, -1}, {3, 7}, {7, -7}}};
  static const std::array<glm::ivec2, 16> k16 = {{{1, 1}, {-1, -3}, {-3, 2}, {4, -1}, {-5, -2}, {2, 5}, {5, 3}, {3, -5},
                                                  {-2, 6}, {0, -7}, {-4, -6}, {-6, 4}, {-8, 0}, {7, -4}, {6, 7}, {-7, -8}}};
  std::vector<glm::vec2> out;
  auto from = [&out](const auto& pattern) {
    for (const glm::ivec2& p : pattern) out.emplace_back(0.5f + float(p.x) / 16.0f, 0.5f + float(p.y) / 16.0f);
  };
  switch (count) {
    case 2: from(k2); break;
    case 4: from(k4); break;
    case 8: from(k8); break;
    case 16: from(k16); break;
    default: {
      auto halton = [](int i, int base) {
        double f = 1.0, r = 0.0;
        for (int k = i; k > 0; k /= base) {
          f /= base;
          r += f * (k % base);
        }
        return float(r);
      };
      for (int i = 0; i < count; ++i) out.emplace_back(halton(i + 1, 2), halton(i + 1, 3));
    }
  }
  return out;
}

namespace {
constexpr const char* kAccumulateVertex = R"GLSL(#version 410 core
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  gl_Position = vec4(p, 0.0, 1.0);
}
)GLSL";
// Each output pixel: the weighted pixel of the sources at the same place.
constexpr const char* kAccumulateFragment = R"GLSL(#version 410 core
uniform sampler2D u_color;
uniform sampler2D u_normal;
uniform int u_hasNormal;
uniform float u_weight;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_normal;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  o_color = u_weight * texelFetch(u_color, p, 0);
  o_normal = u_hasNormal != 0 ? u_weight * texelFetch(u_normal, p, 0) : vec4(0.0);
}
)GLSL";

void AllocateAccumulation(TextureHandle& tex, int width, int height) {
  GLuint t = 0;
  glGenTextures(1, &t);
  tex.Reset(t);
  glActiveTexture(GL_TEXTURE0);  // a draw's unit: the environment's stay bound
  glBindTexture(GL_TEXTURE_2D, t);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA32F, width, height);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}
}  // namespace

bool GlRenderPass::EnsureAccumulation() {
  if (!_accumProgram) {
    std::string log;
    const GLuint name = LinkProgram(kAccumulateVertex, kAccumulateFragment, log);
    if (!name) {
      _delegate.ReportError("sample frames: accumulation shader failed: " + log.substr(0, log.find('\n')));
      return false;
    }
    _accumProgram = std::make_unique<GlProgram>();
    _accumProgram->program.Reset(name);
  }
  const bool normal = _normal != nullptr;
  if (_accumFbo && _accumWidth == _width && _accumHeight == _height && _accumHasNormal == normal) return true;
  AllocateAccumulation(_accumColor, _width, _height);
  if (normal) AllocateAccumulation(_accumNormal, _width, _height);
  else _accumNormal.Reset();
  GLuint f = 0;
  glGenFramebuffers(1, &f);
  _accumFbo.Reset(f);
  glBindFramebuffer(GL_FRAMEBUFFER, f);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, _accumColor.Get(), 0);
  if (normal) glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, _accumNormal.Get(), 0);
  _accumWidth = _width;
  _accumHeight = _height;
  _accumHasNormal = normal;
  return true;
}

void GlRenderPass::Accumulate(GLuint color, GLuint normal, float weight) {
  GlProgram& p = *_accumProgram;
  glUseProgram(p.program.Get());
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glDisable(GL_CULL_FACE);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, color);
  glBindSampler(0, 0);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, normal);
  glBindSampler(1, 0);
  glUniform1i(p.Location("u_color"), 0);
  glUniform1i(p.Location("u_normal"), 1);
  glUniform1i(p.Location("u_hasNormal"), normal != 0 ? 1 : 0);
  glUniform1f(p.Location("u_weight"), weight);
  DrawFullScreenTriangle();
  glDepthMask(GL_TRUE);
}

void GlRenderPass::RenderSampleFrames(const RenderPassState& state, int count, const std::function<void()>& clear) {
  if (!EnsureAccumulation()) {
    glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
    clear();
    DrawScene(state, Phase::Color);
    return;
  }
  const std::vector<glm::vec2> positions = SampleFramePositions(count);
  const GLenum both[2] = {GL_COLOR_ATTACHMENT0, GLenum(_normal ? GL_COLOR_ATTACHMENT1 : GL_NONE)};
  glBindFramebuffer(GL_FRAMEBUFFER, _accumFbo.Get());
  glDrawBuffers(2, both);
  const float zero[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, zero);
  if (_normal) glClearBufferfv(GL_COLOR, 1, zero);
  const GLuint color = _color ? _color->_texture.Get() : 0;
  const GLuint normal = _normal ? _normal->_texture.Get() : 0;
  for (int f = 0; f < count; ++f) {
    // The pixel centres move onto sample position f: the image moves the other way.
    const glm::vec2 o = positions[std::size_t(f)] - glm::vec2(0.5f);
    RenderPassState moved = state;
    moved.projectionMatrix = glm::translate(glm::dmat4(1.0), glm::dvec3(-2.0 * o.x / _width, -2.0 * o.y / _height, 0.0)) *
                             state.projectionMatrix;
    _frameShare = f;
    _frameShares = count;
    _reuseCapture = f > 0;  // one transmission capture, from the first frame, serves them all
    glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
    clear();
    DrawScene(moved, Phase::Color);
    glBindFramebuffer(GL_FRAMEBUFFER, _accumFbo.Get());
    glDrawBuffers(2, both);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glBlendEquation(GL_FUNC_ADD);
    Accumulate(color, normal, 1.0f / float(count));
    glDisable(GL_BLEND);
  }
  _frameShare = 0;
  _frameShares = 1;
  _reuseCapture = false;
  // The mean into the AOVs (depth stays the last frame's; the id pass redraws it).
  glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
  const GLenum into[3] = {GLenum(_color ? GL_COLOR_ATTACHMENT0 : GL_NONE), GLenum(_normal ? GL_COLOR_ATTACHMENT1 : GL_NONE), GL_NONE};
  glDrawBuffers(3, into);
  Accumulate(_accumColor.Get(), _normal ? _accumNormal.Get() : 0, 1.0f);
  if (_primId) DrawIds(state);  // ids are not averaged: one frame of them at the pixel centres
}

}  // namespace hdgltf::gl

// KHR_materials_transmission's capture: before a frame's transmissive draws, the opaque and
// mask draws that do not transmit are drawn once more, without the background, into a
// single-sampled RGBA16F texture whose alpha is their coverage; its mip chain lets a rough
// surface read the scene behind it blurred by its lobe (transmissionGlsl.cpp). A frame without
// a transmissive draw never creates, draws or binds it.
#include <algorithm>
#include <cmath>

#include "glRenderPass.h"

namespace hdgltf::gl {

void GlRenderPass::CaptureTransmissionScene(const RenderPassState& state) {
  const int width = std::max(1, _width), height = std::max(1, _height);
  // The caller's framebuffer and draw buffers come back afterwards.
  GLint previous = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
  GLint buffers[3] = {GL_NONE, GL_NONE, GL_NONE};
  for (int i = 0; i < 3; ++i) glGetIntegerv(GL_DRAW_BUFFER0 + i, &buffers[i]);
  // Every texture call here on the capture's own unit: the active one may hold a texture the
  // frame still reads (the cells' offsets are bound once per frame).
  glActiveTexture(GL_TEXTURE0 + GLenum(_delegate.TransmissionUnit()));
  if (!_captureFbo || width != _captureWidth || height != _captureHeight) {
    GLuint f = 0, t = 0, d = 0;
    if (!_captureFbo) {
      glGenFramebuffers(1, &f);
      _captureFbo.Reset(f);
    }
    glGenTextures(1, &t);
    _captureColor.Reset(t);
    const int levels = 1 + int(std::floor(std::log2(double(std::max(width, height)))));
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, levels, GL_RGBA16F, width, height);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glGenRenderbuffers(1, &d);
    _captureDepth.Reset(d);
    glBindRenderbuffer(GL_RENDERBUFFER, d);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, _captureFbo.Get());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, d);
    _captureWidth = width;
    _captureHeight = height;
  }
  // Unbound from its unit while it is the target.
  glBindTexture(GL_TEXTURE_2D, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, _captureFbo.Get());
  const GLenum colorOnly = GL_COLOR_ATTACHMENT0;
  glDrawBuffers(1, &colorOnly);
  glViewport(0, 0, width, height);
  const float clear[4] = {0, 0, 0, 0};
  const float far = 1.0f;
  glClearBufferfv(GL_COLOR, 0, clear);
  glClearBufferfv(GL_DEPTH, 0, &far);
  DrawScene(state, Phase::Capture);
  glActiveTexture(GL_TEXTURE0 + GLenum(_delegate.TransmissionUnit()));
  glBindTexture(GL_TEXTURE_2D, _captureColor.Get());
  glGenerateMipmap(GL_TEXTURE_2D);
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(previous));
  const GLenum restore[3] = {GLenum(buffers[0]), GLenum(buffers[1]), GLenum(buffers[2])};
  glDrawBuffers(3, restore);
  _delegate.CountTransmissionCapture();
}

}  // namespace hdgltf::gl

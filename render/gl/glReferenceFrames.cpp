// The reference mode's frames (render setting referenceSamples): jittered Monte Carlo frames of
// the same draws, accumulated in double precision, with the noise of their mean.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "glRenderPass.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::gl {

void GlRenderPass::RenderReference(const RenderPassState& state, int totalSamples, const std::function<void()>& clear) {
  // Frames of `perFrame` samples per pixel (up to 8, so at least 64 frames when the samples
  // allow), each with the projection jittered inside the pixel (Halton 2,3): the average is
  // the pixel's box-filtered value. Accumulated on the CPU in double precision; the spread of
  // the frame means estimates the noise (standard error of the mean).
  const int perFrame = std::clamp(totalSamples / 64, 1, 8);
  const int frames = (totalSamples + perFrame - 1) / perFrame;
  const std::size_t n = std::size_t(_width) * _height * 4;
  std::vector<double> sum(n, 0.0), sumSq(n, 0.0);
  std::vector<float> px(n);
  auto halton = [](int i, int base) {
    double f = 1.0, r = 0.0;
    for (int k = i; k > 0; k /= base) {
      f /= base;
      r += f * (k % base);
    }
    return r;
  };
  _refSamplesPerFrame = perFrame;
  // Noise: RMS over covered pixels (color alpha > 0) of the luminance's standard error, and
  // that relative to the covered pixels' mean luminance.
  int done = 0;
  auto estimate = [&](double& relative) {
    double se2 = 0.0, luminance = 0.0;
    std::size_t covered = 0;
    for (std::size_t p = 0; p < n && done > 1; p += 4) {
      if (sum[p + 3] <= 0.0) continue;
      double var = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double w = c == 0 ? 0.2126 : c == 1 ? 0.7152 : 0.0722;
        const double m = sum[p + c] / done;
        var += w * w * std::max(0.0, sumSq[p + c] / done - m * m) * done / (done - 1);  // channels as independent
        luminance += w * m;
      }
      se2 += var / done;
      ++covered;
    }
    const double noise = covered ? std::sqrt(se2 / double(covered)) : 0.0;
    relative = covered && luminance > 0.0 ? noise / (luminance / double(covered)) : 0.0;
    return noise;
  };
  // With a noise target the frames stop once it is met, checked every 8 frames from the 16th
  // (the samples asked for stay the maximum). Deterministic: the estimate is.
  const float target = ValueGetOr(_delegate.GetRenderSetting(RenderSettingsTokens().referenceNoiseTarget, 0.0f), 0.0f);
  // Render setting referencePixelJitter off: every frame at the pixel centres.
  const bool jitter = ValueGetOr(_delegate.GetRenderSetting(Token("referencePixelJitter"), true), true);
  glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
  for (int f = 0; f < frames; ++f) {
    RenderPassState jittered = state;
    const double jx = jitter ? halton(f + 1, 2) - 0.5 : 0.0, jy = jitter ? halton(f + 1, 3) - 0.5 : 0.0;
    jittered.projectionMatrix = glm::translate(glm::dmat4(1.0), glm::dvec3(2.0 * jx / _width, 2.0 * jy / _height, 0.0)) *
                                state.projectionMatrix;
    _refFrame = f;
    clear();
    DrawScene(jittered, Phase::Color);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, _width, _height, GL_RGBA, GL_FLOAT, px.data());
    for (std::size_t i = 0; i < n; ++i) {
      sum[i] += px[i];
      sumSq[i] += double(px[i]) * px[i];
    }
    ++done;
    if (target > 0.0f && done >= 16 && done % 8 == 0 && done < frames) {
      double relative = 0.0;
      estimate(relative);
      if (relative <= double(target)) break;
    }
  }
  double relative = 0.0;
  const double noise = estimate(relative);
  // One unjittered frame for depth, normal and primId; the color becomes the mean.
  _refFrame = frames;
  clear();
  DrawScene(state, Phase::Color);
  for (std::size_t i = 0; i < n; ++i) px[i] = float(sum[i] / done);
  glBindTexture(GL_TEXTURE_2D, _color->_texture.Get());
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, _width, _height, GL_RGBA, GL_FLOAT, px.data());
  _delegate.SetReferenceResult(done * perFrame, noise, relative);
}

}  // namespace hdgltf::gl

// Numerical stress test of the GLSL BRDF (lightingGlsl.cpp hdBrdf) through the real GL path:
// a full-screen pass evaluates it for > 10^6 combinations of N.V, N.L, V.H, roughness and
// metallic (exact 0 and 1 and values within 1e-7 of them included) into an RGBA32F target,
// which is compared with the double-precision reference (render/gl/brdfReference.h).
//   * No NaN or Inf anywhere.
//   * Max relative error <= 1e-3 where the function is well conditioned: the reference
//     changes by <= 1e-4 (relative) when any input moves by one float ulp (so float inputs can
//     carry the value) and the value lies in [1e-30, 1e30] (float can represent it).
// The worst points are printed (docs/materials.md quotes this report).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "brdfReference.h"
#include "eglContext.h"
#include "glShader.h"
#include "shaderGen.h"

using namespace hdgltf;
using namespace hdgltf::gl;

namespace {

const std::vector<float> kAngles = {0.0f,  1e-7f, 2e-7f, 1e-4f, 1e-3f, 0.01f, 0.05f, 0.1f,  0.2f,       0.25f,      0.3f,  0.4f,
                                    0.5f,  0.6f,  0.7f,  0.8f,  0.9f,  0.95f, 0.99f, 0.999f, 1.0f - 1e-4f, 1.0f - 2e-7f, 1.0f - 1e-7f, 1.0f};
const std::vector<float> kRoughness = {0.0f, 1e-7f, 1e-3f, 0.01f, 0.03f, 0.05f, 0.1f, 0.25f, 0.5f, 0.75f, 0.9f, 1.0f - 1e-7f, 1.0f};
const std::vector<float> kMetallic = {0.0f, 1e-7f, 0.3f, 0.7f, 1.0f - 1e-7f, 1.0f};
const std::array<double, 3> kBase = {0.9, 0.5, 0.1};

// N.H of the configuration with these N.L, N.V, V.H (H = (L + V) / |L + V|, |L + V| = 2 V.H),
// clamped to [0, 1]; the same expression in GLSL and C++ (float inputs, each precision).
template <typename T>
T DerivedNdotH(T NdotL, T NdotV, T VdotH) {
  if (VdotH <= T(0)) return T(0);
  return std::min(T(1), (NdotL + NdotV) / (T(2) * VdotH));
}

// The next digit of a mixed-radix index: k % n, and k moves on to the remaining digits.
std::size_t Digit(std::size_t& k, std::size_t n) {
  const std::size_t d = k % n;
  k /= n;
  return d;
}

struct Combo {
  float nl, nv, vh, r, m;
};
Combo Decode(std::size_t i) {
  const std::size_t na = kAngles.size();
  Combo c;
  c.nv = kAngles[i % na];
  i /= na;
  c.nl = kAngles[i % na];
  i /= na;
  c.vh = kAngles[i % na];
  i /= na;
  c.r = kRoughness[i % kRoughness.size()];
  i /= kRoughness.size();
  c.m = kMetallic[i];
  return c;
}
std::size_t ComboCount() { return kAngles.size() * kAngles.size() * kAngles.size() * kRoughness.size() * kMetallic.size(); }

std::array<double, 3> Reference(double nl, double nv, double nh, double vh, double r, double m) {
  reference::BrdfInputs in;
  in.NdotL = nl;
  in.NdotV = nv;
  in.NdotH = nh;
  in.VdotH = vh;
  in.roughness = r;
  in.metallic = m;
  in.baseColor = kBase;
  return reference::Brdf(in);
}

std::string FragmentSource() {
  std::string s = "#version 410 core\n#define HD_MAX_LIGHTS 8\n";
  s += LightingGlsl();
  s += R"GLSL(
uniform float u_angles[ANGLES];
uniform float u_rough[ROUGH];
uniform float u_metal[METAL];
uniform int u_width;
uniform int u_count;
layout(location = 0) out vec4 o_color;
float derivedNdotH(float nl, float nv, float vh) {
  if (vh <= 0.0) return 0.0;
  return min(1.0, (nl + nv) / (2.0 * vh));
}
void main() {
  int i = int(gl_FragCoord.y) * u_width + int(gl_FragCoord.x);
  if (i >= u_count) { o_color = vec4(0.0); return; }
  int nv = i % ANGLES; i /= ANGLES;
  int nl = i % ANGLES; i /= ANGLES;
  int vh = i % ANGLES; i /= ANGLES;
  int r = i % ROUGH; i /= ROUGH;
  int m = i;
  float NdotV = u_angles[nv], NdotL = u_angles[nl], VdotH = u_angles[vh];
  vec3 f = hdBrdf(NdotL, NdotV, derivedNdotH(NdotL, NdotV, VdotH), VdotH, vec3(0.9, 0.5, 0.1), u_metal[m],
                  u_rough[r], 1.5, 1.0, vec3(1.0), vec3(0.0));
  o_color = vec4(f, 1.0);
}
)GLSL";
  auto replace = [&](const std::string& key, std::size_t v) {
    for (std::size_t p; (p = s.find(key)) != std::string::npos;) s.replace(p, key.size(), std::to_string(v));
  };
  replace("ANGLES", kAngles.size());
  replace("ROUGH", kRoughness.size());
  replace("METAL", kMetallic.size());
  return s;
}

// Draws one full-screen triangle with `fragment` into a width x height RGBA32F target (the
// current context) and reads its pixels back; `setUniforms` sets the program's uniforms.
::testing::AssertionResult EvaluateFullScreen(const std::string& fragment, int width, int height, std::vector<float>& pixels,
                                              const std::function<void(GLuint)>& setUniforms) {
  const std::string vs = R"GLSL(#version 410 core
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  gl_Position = vec4(p, 0.0, 1.0);
}
)GLSL";
  std::string log;
  const GLuint program = LinkProgram(vs, fragment, log);
  if (program == 0) return ::testing::AssertionFailure() << log;
  GLuint tex = 0, fbo = 0, vao = 0;
  glGenTextures(1, &tex);
  glBindTexture(GL_TEXTURE_2D, tex);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex, 0);
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  if (complete) {
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glViewport(0, 0, width, height);
    glUseProgram(program);
    setUniforms(program);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    pixels.assign(std::size_t(width) * std::size_t(height) * 4, 0.0f);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, pixels.data());
    glDeleteVertexArrays(1, &vao);
  }
  glDeleteFramebuffers(1, &fbo);
  glDeleteTextures(1, &tex);
  glDeleteProgram(program);
  if (!complete) return ::testing::AssertionFailure() << "incomplete framebuffer";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(BrdfStress, GlslMatchesDoubleReferenceOverAMillionCombinations) {
  EglContext ctx;
  auto ok = ctx.Create();
  ASSERT_TRUE(ok) << ok.error().ToString();
  const std::size_t count = ComboCount();
  ASSERT_GE(count, 1000000u);
  const int width = 1024, height = int((count + width - 1) / width);

  std::vector<float> pixels;
  ASSERT_TRUE(EvaluateFullScreen(FragmentSource(), width, height, pixels, [&](GLuint program) {
    glUniform1fv(glGetUniformLocation(program, "u_angles"), GLsizei(kAngles.size()), kAngles.data());
    glUniform1fv(glGetUniformLocation(program, "u_rough"), GLsizei(kRoughness.size()), kRoughness.data());
    glUniform1fv(glGetUniformLocation(program, "u_metal"), GLsizei(kMetallic.size()), kMetallic.data());
    glUniform1i(glGetUniformLocation(program, "u_width"), width);
    glUniform1i(glGetUniformLocation(program, "u_count"), int(count));
  }));

  std::size_t nonFinite = 0, compared = 0, illConditioned = 0, outOfRange = 0, undefinedRef = 0;
  struct Worst {
    double rel;
    Combo c;
    double gpu, ref;
    int channel;
  };
  std::vector<Worst> worst;
  for (std::size_t i = 0; i < count; ++i) {
    const Combo c = Decode(i);
    const float nhF = DerivedNdotH(c.nl, c.nv, c.vh);
    const auto ref = Reference(c.nl, c.nv, DerivedNdotH<double>(c.nl, c.nv, c.vh), c.vh, c.r, c.m);
    // Conditioning: one-ulp moves of every input (N.H included: the GPU rounds it too).
    double sensitivity = 0.0;
    const float base[5] = {c.nl, c.nv, nhF, c.vh, c.r};
    for (int k = 0; k < 6; ++k) {
      for (float dir : {-1.0f, 1.0f}) {
        float v[6] = {base[0], base[1], base[2], base[3], base[4], c.m};
        v[k] = std::clamp(std::nextafter(v[k], dir * 2.0f), 0.0f, 1.0f);
        const auto moved = Reference(v[0], v[1], k == 2 ? double(v[2]) : DerivedNdotH<double>(v[0], v[1], v[3]), v[3], v[4], v[5]);
        for (int ch = 0; ch < 3; ++ch) {
          const double d = std::abs(moved[ch] - ref[ch]) / std::max(std::abs(ref[ch]), 1e-300);
          sensitivity = std::max(sensitivity, std::isfinite(d) ? d : 1e300);
        }
      }
    }
    for (int ch = 0; ch < 3; ++ch) {
      const double g = pixels[i * 4 + ch];
      if (!std::isfinite(g)) {
        ++nonFinite;
        continue;
      }
      const double r = ref[ch];
      if (!std::isfinite(r)) {
        ++undefinedRef;
        continue;
      }
      if (std::abs(r) > 1e30 || (r != 0.0 && std::abs(r) < 1e-30)) {
        ++outOfRange;
        continue;
      }
      if (sensitivity > 1e-4) {
        ++illConditioned;
        continue;
      }
      ++compared;
      const double rel = r == 0.0 ? std::abs(g) : std::abs(g - r) / std::abs(r);
      worst.push_back({rel, c, g, r, ch});
      std::push_heap(worst.begin(), worst.end(), [](const Worst& a, const Worst& b) { return a.rel > b.rel; });
      if (worst.size() > 8) {
        std::pop_heap(worst.begin(), worst.end(), [](const Worst& a, const Worst& b) { return a.rel > b.rel; });
        worst.pop_back();
      }
    }
  }
  std::sort(worst.begin(), worst.end(), [](const Worst& a, const Worst& b) { return a.rel > b.rel; });
  std::printf("BRDF stress: %zu combinations x 3 channels; NaN/Inf %zu; compared %zu; ill-conditioned %zu; "
              "outside float range %zu; undefined in the reference %zu\n",
              count, nonFinite, compared, illConditioned, outOfRange, undefinedRef);
  std::printf("worst relative errors (well-conditioned points):\n");
  for (const Worst& w : worst) {
    std::printf("  rel %.3e  N.L=%.9g N.V=%.9g V.H=%.9g roughness=%.9g metallic=%.9g ch%d gpu=%.9g ref=%.9g\n", w.rel,
                w.c.nl, w.c.nv, w.c.vh, w.c.r, w.c.m, w.channel, w.gpu, w.ref);
  }
  EXPECT_EQ(nonFinite, 0u);
  ASSERT_FALSE(worst.empty());
  EXPECT_LE(worst.front().rel, 1e-3);
  // Most of the domain must be well conditioned, or the bound says little.
  EXPECT_GT(compared, count * 3 / 2);
}

// --- KHR_materials_sheen: the Charlie lobe (hdSheenD x hdSheenV) against VisibilitySheen x
// DistributionCharlie in double precision, over N.L x N.V x V.H x sheen roughness (the
// roughness down to 0, where the lobe's exponent is largest), under the same rules.
namespace {
const std::vector<float> kSheenRoughness = {0.0f, 1e-3f, 0.01f, 0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 0.7f, 0.9f, 1.0f - 1e-7f, 1.0f};
double SheenReference(double nl, double nv, double nh, double r) { return reference::SheenBrdf(nl, nv, nh, r); }
}  // namespace

TEST(BrdfStress, SheenLobeMatchesDoubleReference) {
  EglContext ctx;
  auto ok = ctx.Create();
  ASSERT_TRUE(ok) << ok.error().ToString();
  const std::size_t na = kAngles.size(), count = na * na * na * kSheenRoughness.size();
  const int width = 512, height = int((count + width - 1) / width);
  std::string fs = "#version 410 core\n#define HD_MAX_LIGHTS 8\n#define HD_SHEEN\n";
  fs += LightingGlsl();
  fs += R"GLSL(
uniform float u_angles[24];
uniform float u_rough[12];
uniform int u_width;
uniform int u_count;
layout(location = 0) out vec4 o_color;
void main() {
  int i = int(gl_FragCoord.y) * u_width + int(gl_FragCoord.x);
  if (i >= u_count) { o_color = vec4(0.0); return; }
  int nv = i % 24; i /= 24;
  int nl = i % 24; i /= 24;
  int vh = i % 24; i /= 24;
  float NdotV = u_angles[nv], NdotL = u_angles[nl], VdotH = u_angles[vh];
  float NdotH = VdotH <= 0.0 ? 0.0 : min(1.0, (NdotL + NdotV) / (2.0 * VdotH));
  float a = hdSheenAlpha(u_rough[i]);
  o_color = vec4(min(hdSheenD(NdotH, a) * hdSheenV(NdotL, NdotV, a), HD_BIG), 0.0, 0.0, 1.0);
}
)GLSL";
  ASSERT_EQ(kAngles.size(), 24u);
  ASSERT_EQ(kSheenRoughness.size(), 12u);
  std::vector<float> pixels;
  ASSERT_TRUE(EvaluateFullScreen(fs, width, height, pixels, [&](GLuint program) {
    glUniform1fv(glGetUniformLocation(program, "u_angles"), GLsizei(na), kAngles.data());
    glUniform1fv(glGetUniformLocation(program, "u_rough"), GLsizei(kSheenRoughness.size()), kSheenRoughness.data());
    glUniform1i(glGetUniformLocation(program, "u_width"), width);
    glUniform1i(glGetUniformLocation(program, "u_count"), int(count));
  }));

  std::size_t nonFinite = 0, compared = 0, skipped = 0;
  double worst = 0.0;
  std::string worstAt;
  for (std::size_t i = 0; i < count; ++i) {
    std::size_t k = i;
    const float nv = kAngles[Digit(k, na)], nl = kAngles[Digit(k, na)], vh = kAngles[Digit(k, na)];
    const float r = kSheenRoughness[k];
    const double g = pixels[i * 4];
    if (!std::isfinite(g)) {
      ++nonFinite;
      continue;
    }
    const float nhF = DerivedNdotH(nl, nv, vh);
    const double ref = SheenReference(nl, nv, nhF, r);
    // Conditioning: one-ulp moves of N.L, N.V, N.H and the roughness.
    double sensitivity = 0.0;
    const float base[4] = {nl, nv, nhF, r};
    for (int q = 0; q < 4; ++q) {
      for (float dir : {-1.0f, 1.0f}) {
        float v[4] = {base[0], base[1], base[2], base[3]};
        v[q] = std::clamp(std::nextafter(v[q], dir * 2.0f), 0.0f, 1.0f);
        const double moved = SheenReference(v[0], v[1], v[2], v[3]);
        const double d = std::abs(moved - ref) / std::max(std::abs(ref), 1e-300);
        sensitivity = std::max(sensitivity, std::isfinite(d) ? d : 1e300);
      }
    }
    if (!std::isfinite(ref) || std::abs(ref) > 1e30 || (ref != 0.0 && std::abs(ref) < 1e-30) || sensitivity > 1e-4) {
      ++skipped;
      continue;
    }
    ++compared;
    const double rel = ref == 0.0 ? std::abs(g) : std::abs(g - ref) / std::abs(ref);
    if (rel > worst) {
      worst = rel;
      worstAt = "N.L=" + std::to_string(nl) + " N.V=" + std::to_string(nv) + " V.H=" + std::to_string(vh) + " r=" + std::to_string(r) +
                " gpu=" + std::to_string(g) + " ref=" + std::to_string(ref);
    }
  }
  std::printf("sheen stress: %zu combinations; NaN/Inf %zu; compared %zu; skipped (ill-conditioned or out of range) %zu; "
              "worst relative error %.3e at %s\n", count, nonFinite, compared, skipped, worst, worstAt.c_str());
  EXPECT_EQ(nonFinite, 0u);
  EXPECT_LE(worst, 1e-3);
  EXPECT_GT(compared, count / 2);
}

// --- KHR_materials_iridescence: the thin film's reflectance (hdIridescentFresnel) against
// reference::IridescentFresnel in double precision over cos(theta) x film IOR x thickness x
// base F0 (F0 up to 1, a white metal; thickness from 0, no film, to 1200 nm), and the whole
// BRDF with a film (hdBrdf against reference::Brdf) over N.L x N.V x V.H x roughness x
// metallic x film, under the same rules.
namespace {
const std::vector<float> kFilmIor = {1.0f, 1.0f + 1e-6f, 1.2f, 1.3f, 1.5f, 1.8f, 2.333f};
const std::vector<float> kFilmThickness = {0.0f, 1e-3f, 1.0f, 10.0f, 100.0f, 250.0f, 400.0f, 800.0f, 1200.0f};
const std::vector<float> kFilmBase = {0.0f, 0.02f, 0.04f, 0.2f, 0.5f, 0.9f, 0.9999f, 1.0f};
std::array<double, 3> FilmBase(double f0) { return {f0, 0.7 * f0, 0.3 * f0}; }
// Worst relative error and counts of a GPU/reference comparison under the stress rules.
struct StressTally {
  std::size_t nonFinite = 0, compared = 0, skipped = 0;
  double worst = 0.0;
  std::string worstAt;
  double floor = 1e-6;
  void Add(double gpu, double ref, double sensitivity, const std::string& at) {
    if (!std::isfinite(gpu)) {
      ++nonFinite;
      return;
    }
    if (!std::isfinite(ref) || std::abs(ref) > 1e30 || (ref != 0.0 && std::abs(ref) < 1e-30) || sensitivity > 1e-4) {
      ++skipped;
      return;
    }
    ++compared;
    // Relative, with an absolute floor (`floor`: the film's interference zeros, where a
    // reflectance of 1e-9 computed as 1e-8 is no visible error).
    const double rel = std::abs(gpu - ref) / std::max(std::abs(ref), floor);
    if (rel > worst) {
      worst = rel;
      char values[96];
      std::snprintf(values, sizeof values, " gpu=%.6e ref=%.6e", gpu, ref);
      worstAt = at + values;
    }
  }
};
// Evaluates `body` (GLSL statements that read case i's texels as `t[0]`..`t[texels - 1]` and
// write o_color) for every case of `cases` (`texels` RGBA32F texels a case, 256 cases a row,
// padded) with LightingGlsl and `defines`; `pixels` gets one RGBA result a case.
::testing::AssertionResult EvaluateCases(const std::string& defines, const std::string& body, int texels, std::vector<float>& cases,
                                         std::vector<float>& pixels) {
  const std::size_t count = cases.size() / std::size_t(4 * texels);
  const int width = 256, height = int((count + width - 1) / width);
  cases.resize(std::size_t(width) * height * 4 * texels, 0.0f);
  GLuint data = 0;
  glGenTextures(1, &data);
  glBindTexture(GL_TEXTURE_2D, data);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, texels * width, height, 0, GL_RGBA, GL_FLOAT, cases.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  std::string fs = "#version 410 core\n#define HD_MAX_LIGHTS 8\n" + defines + LightingGlsl();
  fs += "uniform sampler2D u_cases;\nuniform int u_width;\nuniform int u_count;\nlayout(location = 0) out vec4 o_color;\n"
        "void main() {\n  int i = int(gl_FragCoord.y) * u_width + int(gl_FragCoord.x);\n"
        "  if (i >= u_count) { o_color = vec4(0.0); return; }\n  vec4 t[" + std::to_string(texels) + "];\n"
        "  for (int k = 0; k < " + std::to_string(texels) + "; ++k) t[k] = texelFetch(u_cases, ivec2(" + std::to_string(texels) +
        " * int(gl_FragCoord.x) + k, int(gl_FragCoord.y)), 0);\n" + body + "}\n";
  auto result = EvaluateFullScreen(fs, width, height, pixels, [&](GLuint program) {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, data);
    glUniform1i(glGetUniformLocation(program, "u_cases"), 0);
    glUniform1i(glGetUniformLocation(program, "u_width"), width);
    glUniform1i(glGetUniformLocation(program, "u_count"), int(count));
  });
  glDeleteTextures(1, &data);
  return result;
}
}  // namespace

TEST(BrdfStress, IridescenceFilmMatchesDoubleReference) {
  EglContext ctx;
  auto ok = ctx.Create();
  ASSERT_TRUE(ok) << ok.error().ToString();
  const std::size_t na = kAngles.size(), ni = kFilmIor.size(), nt = kFilmThickness.size(), nb = kFilmBase.size();
  const std::size_t count = na * ni * nt * nb;
  const int width = 256, height = int((count + width - 1) / width);
  std::string fs = "#version 410 core\n#define HD_MAX_LIGHTS 8\n#define HD_IRIDESCENCE\n";
  fs += LightingGlsl();
  fs += R"GLSL(
uniform float u_angles[24];
uniform float u_ior[7];
uniform float u_thickness[9];
uniform float u_base[8];
uniform int u_width;
uniform int u_count;
layout(location = 0) out vec4 o_color;
void main() {
  int i = int(gl_FragCoord.y) * u_width + int(gl_FragCoord.x);
  if (i >= u_count) { o_color = vec4(0.0); return; }
  int c = i % 24; i /= 24;
  int k = i % 7; i /= 7;
  int t = i % 9; i /= 9;
  float f0 = u_base[i];
  o_color = vec4(hdIridescentFresnel(u_ior[k], vec3(f0, 0.7 * f0, 0.3 * f0), u_thickness[t], u_angles[c]), 1.0);
}
)GLSL";
  ASSERT_EQ(na, 24u);
  std::vector<float> pixels;
  ASSERT_TRUE(EvaluateFullScreen(fs, width, height, pixels, [&](GLuint program) {
    glUniform1fv(glGetUniformLocation(program, "u_angles"), GLsizei(na), kAngles.data());
    glUniform1fv(glGetUniformLocation(program, "u_ior"), GLsizei(ni), kFilmIor.data());
    glUniform1fv(glGetUniformLocation(program, "u_thickness"), GLsizei(nt), kFilmThickness.data());
    glUniform1fv(glGetUniformLocation(program, "u_base"), GLsizei(nb), kFilmBase.data());
    const float identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    glUniformMatrix3fv(glGetUniformLocation(program, "u_toWorking"), 1, GL_FALSE, identity);
    glUniform1i(glGetUniformLocation(program, "u_width"), width);
    glUniform1i(glGetUniformLocation(program, "u_count"), int(count));
  }));
  StressTally film;
  for (std::size_t i = 0; i < count; ++i) {
    std::size_t k = i;
    const float c = kAngles[Digit(k, na)], ior = kFilmIor[Digit(k, ni)], t = kFilmThickness[Digit(k, nt)], f0 = kFilmBase[k];
    auto ref = [&](float cc, float ii, float tt, float ff) { return reference::IridescentFresnel(1.0, ii, FilmBase(ff), tt, cc); };
    const auto r = ref(c, ior, t, f0);
    for (int ch = 0; ch < 3; ++ch) {
      double sensitivity = 0.0;
      for (int q = 0; q < 4; ++q) {
        for (float dir : {-1.0f, 1.0f}) {
          float v[4] = {c, ior, t, f0};
          v[q] = std::nextafter(v[q], dir * 1e4f);
          if (q == 0 || q == 3) v[q] = std::clamp(v[q], 0.0f, 1.0f);
          const double moved = ref(v[0], v[1], v[2], v[3])[std::size_t(ch)];
          const double d = std::abs(moved - r[std::size_t(ch)]) / std::max(std::abs(r[std::size_t(ch)]), 1e-6);
          sensitivity = std::max(sensitivity, std::isfinite(d) ? d : 1e300);
        }
      }
      film.Add(pixels[i * 4 + std::size_t(ch)], r[std::size_t(ch)], sensitivity,
               "cos=" + std::to_string(c) + " ior=" + std::to_string(ior) + " t=" + std::to_string(t) + " F0=" + std::to_string(f0) +
                   " ch" + std::to_string(ch));
    }
  }
  std::printf("film stress: %zu x 3 values; NaN/Inf %zu; compared %zu; skipped %zu; worst relative error %.3e at %s\n", count,
              film.nonFinite, film.compared, film.skipped, film.worst, film.worstAt.c_str());
  EXPECT_EQ(film.nonFinite, 0u);
  EXPECT_LE(film.worst, 1e-3);
  EXPECT_GT(film.compared, count * 3 / 2);

  // The whole BRDF with a film: two films (IOR 1.3 at 400 nm, IOR 1.8 at 300 nm).
  const std::vector<float> rough = {0.0f, 1e-3f, 0.05f, 0.3f, 0.7f, 1.0f};
  const std::vector<float> metal = {0.0f, 0.5f, 1.0f};
  const std::size_t nr = rough.size(), nm = metal.size();
  const std::size_t count2 = na * na * na * nr * nm * 2;
  const int height2 = int((count2 + 1023) / 1024);
  std::string fs2 = "#version 410 core\n#define HD_MAX_LIGHTS 8\n#define HD_IRIDESCENCE\n";
  fs2 += LightingGlsl();
  fs2 += R"GLSL(
uniform float u_angles[24];
uniform float u_rough[6];
uniform float u_metal[3];
uniform int u_count;
layout(location = 0) out vec4 o_color;
void main() {
  int i = int(gl_FragCoord.y) * 1024 + int(gl_FragCoord.x);
  if (i >= u_count) { o_color = vec4(0.0); return; }
  int nv = i % 24; i /= 24;
  int nl = i % 24; i /= 24;
  int vh = i % 24; i /= 24;
  int r = i % 6; i /= 6;
  int m = i % 3; i /= 3;
  float NdotV = u_angles[nv], NdotL = u_angles[nl], VdotH = u_angles[vh];
  float NdotH = VdotH <= 0.0 ? 0.0 : min(1.0, (NdotL + NdotV) / (2.0 * VdotH));
  vec3 irid = i == 0 ? vec3(1.0, 1.3, 400.0) : vec3(0.8, 1.8, 300.0);
  o_color = vec4(hdBrdf(NdotL, NdotV, NdotH, VdotH, vec3(0.9, 0.5, 0.1), u_metal[m], u_rough[r], 1.5, 1.0, vec3(1.0), irid), 1.0);
}
)GLSL";
  ASSERT_TRUE(EvaluateFullScreen(fs2, 1024, height2, pixels, [&](GLuint program) {
    glUniform1fv(glGetUniformLocation(program, "u_angles"), GLsizei(na), kAngles.data());
    glUniform1fv(glGetUniformLocation(program, "u_rough"), GLsizei(nr), rough.data());
    glUniform1fv(glGetUniformLocation(program, "u_metal"), GLsizei(nm), metal.data());
    const float identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    glUniformMatrix3fv(glGetUniformLocation(program, "u_toWorking"), 1, GL_FALSE, identity);
    glUniform1i(glGetUniformLocation(program, "u_count"), int(count2));
  }));
  // The diffuse part 1 - max(F_film) cancels in float where the film reflects nearly all
  // (V.H -> 0): there, values near 1e-7 carry absolute errors near 3e-8 (Schlick's part
  // has the exact polynomial 1 - (1 - x)^5; the film's sum has none), so the relative bound
  // holds above 1e-4 and an absolute 1e-7 below it.
  StressTally brdf;
  brdf.floor = 1e-4;
  for (std::size_t i = 0; i < count2; ++i) {
    std::size_t k = i;
    const float nv = kAngles[Digit(k, na)], nl = kAngles[Digit(k, na)], vh = kAngles[Digit(k, na)];
    const float r = rough[Digit(k, nr)], m = metal[Digit(k, nm)];
    auto ref = [&](float l, float v, float nh, float h, float rr) {
      reference::BrdfInputs in;
      in.NdotL = l;
      in.NdotV = v;
      in.NdotH = nh;
      in.VdotH = h;
      in.roughness = rr;
      in.metallic = m;
      in.baseColor = kBase;
      in.iridescence = k == 0 ? 1.0 : 0.8f;
      in.iridescenceIor = k == 0 ? 1.3f : 1.8f;
      in.iridescenceThickness = k == 0 ? 400.0 : 300.0;
      return reference::Brdf(in);
    };
    const float nhF = DerivedNdotH(nl, nv, vh);
    const auto rv = ref(nl, nv, nhF, vh, r);
    double sensitivity = 0.0;
    const float base[5] = {nl, nv, nhF, vh, r};
    for (int q = 0; q < 5; ++q) {
      for (float dir : {-1.0f, 1.0f}) {
        float v[5] = {base[0], base[1], base[2], base[3], base[4]};
        v[q] = std::clamp(std::nextafter(v[q], dir * 2.0f), 0.0f, 1.0f);
        const auto moved = ref(v[0], v[1], v[2], v[3], v[4]);
        for (int ch = 0; ch < 3; ++ch) {
          const double d = std::abs(moved[std::size_t(ch)] - rv[std::size_t(ch)]) / std::max(std::abs(rv[std::size_t(ch)]), 1e-300);
          sensitivity = std::max(sensitivity, std::isfinite(d) ? d : 1e300);
        }
      }
    }
    for (int ch = 0; ch < 3; ++ch) {
      brdf.Add(pixels[i * 4 + std::size_t(ch)], rv[std::size_t(ch)], sensitivity,
               "N.L=" + std::to_string(nl) + " N.V=" + std::to_string(nv) + " V.H=" + std::to_string(vh) + " r=" + std::to_string(r) +
                   " m=" + std::to_string(m) + " film" + std::to_string(k) + " ch" + std::to_string(ch));
    }
  }
  std::printf("film BRDF stress: %zu x 3 values; NaN/Inf %zu; compared %zu; skipped %zu; worst relative error %.3e at %s\n", count2,
              brdf.nonFinite, brdf.compared, brdf.skipped, brdf.worst, brdf.worstAt.c_str());
  EXPECT_EQ(brdf.nonFinite, 0u);
  EXPECT_LE(brdf.worst, 1e-3);
  EXPECT_GT(brdf.compared, count2 * 3 / 2);
}

// --- KHR_materials_anisotropy: the anisotropic lobe (hdBrdfDAnisotropic x hdBrdfVAnisotropic)
// against reference::DistributionGgxAnisotropic x VisibilitySmithGgxAnisotropic over view
// and half vectors on grids of polar angle (to grazing) and azimuth about the anisotropy
// frame, roughness down to 0.01 and strength 0..1. The inputs (the dot products, as floats)
// reach the shader through a float texture, so both sides see the same values.
TEST(BrdfStress, AnisotropicLobeMatchesDoubleReference) {
  EglContext ctx;
  auto ok = ctx.Create();
  ASSERT_TRUE(ok) << ok.error().ToString();
  const std::vector<double> thetaV = {0.0, 1e-3, 0.3, 0.8, 1.2, 1.5, 1.5697963};
  const std::vector<double> thetaH = {0.0, 1e-3, 0.2, 0.5, 0.9, 1.3};
  const std::vector<double> phis = {0.0, 0.7, 1.6, 2.5};
  const std::vector<float> rough = {0.01f, 0.1f, 0.3f, 0.6f, 1.0f};
  const std::vector<float> strengths = {0.0f, 0.3f, 0.8f, 1.0f};
  // 12 floats a case: (N.L, N.V, N.H, -) (T.H, B.H, T.V, B.V) (T.L, B.L, at, ab).
  std::vector<float> cases;
  auto dir = [](double theta, double phi) { return glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)); };
  for (double tv : thetaV) {
    for (double pv : phis) {
      for (double th : thetaH) {
        for (double ph : phis) {
          const glm::dvec3 v = dir(tv, pv), h = dir(th, ph);
          const double vh = glm::dot(v, h);
          const glm::dvec3 l = 2.0 * vh * h - v;
          if (vh <= 0.0 || l.z <= 0.0) continue;
          for (float r : rough) {
            for (float s : strengths) {
              const double alpha = double(r) * r;
              cases.insert(cases.end(), {float(l.z), float(v.z), float(h.z), 0.0f, float(h.x), float(h.y), float(v.x), float(v.y), float(l.x),
                                         float(l.y), float(reference::AnisotropicAlpha(alpha, s)), float(alpha)});
            }
          }
        }
      }
    }
  }
  const std::size_t count = cases.size() / 12;
  ASSERT_GT(count, 5000u);
  std::vector<float> pixels;
  ASSERT_TRUE(EvaluateCases("#define HD_ANISOTROPY\n", R"GLSL(
  float d = hdBrdfDAnisotropic(t[0].z, t[1].x, t[1].y, t[2].z, t[2].w);
  float v = hdBrdfVAnisotropic(t[0].x, t[0].y, t[1].z, t[1].w, t[2].x, t[2].y, t[2].z, t[2].w);
  o_color = vec4(min(d * v, HD_BIG), 0.0, 0.0, 1.0);
)GLSL", 3, cases, pixels));
  auto ref = [](const float* x) {
    return reference::DistributionGgxAnisotropic(x[2], x[4], x[5], x[10], x[11]) *
           reference::VisibilitySmithGgxAnisotropic(x[0], x[1], x[6], x[7], x[8], x[9], x[10], x[11]);
  };
  StressTally lobe;
  for (std::size_t i = 0; i < count; ++i) {
    const float* x = &cases[i * 12];
    const double r = ref(x);
    double sensitivity = 0.0;
    for (int q : {0, 1, 2, 4, 5, 6, 7, 8, 9, 10, 11}) {
      for (float d : {-1.0f, 1.0f}) {
        float moved[12];
        std::copy(x, x + 12, moved);
        moved[q] = std::nextafter(moved[q], d * 2.0f);
        const double m = ref(moved);
        sensitivity = std::max(sensitivity, std::isfinite(m) ? std::abs(m - r) / std::max(std::abs(r), 1e-300) : 1e300);
      }
    }
    char at[160];
    std::snprintf(at, sizeof at, "N.L=%.6g N.V=%.6g N.H=%.6g at=%.6g ab=%.6g", x[0], x[1], x[2], x[10], x[11]);
    lobe.Add(pixels[i * 4], r, sensitivity, at);
  }
  std::printf("anisotropic lobe stress: %zu cases; NaN/Inf %zu; compared %zu; skipped %zu; worst relative error %.3e at %s\n", count,
              lobe.nonFinite, lobe.compared, lobe.skipped, lobe.worst, lobe.worstAt.c_str());
  EXPECT_EQ(lobe.nonFinite, 0u);
  EXPECT_LE(lobe.worst, 1e-3);
  EXPECT_GT(lobe.compared, count / 2);
}

// --- KHR_materials_transmission: the thin-walled BTDF (hdBtdf, the specular lobe of the light
// mirrored through the surface, weighted by 1 - max Fd(V.H) and the transmission) against
// reference::Btdf in double precision over the mirrored configuration's N.L x N.V x N.H x V.H
// x roughness x metallic x IOR x transmission, under the same rules.
TEST(BrdfStress, TransmissionBtdfMatchesDoubleReference) {
  EglContext ctx;
  auto ok = ctx.Create();
  ASSERT_TRUE(ok) << ok.error().ToString();
  const std::vector<double> thetaV = {0.0, 1e-3, 0.3, 0.8, 1.2, 1.5, 1.5697963};
  const std::vector<double> thetaH = {0.0, 1e-3, 0.2, 0.5, 0.9, 1.3};
  const std::vector<double> phis = {0.0, 0.7, 1.6, 2.5};
  const std::vector<float> metallic = {0.0f, 0.3f, 1.0f};
  const std::vector<float> iors = {1.0f, 1.0001f, 1.5f, 2.5f};
  const std::vector<float> transmission = {0.0f, 1e-7f, 0.5f, 1.0f};
  // 8 floats a case: (N.L, N.V, N.H, V.H) (roughness, metallic, ior, transmission).
  std::vector<float> cases;
  auto dir = [](double theta, double phi) { return glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)); };
  for (double tv : thetaV) {
    for (double th : thetaH) {
      for (double ph : phis) {
        const glm::dvec3 v = dir(tv, 0.0), h = dir(th, ph);
        const double vh = glm::dot(v, h);
        const glm::dvec3 l = 2.0 * vh * h - v;  // the mirrored light, above the surface
        if (vh <= 0.0 || l.z <= 0.0) continue;
        for (float r : kRoughness) {
          for (float m : metallic) {
            for (float ior : iors) {
              for (float t : transmission) cases.insert(cases.end(), {float(l.z), float(v.z), float(h.z), float(vh), r, m, ior, t});
            }
          }
        }
      }
    }
  }
  const std::size_t count = cases.size() / 8;
  ASSERT_GT(count, 20000u);
  std::vector<float> pixels;
  ASSERT_TRUE(EvaluateCases("", R"GLSL(
  o_color = vec4(hdBtdf(t[0].x, t[0].y, t[0].z, t[0].w, vec3(0.9, 0.5, 0.1), t[1].y, t[1].x, t[1].z, 1.0, vec3(1.0), vec3(0.0), t[1].w), 1.0);
)GLSL", 2, cases, pixels));
  auto ref = [](const float* x) {
    reference::BrdfInputs in;
    in.NdotL = x[0];
    in.NdotV = x[1];
    in.NdotH = x[2];
    in.VdotH = x[3];
    in.roughness = x[4];
    in.metallic = x[5];
    in.ior = x[6];
    in.transmission = x[7];
    in.baseColor = kBase;
    return reference::Btdf(in);
  };
  StressTally btdf;
  btdf.floor = 1e-7;  // the weight 1 - max Fd vanishes at grazing V.H
  for (std::size_t i = 0; i < count; ++i) {
    const float* x = &cases[i * 8];
    const auto r = ref(x);
    for (int c = 0; c < 3; ++c) {
      double sensitivity = 0.0;
      for (int q = 0; q < 8; ++q) {
        for (float d : {-1.0f, 1.0f}) {
          float moved[8];
          std::copy(x, x + 8, moved);
          moved[q] = std::nextafter(moved[q], d * 4.0f);
          const double m = ref(moved)[std::size_t(c)];
          sensitivity = std::max(sensitivity, std::isfinite(m) ? std::abs(m - r[std::size_t(c)]) / std::max(std::abs(r[std::size_t(c)]), 1e-300) : 1e300);
        }
      }
      char at[160];
      std::snprintf(at, sizeof at, "N.L=%.6g N.V=%.6g N.H=%.6g V.H=%.6g r=%.6g m=%.3g ior=%.6g t=%.3g c%d", x[0], x[1], x[2], x[3], x[4], x[5], x[6],
                    x[7], c);
      btdf.Add(pixels[i * 4 + std::size_t(c)], r[std::size_t(c)], sensitivity, at);
    }
  }
  std::printf("transmission BTDF stress: %zu cases x 3 channels; NaN/Inf %zu; compared %zu; skipped %zu; worst relative error %.3e at %s\n",
              count, btdf.nonFinite, btdf.compared, btdf.skipped, btdf.worst, btdf.worstAt.c_str());
  EXPECT_EQ(btdf.nonFinite, 0u);
  EXPECT_LE(btdf.worst, 1e-3);
  EXPECT_GT(btdf.compared, count);
}

// The lobe's sample sets (environmentGlsl.cpp hdSharePoint): shaded per MSAA sample, each of
// a pixel's S samples takes its own share of N points of one (0,2)-sequence. Each share of 32
// must be a (0,5,2)-net (one point in every elementary interval of area 1/32: the share alone
// covers the whole lobe) and the four together a (0,7,2)-net of 128 (the pixel's union is
// stratified as one set of 128 is). Rotated copies of one Hammersley set, the scheme before,
// fail both (share 3 is no net, and the four are not one); interleaved subsets of one set are
// strips, not nets.
TEST(BrdfStress, SampleSharesAreNetsAndTogetherOneNet) {
  EglContext ctx;
  auto ok = ctx.Create();
  ASSERT_TRUE(ok) << ok.error().ToString();
  constexpr int kCount = 32, kShares = 4, kTotal = kCount * kShares;
  std::string fs = "#version 410 core\n#define HD_MAX_LIGHTS 8\n";
  fs += LightingGlsl();
  fs += R"GLSL(
layout(location = 0) out vec4 o_color;
void main() {
  int k = int(gl_FragCoord.x);
  o_color = vec4(hdSharePoint(k % 32, 32, k / 32, 4), 0.0, 1.0);
}
)GLSL";
  std::vector<float> pixels;
  ASSERT_TRUE(EvaluateFullScreen(fs, kTotal, 1, pixels, [](GLuint) {}));
  std::vector<std::array<double, 2>> points(kTotal);
  for (int k = 0; k < kTotal; ++k) {
    for (int c = 0; c < 2; ++c) {
      const double v = pixels[std::size_t(k) * 4 + std::size_t(c)];
      ASSERT_GT(v, 0.0);
      ASSERT_LT(v, 1.0);
      points[std::size_t(k)][std::size_t(c)] = v;
    }
  }
  // One point in each box [p / 2^a, (p + 1) / 2^a) x [q / 2^(m - a), ...) for every a.
  auto isNet = [](const std::vector<std::array<double, 2>>& pts, int m) {
    for (int a = 0; a <= m; ++a) {
      std::vector<int> boxes(std::size_t(1) << m, 0);
      for (const auto& p : pts) {
        const int x = int(p[0] * double(1 << a)), y = int(p[1] * double(1 << (m - a)));
        ++boxes[std::size_t(x) * (std::size_t(1) << (m - a)) + std::size_t(y)];
      }
      if (std::any_of(boxes.begin(), boxes.end(), [](int n) { return n != 1; })) return false;
    }
    return true;
  };
  for (int s = 0; s < kShares; ++s) {
    const std::vector<std::array<double, 2>> share(points.begin() + s * kCount, points.begin() + (s + 1) * kCount);
    EXPECT_TRUE(isNet(share, 5)) << "share " << s;
  }
  EXPECT_TRUE(isNet(points, 7)) << "the four shares together";
}

#include "environment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <list>
#include <memory>
#include <mutex>
#include <vector>

#include <epoxy/gl.h>
#include <glm/gtc/matrix_transform.hpp>

#include "glShader.h"
#include "environmentCube.h"
#include "ibl.h"
#include "imageInput.h"

namespace hdgltf::gl {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kIrradianceSize = 16;
constexpr int kLowestMipSize = 16;  // the glossy chain stops at 16x16
constexpr int kRoughSize = 16, kRoughLayers = 6;
#include "brdfLutBaked.inc"  // kBakedBrdfLut: the default size's table, made at build time

}  // namespace

// The BRDF table depends only on its size: the default size's is baked in at build time
// (makeBrdfLut.cpp), any other is computed once per process and shared by every environment
// (a batch's jobs under different HDRIs), at most a few sizes held.
std::vector<glm::vec3> BrdfLut(int size) {
  if (size == kBakedBrdfLutSize && kBakedBrdfLutSamples == kBrdfLutSamples) {
    std::vector<glm::vec3> lut(std::size_t(size) * std::size_t(size));
    for (std::size_t i = 0; i < lut.size(); ++i) lut[i] = glm::vec3(kBakedBrdfLut[3 * i], kBakedBrdfLut[3 * i + 1], kBakedBrdfLut[3 * i + 2]);
    return lut;
  }
  static std::mutex mutex;
  static std::list<std::pair<int, std::shared_ptr<const std::vector<glm::vec3>>>> tables;  // most recent first
  std::unique_lock lock(mutex);
  for (auto it = tables.begin(); it != tables.end(); ++it) {
    if (it->first == size) {
      tables.splice(tables.begin(), tables, it);
      return *tables.front().second;
    }
  }
  lock.unlock();
  auto table = std::make_shared<const std::vector<glm::vec3>>(GenerateBrdfLut(size, kBrdfLutSamples));
  lock.lock();
  tables.emplace_front(size, table);
  if (tables.size() > 4) tables.pop_back();
  return *table;
}

namespace {

// Diffuse irradiance is summed over every coarse cell of the environment (kPatchesX x
// kPatchesY, energy-exact, at their centroids) instead of importance-sampled.
constexpr int kPatchesX = 64, kPatchesY = 32;
constexpr int kMaxLights = GlEnvironment::kMaxLights;
constexpr int kDefaultWidth = 512, kDefaultHeight = 256;

const char* kFullScreenVs = R"GLSL(#version 410 core
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  gl_Position = vec4(p, 0.0, 1.0);
}
)GLSL";

// Direction through texel (s, t) of a cube face, in OpenGL's face layout (spec table 8.19).
const char* kCubeDirGlsl = R"GLSL(
const float HD_PI = 3.14159265358979;
vec3 hdCubeDir(int face, vec2 st) {
  vec2 c = st * 2.0 - 1.0;
  if (face == 0) return vec3(1.0, -c.y, -c.x);
  if (face == 1) return vec3(-1.0, -c.y, c.x);
  if (face == 2) return vec3(c.x, 1.0, c.y);
  if (face == 3) return vec3(c.x, -1.0, -c.y);
  if (face == 4) return vec3(c.x, -c.y, 1.0);
  return vec3(-c.x, -c.y, -1.0);
}
vec2 hdEquirectUv(vec3 e) {
  return vec2(0.5 + atan(e.z, e.x) / (2.0 * HD_PI), acos(clamp(e.y, -1.0, 1.0)) / HD_PI);
}
)GLSL";

// Prefiltering. Specular (u_lambertian = 0): the split-sum radiance term with N = V = R,
// GGX importance samples weighted by N.L. Diffuse (u_lambertian = 1): cosine-weighted mean
// radiance (irradiance / pi). Each sample reads the source mip whose texel solid angle
// matches the sample's solid angle 1 / (N pdf), plus one mip of bias.
const char* kFilterFs = R"GLSL(
uniform samplerCube u_source;
uniform int u_face;
uniform int u_size;
uniform float u_sourceSize;
uniform int u_samples;
uniform float u_roughness;
uniform int u_lambertian;
uniform int u_bruteForce;     // 1: irradiance summed over every cell of the environment (u_patch*)
uniform sampler2D u_patchEnergy;  // rgb: radiance x solid angle of a coarse cell, a: its solid angle
uniform sampler2D u_patchDir;     // xyz: the cell's luminance centroid
// The extended lights' radiance per unit of the source's A that this level keeps (1 - the
// share the lights carry at its alpha, ExtendedLightShare).
uniform vec3 u_extendedKeep;
out vec4 o_color;
float hdRadicalInverse(uint i) { return float(bitfieldReverse(i)) * 2.3283064365386963e-10; }
// Irradiance / pi: the cosine-weighted sum of every cell's energy at its centroid.
vec3 hdBruteForce(vec3 n) {
  ivec2 size = textureSize(u_patchEnergy, 0);
  vec3 sum = vec3(0.0);
  for (int y = 0; y < size.y; ++y) {
    for (int x = 0; x < size.x; ++x) {
      float NdotL = dot(n, texelFetch(u_patchDir, ivec2(x, y), 0).xyz);
      if (NdotL > 0.0) sum += texelFetch(u_patchEnergy, ivec2(x, y), 0).rgb * NdotL;
    }
  }
  return sum / HD_PI;
}
void main() {
  vec3 n = normalize(hdCubeDir(u_face, gl_FragCoord.xy / float(u_size)));
  if (u_bruteForce == 1) {
    o_color = vec4(hdBruteForce(n), 1.0);
    return;
  }
  vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 t = normalize(cross(up, n));
  vec3 b = cross(n, t);
  float a = u_roughness * u_roughness;
  float a2 = a * a;
  float texelSolidAngle = 4.0 * HD_PI / (6.0 * u_sourceSize * u_sourceSize);
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (int i = 0; i < u_samples; ++i) {
    vec2 xi = vec2((float(i) + 0.5) / float(u_samples), hdRadicalInverse(uint(i)));
    float phi = 2.0 * HD_PI * xi.x;
    float cosT, pdf;
    if (u_lambertian == 1) {
      cosT = sqrt(1.0 - xi.y);
      pdf = cosT / HD_PI;
    } else {
      cosT = sqrt((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y));
      float f = (1.0 - cosT) * (1.0 + cosT) + cosT * cosT * a2;
      pdf = a2 / (HD_PI * f * f) / 4.0;  // D(h) N.H / (4 V.H) with V = N
    }
    float sinT = sqrt(max(0.0, 1.0 - cosT * cosT));
    vec3 h = t * (sinT * cos(phi)) + b * (sinT * sin(phi)) + n * cosT;
    vec3 l = u_lambertian == 1 ? h : 2.0 * dot(n, h) * h - n;
    float NdotL = dot(n, l);
    if (NdotL <= 0.0) continue;
    // A mirror (roughness 0) reads the source at full resolution.
    float lod = u_lambertian == 0 && a2 == 0.0
                    ? 0.0
                    : 0.5 * log2(max(1.0 / (float(u_samples) * max(pdf, 1e-8)) / texelSolidAngle, 1.0)) + 1.0;
    vec4 texel = textureLod(u_source, l, lod);
    vec3 c = texel.rgb + texel.a * u_extendedKeep;
    float w = u_lambertian == 1 ? 1.0 : NdotL;
    sum += c * w;
    weight += w;
  }
  o_color = vec4(weight > 0.0 ? sum / weight : vec3(0.0), 1.0);
}
)GLSL";

void AllocateCube(TextureHandle& tex, int size, int levels) {
  GLuint t = 0;
  glGenTextures(1, &t);
  tex.Reset(t);
  glBindTexture(GL_TEXTURE_CUBE_MAP, t);
  glTexStorage2D(GL_TEXTURE_CUBE_MAP, levels, GL_RGBA16F, size, size);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, levels - 1);
  for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) glTexParameteri(GL_TEXTURE_CUBE_MAP, w, GL_CLAMP_TO_EDGE);
}

void Upload2D(TextureHandle& tex, GLenum internal, GLenum format, int w, int h, const float* data, bool mipmaps, bool repeatS) {
  GLuint t = 0;
  glGenTextures(1, &t);
  tex.Reset(t);
  glBindTexture(GL_TEXTURE_2D, t);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal), w, h, 0, format, GL_FLOAT, data);
  if (mipmaps) {
    // The 2x2 box chain glGenerateMipmap makes, built here: on llvmpipe the driver's
    // generator compiles its blit shaders in every process (~0.1 s of a render).
    const int channels = format == GL_RGBA ? 4 : format == GL_RGB ? 3 : format == GL_RG ? 2 : 1;
    std::vector<float> finer(data, data + std::size_t(w) * h * channels), coarser;
    int fw = w, fh = h;
    for (int level = 1; fw > 1 || fh > 1; ++level) {
      const int cw = std::max(1, fw / 2), ch = std::max(1, fh / 2);
      coarser.assign(std::size_t(cw) * ch * channels, 0.0f);
      for (int y = 0; y < ch; ++y) {
        const int y0 = std::min(2 * y, fh - 1), y1 = std::min(2 * y + 1, fh - 1);
        for (int x = 0; x < cw; ++x) {
          const int x0 = std::min(2 * x, fw - 1), x1 = std::min(2 * x + 1, fw - 1);
          for (int c = 0; c < channels; ++c) {
            auto at = [&](int xx, int yy) { return finer[(std::size_t(yy) * fw + xx) * channels + c]; };
            coarser[(std::size_t(y) * cw + x) * channels + c] = 0.25f * (at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1));
          }
        }
      }
      glTexImage2D(GL_TEXTURE_2D, level, GLint(internal), cw, ch, 0, format, GL_FLOAT, coarser.data());
      finer.swap(coarser);
      fw = cw;
      fh = ch;
    }
  }
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mipmaps ? GL_LINEAR : GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, repeatS ? GL_REPEAT : GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

int Log2Floor(int v) {
  int l = 0;
  while ((v >> (l + 1)) > 0) ++l;
  return l;
}

}  // namespace

std::vector<float> DefaultEnvironmentImage(int width, int height) {
  // The sky and ground colors and the 0.8 intensity are those of the analytic default the
  // renderer used before environments were images; see docs/rendering.md.
  const float sky[3] = {0.62f, 0.72f, 0.90f}, ground[3] = {0.28f, 0.25f, 0.22f};
  constexpr float kIntensity = 0.8f, kBlend = 0.02f;
  std::vector<float> px(std::size_t(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    const double dirY = std::cos(kPi * (y + 0.5) / height);
    const double t = std::clamp((dirY + kBlend) / (2.0 * kBlend), 0.0, 1.0);
    const double s = t * t * (3.0 - 2.0 * t);
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < 3; ++c) px[(std::size_t(y) * width + x) * 3 + c] = float(kIntensity * (ground[c] + (sky[c] - ground[c]) * s));
    }
  }
  return px;
}

EnvironmentData ComputeEnvironmentData(std::vector<float> rgb, int width, int height, int cubeSize) {
  EnvironmentData d;
  std::vector<float> extended;
  d.lights = ExtractEnvironmentLights(rgb, width, height, kMaxLights, kLightContrast, &extended, &d.compactSpread, GlEnvironment::kMaxLightParts);
  glm::dvec3 rgbEnergy(0.0);
  double luminanceEnergy = 0.0, compactEnergy = 0.0, compactSpread = 0.0;
  for (const EnvironmentLight& l : d.lights) {
    if (!l.extended) {
      const double e = 0.2126 * l.energy.r + 0.7152 * l.energy.g + 0.0722 * l.energy.b;
      compactEnergy += e;
      compactSpread += e * l.spreadAlpha;
    }
  }
  if (compactEnergy > 0.0) d.compactLightSpread = float(compactSpread / compactEnergy);
  for (const EnvironmentLight& l : d.lights) {
    if (!l.extended || l.part) continue;
    rgbEnergy += glm::dvec3(l.energy);
    luminanceEnergy += 0.2126 * l.energy.r + 0.7152 * l.energy.g + 0.0722 * l.energy.b;
  }
  // A holds the extended lights' luminance over its largest value (half floats end at 65504;
  // a sun's texels may not), extendedColor the RGB of one unit of it.
  const float peak = extended.empty() ? 0.0f : *std::max_element(extended.begin(), extended.end());
  if (luminanceEnergy > 0.0 && peak > 0.0f) {
    for (float& v : extended) v /= peak;
    d.extendedColor = glm::vec3(rgbEnergy / luminanceEnergy) * peak;
  }
  d.cube = ResampleEquirectToCube(rgb.data(), width, height, cubeSize, luminanceEnergy > 0.0 && peak > 0.0f ? extended.data() : nullptr);
  d.patches = EnvironmentPatches(rgb.data(), width, height, kPatchesX, kPatchesY);
  return d;
}

void ToWorkingSpace(EnvironmentData& d, const glm::mat3& m) {
  for (EnvironmentLight& l : d.lights) l.energy = glm::max(m * l.energy, glm::vec3(0.0f));
  d.extendedColor = glm::max(m * d.extendedColor, glm::vec3(0.0f));
  for (auto& level : d.cube.levels) {
    for (auto& face : level) {
      for (glm::vec4& t : face) t = glm::vec4(glm::max(m * glm::vec3(t), glm::vec3(0.0f)), t.a);
    }
  }
  for (EnvironmentPatch& p : d.patches) p.energy = glm::vec4(glm::max(m * glm::vec3(p.energy), glm::vec3(0.0f)), p.energy.a);
}

glm::mat3 EnvironmentRotation(float degrees) {
  // +90 degrees: rotation 0 agrees with the Khronos Sample Renderer's default orientation.
  const double a = glm::radians(double(degrees) + 90.0);
  return glm::mat3(glm::rotate(glm::dmat4(1.0), a, glm::dvec3(0.0, 1.0, 0.0)));
}

Expected<void> GlEnvironment::EnsurePrograms() {
  if (_filter) return {};
  std::string log;
  const std::string head = std::string("#version 410 core\n") + kCubeDirGlsl;
  const GLuint b = LinkProgram(kFullScreenVs, head + kFilterFs, log);
  if (!b) return MakeError(ErrorCode::ShaderCompile, "environment filter shader: " + log.substr(0, log.find('\n')));
  _filter.Reset(b);
  GLuint f = 0, v = 0;
  glGenFramebuffers(1, &f);
  _fbo.Reset(f);
  glGenVertexArrays(1, &v);
  _vao.Reset(v);
  return {};
}

GlEnvironment::LoadedImage GlEnvironment::LoadImage(const std::string& file, int cubeSize) {
  LoadedImage out;
  if (file.empty()) {  // the default environment: generated
    out.width = kDefaultWidth;
    out.height = kDefaultHeight;
    out.pixels = DefaultEnvironmentImage(out.width, out.height);
    if (cubeSize > 0) {
      out.data = ComputeEnvironmentData(out.pixels, out.width, out.height, cubeSize);
      out.dataCubeSize = cubeSize;
    }
    return out;
  }
  auto img = io::ReadRgbImage(file);
  if (!img) {
    out.status = img.error();
    return out;
  }
  out.width = img->width;
  out.height = img->height;
  out.pixels = std::move(img->pixels);
  if (cubeSize > 0) {
    out.data = ComputeEnvironmentData(out.pixels, out.width, out.height, cubeSize);
    out.dataCubeSize = cubeSize;
  }
  return out;
}

void GlEnvironment::Prefetch(const EnvironmentSettings& sIn) {
  const int lutSize = std::clamp(sIn.lutSize, 8, 1024);
  const bool needImage = sIn.file != _loadedFile;  // the default one (empty) too: it is generated
  const bool needLut = lutSize != _lutSizeBuilt;
  if (!needImage && !needLut) return;
  if (_pending && _pending->file == sIn.file && _pending->lutSize == lutSize) return;  // already on its way
  _pending.reset();
  Pending p;
  p.file = sIn.file;
  p.lutSize = lutSize;
  const int cubeSize = 1 << Log2Floor(std::clamp(sIn.cubeSize, 16, 2048));
  if (needImage) p.image = std::async(std::launch::async, [file = sIn.file, cubeSize] { return LoadImage(file, cubeSize); });
  // The built-in table is a copy of static data: it is made where it is taken, on no thread.
  const bool baked = lutSize == kBakedBrdfLutSize && kBakedBrdfLutSamples == kBrdfLutSamples;
  if (needLut) p.lut = std::async(baked ? std::launch::deferred : std::launch::async, [lutSize] { return BrdfLut(lutSize); });
  _pending = std::move(p);
}


std::size_t GlEnvironment::GetResidentBytes() const {
  const std::size_t image = _image.size() * sizeof(float);           // CPU copy, RGB float
  std::size_t cube = 0;                                             // CPU levels (RGBA + coverage)
  for (const auto& level : _data.cube.levels) {
    for (const auto& face : level) cube += face.size() * (sizeof(glm::vec4) + sizeof(float));
  }
  const std::size_t edge = std::size_t(_settings.cubeSize);
  const std::size_t sourceGpu = 6 * edge * edge * 8 * 4 / 3;         // RGBA16F-sized, mipmapped
  const std::size_t chainGpu = sourceGpu / 4 + 6 * 16 * 16 * 8 * 7;   // glossy chain, rough layers, irradiance
  return image + image * 4 / 3 + cube + sourceGpu + chainGpu;       // the equirect on the GPU (RGBA)
}

Expected<void> GlEnvironment::Prepare(const EnvironmentSettings& sIn, const glm::mat3& toWorking) {
  EnvironmentSettings s = sIn;
  s.cubeSize = 1 << Log2Floor(std::clamp(s.cubeSize, 16, 2048));
  s.samples = std::clamp(s.samples, 1, 65536);
  s.lutSize = std::clamp(s.lutSize, 8, 1024);
  if (_valid && s == _settings && toWorking == _toWorking) {
    _lastPrepareMs = 0.0;
    return {};
  }
  const auto start = std::chrono::steady_clock::now();
  if (auto ok = EnsurePrograms(); !ok) return ok;
  const bool imageChanged = s.file != _loadedFile || toWorking != _toWorking;
  bool pendingData = false;
  if (imageChanged) {
    // Read (or generate) the image, move it to the working space (uploaded with its lights' spread below).
    {
      LoadedImage img;
      if (_pending && _pending->file == s.file && _pending->image.valid()) {
        img = _pending->image.get();
      } else {
        img = LoadImage(s.file, 0);
      }
      if (!img.status) {
        _valid = false;
        return img.status.error();
      }
      _width = img.width;
      _height = img.height;
      _image = std::move(img.pixels);
      if (img.dataCubeSize == s.cubeSize) {
        // Built in the background from the image's radiance; moved to the working space here
        // (every part of it is linear in the radiance).
        _data = std::move(img.data);
        if (toWorking != glm::mat3(1.0f)) ToWorkingSpace(_data, toWorking);
        pendingData = true;
      }
    }
    if (toWorking != glm::mat3(1.0f)) {
      for (std::size_t p = 0; p < _image.size(); p += 3) {
        const glm::vec3 c = toWorking * glm::vec3(_image[p], _image[p + 1], _image[p + 2]);
        for (int k = 0; k < 3; ++k) _image[p + k] = std::max(0.0f, c[k]);
      }
    }
    _dataCubeSize = pendingData ? s.cubeSize : 0;
    _loadedFile = s.file;
    _toWorking = toWorking;
    _cdfBuilt = false;
    _valid = false;
  }
  if (_dataCubeSize != s.cubeSize) {
    _data = ComputeEnvironmentData(_image, _width, _height, s.cubeSize);
    _dataCubeSize = s.cubeSize;
    _valid = false;
  }
  if (!_data.compactSpread.empty() || imageChanged) UploadEquirect();
  if (!_valid || s.cubeSize != _settings.cubeSize || s.samples != _settings.samples) BuildCubes(s.cubeSize, s.samples);
  if (s.lutSize != _lutSizeBuilt) {
    const std::vector<glm::vec3> lut = _pending && _pending->lutSize == s.lutSize && _pending->lut.valid()
                                           ? _pending->lut.get()
                                           : BrdfLut(s.lutSize);
    Upload2D(_lut, GL_RGB32F, GL_RGB, s.lutSize, s.lutSize, &lut[0].x, false, false);
    glBindTexture(GL_TEXTURE_2D, _lut.Get());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    _lutSizeBuilt = s.lutSize;
  }
  if (s.reference && !_cdfBuilt) BuildCdf();
  _pending.reset();  // unused results (other settings won) are dropped; futures join here
  _settings = s;
  _valid = true;
  ++_builds;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  _lastPrepareMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return {};
}

void GlEnvironment::UploadEquirect() {
  // RGB: the image; A: the luminance (Rec.709 weights, of the working-space values, as the
  // shader weighs them) of the texels the compact lights took, 0 elsewhere: filtered like the
  // RGB, A over the filtered luminance is the compact lights' part of any lookup. Read at its
  // finest level by the background, the mirrors and the reference mode, and by narrow lobes
  // at the mip of their width (hdEnvLobeImage): with the 2x2 box chain.
  const std::size_t texels = std::size_t(_width) * std::size_t(_height);
  const bool compact = _data.compactSpread.size() == texels;
  std::vector<float> rgba(texels * 4);
  for (std::size_t i = 0; i < texels; ++i) {
    const float* c = &_image[3 * i];
    for (int k = 0; k < 3; ++k) rgba[4 * i + std::size_t(k)] = c[k];
    rgba[4 * i + 3] = compact && _data.compactSpread[i] > 0.0f ? 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2] : 0.0f;
  }
  Upload2D(_equirect, GL_RGBA32F, GL_RGBA, _width, _height, rgba.data(), true, true);
  glBindTexture(GL_TEXTURE_2D, _equirect.Get());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  _data.compactSpread = std::vector<float>();  // on the GPU now
}

void GlEnvironment::BuildCubes(int cubeSize, int samples) {
  glEnable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDepthMask(GL_FALSE);
  glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
  const GLenum buf = GL_COLOR_ATTACHMENT0;
  glDrawBuffers(1, &buf);
  glBindVertexArray(_vao.Get());
  auto drawFaces = [&](const TextureHandle& cube, int level, int size, GLuint program) {
    glViewport(0, 0, size, size);
    for (int face = 0; face < 6; ++face) {
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + face), cube.Get(), level);
      glUniform1i(glGetUniformLocation(program, "u_face"), face);
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
  };

  // 1. The source cubemap, energy-exact and with solid-angle-weighted mips, from the image
  // less its lights (built on the CPU: ComputeData).
  const int sourceLevels = int(_data.cube.levels.size());
  AllocateCube(_source, cubeSize, sourceLevels);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  for (int m = 0; m < sourceLevels; ++m) {
    for (int face = 0; face < 6; ++face) {
      glTexSubImage2D(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + face), m, 0, 0, cubeSize >> m, cubeSize >> m, GL_RGBA, GL_FLOAT,
                      _data.cube.levels[std::size_t(m)][std::size_t(face)].data());
    }
  }
  // The coarse cells the wide lobes are summed over.
  std::vector<glm::vec4> energy, dirs;
  for (const EnvironmentPatch& p : _data.patches) {
    energy.push_back(p.energy);
    dirs.push_back(p.direction);
  }
  Upload2D(_patchEnergy, GL_RGBA32F, GL_RGBA, kPatchesX, kPatchesY, &energy[0].x, false, false);
  Upload2D(_patchDir, GL_RGBA32F, GL_RGBA, kPatchesX, kPatchesY, &dirs[0].x, false, false);

  // 2. Specular, from the environment less its lights (the mirror reads the image itself):
  // the glossy chain, mip m of size cubeSize / 2^(m+1) at the GGX alpha whose lobe spans
  // about a texel, (pi / 2) / size, from alpha(cubeSize / 2) up to kGlossyEndRoughness; then
  // the rough layers, kRoughLayers cubes of kRoughSize at roughness kGlossyEndRoughness .. 1.
  const int chainSize = std::max(cubeSize / 2, kLowestMipSize);
  _glossyAlphas.clear();
  for (int size = chainSize; size >= kLowestMipSize; size /= 2) _glossyAlphas.push_back(float(0.5 * kPi / size));
  _mipCount = int(_glossyAlphas.size());
  AllocateCube(_specular, chainSize, _mipCount);
  {
    GLuint t = 0;
    glGenTextures(1, &t);
    _rough.Reset(t);
    glBindTexture(GL_TEXTURE_CUBE_MAP_ARRAY, t);
    glTexStorage3D(GL_TEXTURE_CUBE_MAP_ARRAY, 1, GL_RGBA16F, kRoughSize, kRoughSize, 6 * kRoughLayers);
    glTexParameteri(GL_TEXTURE_CUBE_MAP_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_CUBE_MAP_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (GLenum w : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) glTexParameteri(GL_TEXTURE_CUBE_MAP_ARRAY, w, GL_CLAMP_TO_EDGE);
  }
  AllocateCube(_irradiance, kIrradianceSize, 1);
  const GLuint f = _filter.Get();
  glUseProgram(f);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_CUBE_MAP, _source.Get());
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, _patchEnergy.Get());
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, _patchDir.Get());
  glUniform1i(glGetUniformLocation(f, "u_source"), 0);
  glUniform1i(glGetUniformLocation(f, "u_patchEnergy"), 1);
  glUniform1i(glGetUniformLocation(f, "u_patchDir"), 2);
  glUniform1f(glGetUniformLocation(f, "u_sourceSize"), float(cubeSize));
  glUniform1i(glGetUniformLocation(f, "u_lambertian"), 0);
  glUniform1i(glGetUniformLocation(f, "u_bruteForce"), 0);
  glUniform1i(glGetUniformLocation(f, "u_samples"), samples);
  // Each level and layer keeps the part of the extended lights that the lights do not carry
  // at its alpha (the shader's hdEnvPrefilteredExtendedWeight interpolates the same shares).
  auto keepExtended = [&](float alpha) {
    const glm::vec3 keep = (1.0f - ExtendedLightShare(alpha)) * _data.extendedColor;
    glUniform3fv(glGetUniformLocation(f, "u_extendedKeep"), 1, &keep.x);
  };
  for (int m = 0; m < _mipCount; ++m) {
    const int size = chainSize >> m;
    glUniform1i(glGetUniformLocation(f, "u_size"), size);
    glUniform1f(glGetUniformLocation(f, "u_roughness"), std::sqrt(_glossyAlphas[std::size_t(m)]));
    keepExtended(_glossyAlphas[std::size_t(m)]);
    drawFaces(_specular, m, size, f);
  }
  glViewport(0, 0, kRoughSize, kRoughSize);
  glUniform1i(glGetUniformLocation(f, "u_size"), kRoughSize);
  _roughStart = std::sqrt(_glossyAlphas.back());
  for (int layer = 0; layer < kRoughLayers; ++layer) {
    const float roughness = _roughStart + (1.0f - _roughStart) * float(layer) / float(kRoughLayers - 1);
    glUniform1f(glGetUniformLocation(f, "u_roughness"), roughness);
    keepExtended(roughness * roughness);
    for (int face = 0; face < 6; ++face) {
      glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, _rough.Get(), 0, layer * 6 + face);
      glUniform1i(glGetUniformLocation(f, "u_face"), face);
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
  }
  glUniform1i(glGetUniformLocation(f, "u_size"), kIrradianceSize);
  glUniform1i(glGetUniformLocation(f, "u_lambertian"), 1);
  glUniform1i(glGetUniformLocation(f, "u_bruteForce"), 1);  // the cells hold the image less every light
  glUniform1i(glGetUniformLocation(f, "u_samples"), samples);
  drawFaces(_irradiance, 0, kIrradianceSize, f);
  glBindVertexArray(0);
  glDepthMask(GL_TRUE);
}

void GlEnvironment::BuildCdf() {
  // Piecewise-constant density over texels, proportional to luminance * sin(theta): the
  // marginal CDF over rows and one conditional CDF per row (both inclusive, ending at 1).
  const int w = _width, h = _height;
  std::vector<float> lum(std::size_t(w) * h), density(std::size_t(w) * h);
  for (std::size_t p = 0; p < lum.size(); ++p) {
    const float* c = &_image[p * 3];
    lum[p] = 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
  }
  // Weight: the 3x3 maximum (x wraps around, y clamps), so any direction where bilinear
  // filtering gives radiance has a density that covers it.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float m = 0.0f;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = std::clamp(y + dy, 0, h - 1);
        for (int dx = -1; dx <= 1; ++dx) m = std::max(m, lum[std::size_t(yy) * w + std::size_t((x + dx + w) % w)]);
      }
      density[std::size_t(y) * w + x] = m;
    }
  }
  std::vector<float> conditional(std::size_t(w) * h), marginal(h);
  std::vector<double> rowSum(h, 0.0);
  double total = 0.0;
  for (int y = 0; y < h; ++y) {
    const double sinT = std::sin(kPi * (y + 0.5) / h);
    double acc = 0.0;
    for (int x = 0; x < w; ++x) {
      acc += density[std::size_t(y) * w + x];
      conditional[std::size_t(y) * w + x] = float(acc);
    }
    for (int x = 0; x < w; ++x) {
      float& v = conditional[std::size_t(y) * w + x];
      v = acc > 0.0 ? float(v / acc) : float(x + 1) / float(w);
    }
    rowSum[y] = acc * sinT;
    total += rowSum[y];
  }
  double acc = 0.0;
  for (int y = 0; y < h; ++y) {
    acc += rowSum[y];
    marginal[y] = total > 0.0 ? float(acc / total) : float(y + 1) / float(h);
  }
  // pdf(direction) = weight * sin(theta_row) / total * W H / (2 pi^2 sin(theta)).
  _pdfScale = total > 0.0 ? float(double(w) * h / (2.0 * kPi * kPi * total)) : 0.0f;
  Upload2D(_marginal, GL_R32F, GL_RED, h, 1, marginal.data(), false, false);
  Upload2D(_conditional, GL_R32F, GL_RED, w, h, conditional.data(), false, false);
  Upload2D(_density, GL_R32F, GL_RED, w, h, density.data(), false, false);
  _cdfBuilt = true;
}

int GlEnvironment::GetRoughLayers() const { return kRoughLayers; }

void GlEnvironment::Bind(int firstUnit) const {
  auto bind = [&](int unit, GLenum target, const TextureHandle& t) {
    glActiveTexture(GLenum(GL_TEXTURE0 + firstUnit + unit));
    glBindTexture(target, t.Get());
    glBindSampler(GLuint(firstUnit + unit), 0);
  };
  bind(kUnitSpecular, GL_TEXTURE_CUBE_MAP, _specular);
  bind(kUnitRough, GL_TEXTURE_CUBE_MAP_ARRAY, _rough);
  bind(kUnitSource, GL_TEXTURE_CUBE_MAP, _source);
  bind(kUnitIrradiance, GL_TEXTURE_CUBE_MAP, _irradiance);
  bind(kUnitLut, GL_TEXTURE_2D, _lut);
  bind(kUnitEquirect, GL_TEXTURE_2D, _equirect);
  bind(kUnitMarginal, GL_TEXTURE_2D, _marginal);
  bind(kUnitConditional, GL_TEXTURE_2D, _conditional);
  bind(kUnitDensity, GL_TEXTURE_2D, _density);
}

}  // namespace hdgltf::gl

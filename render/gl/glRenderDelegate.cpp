#include "glRenderDelegate.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/matrix.hpp>

#include "glShader.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::gl {

// --- Delegate -----------------------------------------------------------------------------

GlRenderDelegate::GlRenderDelegate() {
  _param.registry = &NodeRegistry::GetBuiltin();
  _param.subdivision = &_subdivision;
  _param.delegate = this;
}

GlRenderDelegate::~GlRenderDelegate() {
  // GL objects must die while the context is current.
  if (_initialized) _context.MakeCurrent();
  _programs.clear();
  _samplers.clear();
  _background.reset();
  _environments.clear();
}

Expected<void> GlRenderDelegate::Initialize() {
  if (_initialized) return {};
  if (auto ok = _context.Create(); !ok) return ok;
  _initialized = true;
  _param.makeCurrent = [this] { _context.MakeCurrent(); };
  GLint units = 16;
  glGetIntegerv(GL_MAX_TEXTURE_IMAGE_UNITS, &units);
  _environmentUnit = std::max(0, int(units) - GlEnvironment::kUnitCount);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &_maxTextureSize);
  _fallbackMaterial = std::make_unique<GlMaterial>(PrimPath::AbsoluteRoot().AppendChild("FallbackMaterial"));
  MaterialNetwork net;
  const PrimPath surface = _fallbackMaterial->GetId().AppendChild("surface");
  net.nodes[surface].nodeTypeId = NodeTypeTokens().gltf_pbr;
  net.terminals[MaterialTerminalTokens().surface] = {surface, NodeInputTokens().out};
  _fallbackMaterial->SetNetwork(net, _param);
  return {};
}

std::vector<Token> GlRenderDelegate::GetSupportedRprimTypes() const {
  const auto& t = PrimTypeTokens();
  return {t.mesh, t.basisCurves, t.points};
}
std::vector<Token> GlRenderDelegate::GetSupportedSprimTypes() const {
  const auto& t = PrimTypeTokens();
  return {t.material, t.camera, t.light};
}
std::vector<Token> GlRenderDelegate::GetSupportedBprimTypes() const {
  const auto& t = PrimTypeTokens();
  return {t.texture, t.renderBuffer};
}

std::unique_ptr<Rprim> GlRenderDelegate::CreateRprim(const Token& typeId, const PrimPath& id) {
  const auto& t = PrimTypeTokens();
  if (typeId == t.mesh) return std::make_unique<GlMesh>(id, PrimitiveKind::Triangles, &_param);
  if (typeId == t.basisCurves) return std::make_unique<GlMesh>(id, PrimitiveKind::Lines, &_param);
  if (typeId == t.points) return std::make_unique<GlMesh>(id, PrimitiveKind::Points, &_param);
  return nullptr;
}

std::unique_ptr<Sprim> GlRenderDelegate::CreateSprim(const Token& typeId, const PrimPath& id) {
  const auto& t = PrimTypeTokens();
  if (typeId == t.material) return std::make_unique<GlMaterial>(id);
  if (typeId == t.camera) return std::make_unique<Camera>(id);
  if (typeId == t.light) return std::make_unique<Light>(id);
  return nullptr;
}

std::unique_ptr<Bprim> GlRenderDelegate::CreateBprim(const Token& typeId, const PrimPath& id) {
  const auto& t = PrimTypeTokens();
  if (typeId == t.texture) {
    auto tex = std::make_unique<GlTexture>(id);
    _param.textures[id] = tex.get();
    return tex;
  }
  if (typeId == t.renderBuffer) return std::make_unique<GlRenderBuffer>(id);
  return nullptr;
}

std::vector<RenderSettingDescriptor> GlRenderDelegate::GetRenderSettingDescriptors() const {
  const auto& t = RenderSettingsTokens();
  return {{"Antialiasing samples per pixel (1 = off)", t.msaaSamples, 1},
          {"Shade every sample, as that many frames at the sample positions (silhouettes and grazing rims averaged like the "
           "reference); off: multisampled targets shaded once per pixel",
           t.sampleShading, true},
          {"OCIO config file (empty: $OCIO, else the shipped config)", t.ocioConfig, std::string()},
          {"OCIO display (empty: the config's default)", t.ocioDisplay, std::string()},
          {"OCIO view (empty: the display's default)", t.ocioView, std::string()},
          {"Working (rendering) color space (empty: scene_linear)", t.workingSpace, std::string()},
          {"Refine level 0..8 for meshes with a subdivision scheme (-1: the scene's)", t.refineLevel, -1},
          {"Add a default light when the scene has none", t.defaultLighting, true},
          {"Background (linear RGBA); alpha 0 shows the environment", t.clearColor, glm::vec4(0.0f)},
          {"Equirectangular environment image (.hdr/.exr); empty: the default sky over ground", t.environmentMap, std::string()},
          {"Environment intensity (multiplies its radiance)", t.environmentIntensity, 1.0f},
          {"Environment rotation about +Y in degrees", t.environmentRotation, 0.0f},
          {"Specular environment cubemap size (power of two)", t.environmentCubeSize, 128},
          {"Importance samples per prefiltered environment texel", t.environmentSamples, 64},
          {"Specular environment samples per shaded point, the lobe for the true view (0: the split sum)", Token("environmentSpecularSamples"), kDefaultSpecularSamples},
          {"Split-sum BRDF table size", t.brdfLutSize, 64},
          {"Reference mode: Monte Carlo samples per pixel (0: the fast path)", t.referenceSamples, 0},
          {"Reference mode: trace the light through a KHR_materials_volume draw's own mesh (false: the fast path's screen-space model)", Token("referenceTracesVolumes"), true},
          {"Reference mode: jitter the samples over each pixel (false: every sample at the pixel's centre, as the exact-integral harness compares)", Token("referencePixelJitter"), true},
          {"Reference mode: stop once the estimated noise, relative to the mean luminance, is at most this (0: take every sample)", t.referenceNoiseTarget, 0.0f},
          {"Environment light with the Khronos Sample Renderer's multiple-scattering compensation", t.iblMultiScatter, false},
          {"Upload textures only from the finest mip level the view can sample (the image is unchanged)", t.skipUnsampledTextureLevels, true},
          {"Store raw textures read in one or two channels as R/RG (the image is unchanged)", t.packTextureChannels, true},
          {"Draw opaque and mask prims that share geometry and material as instanced batches (the image is unchanged)", Token("drawBatching"), true},
          {"Skip prims and batches whose bounds lie outside the view frustum (the image is unchanged)", Token("frustumCulling"), true},
          {"After transform edits alone, redraw only the pixels the moved prims covered or cover (the image is unchanged)", Token("incrementalRedraw"), true},
          {"Draw the opaque prims' depth first, so that only the fragments in front are shaded (the image is unchanged)", Token("depthPrepass"), true}};
}

bool GlRenderDelegate::BatchesDraws() const { return ValueGetOr(GetRenderSetting(Token("drawBatching"), true), true); }
bool GlRenderDelegate::ReferenceTracesVolumes() const { return ValueGetOr(GetRenderSetting(Token("referenceTracesVolumes"), true), true); }
bool GlRenderDelegate::CullsToFrustum() const { return ValueGetOr(GetRenderSetting(Token("frustumCulling"), true), true); }
bool GlRenderDelegate::RedrawsIncrementally() const { return ValueGetOr(GetRenderSetting(Token("incrementalRedraw"), true), true); }
bool GlRenderDelegate::DrawsDepthFirst() const { return ValueGetOr(GetRenderSetting(Token("depthPrepass"), true), true); }

std::map<std::string, Value> GlRenderDelegate::GetRenderStats() const {
  return {{"programsCompiled", int(_programsCompiled)},
          {"programsCached", int(_programs.size())},
          {"depthProgramsCached", int(_depthProgram != nullptr)},
          {"depthPrepassDraws", double(_depthPrepassDraws)},
          {"texturesUploaded", int(_texturesUploaded)},
          {"textureBytesUploaded", double(_textureBytesUploaded)},
          {"textureLevelsSkipped", int(_textureLevelsSkipped)},
          {"texturesPacked", int(_texturesPacked)},
          {"meshesUploaded", int(_meshesUploaded)},
          {"drawCalls", int(_drawCalls)},
          {"instancesDrawn", double(_instancesDrawn)},
          {"instancesCulled", double(_instancesCulled)},
          {"batchesBuilt", double(_batchesBuilt)},
          {"batchBuilds", int(_batchBuilds)},
          {"instancesUpdated", double(_instancesUpdated)},
          {"redrawnPixels", double(_redrawnPixels)},
          {"incrementalFrames", double(_incrementalFrames)},
          {"geometriesShared", double(_geometriesShared)},
          {"geometriesLive", int(_geometries.LiveCount())},
          {"textureBinds", int(_textureBinds)},
          {"samplePositions", ValueArray<glm::vec2>(_samplePositions)},
          {"context", _context.Describe()},
          {"workingSpace", _workingSpace},
          {"displayPrograms", int(_displayTransform.GetProgramCount())},
          {"refinerBuilds", int(_subdivision.GetRefinerBuildCount())},
          {"environmentBuilds", EnvironmentBuilds()},
          {"sheenTableUploads", _sheenTableUploads},
          {"transmissionCaptures", double(_transmissionCaptures)},
          {"volumeTraceBuilds", double(_volumeTraceBuilds)},
          {"environmentMs", _environment ? _environment->GetLastPrepareMs() : 0.0},
          {"environmentsCached", int(_environments.size())},
          {"environmentEvictions", int(_environmentEvictions)},
          {"environmentError", _environmentError},
          {"referenceSamples", _referenceSamplesTaken},
          {"referenceNoise", _referenceNoise},
          {"referenceRelativeNoise", _referenceRelativeNoise},
          {"errors", [this] {
             std::string all;
             for (const auto& e : _errors) all += e + "\n";
             return all;
           }()}};
}

std::vector<std::string> GlRenderDelegate::TakeErrors() { return std::exchange(_errors, {}); }

Expected<void> GlRenderDelegate::UpdateColor() {
  if (_colorSettingsVersion == GetRenderSettingsVersion()) {
    if (_colorError.code != ErrorCode::None) return _colorError;
    return {};
  }
  _colorSettingsVersion = GetRenderSettingsVersion();
  const auto& t = RenderSettingsTokens();
  auto resolved = color::ResolveColorSettings(ValueGetOr(GetRenderSetting(t.ocioConfig), std::string()),
                                              ValueGetOr(GetRenderSetting(t.workingSpace), std::string()),
                                              ValueGetOr(GetRenderSetting(t.ocioDisplay), std::string()),
                                              ValueGetOr(GetRenderSetting(t.ocioView), std::string()));
  if (!resolved) {
    _colorError = resolved.error();
    return _colorError;
  }
  _colorError = {};
  _toWorking = resolved->toWorking;
  _workingSpace = resolved->workingSpace;
  _display = resolved->display;
  _view = resolved->view;
  _colorConfig = std::move(resolved->config);
  return {};
}

Expected<void> GlRenderDelegate::RunDisplayTransform(GLuint input, int width, int height) {
  if (auto ok = UpdateColor(); !ok) return ok;
  const std::string key = _workingSpace + "|" + _display + "|" + _view;
  auto it = _displayPrograms.find(key);
  if (it == _displayPrograms.end()) {
    auto program = _colorConfig->GetDisplayTransformGpu(_workingSpace, _display, _view);
    if (!program) return program.error();
    it = _displayPrograms.emplace(key, std::move(*program)).first;
  }
  if (auto ok = _displayTransform.Use(it->second); !ok) return ok;
  _displayTransform.Run(input, width, height);
  return {};
}

Expected<std::vector<float>> GlRenderDelegate::ApplyDisplayTransformOnGpu(const std::vector<float>& rgba, int width,
                                                                          int height) {
  if (!_initialized) return MakeError(ErrorCode::ContextCreation, "render delegate not initialized");
  if (rgba.size() != std::size_t(width) * height * 4) return MakeError(ErrorCode::InvalidValue, "pixel count mismatch");
  _context.MakeCurrent();
  GLuint tex[2] = {0, 0};
  glGenTextures(2, tex);
  TextureHandle in(tex[0]), out(tex[1]);
  glBindTexture(GL_TEXTURE_2D, in.Get());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, width, height, 0, GL_RGBA, GL_FLOAT, rgba.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);  // complete without mipmaps
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, out.Get());
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
  GLuint fbo = 0;
  glGenFramebuffers(1, &fbo);
  FramebufferHandle f(fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, out.Get(), 0);
  const GLenum buf = GL_COLOR_ATTACHMENT0;
  glDrawBuffers(1, &buf);
  if (auto ok = RunDisplayTransform(in.Get(), width, height); !ok) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return ok.error();
  }
  std::vector<float> result(rgba.size());
  glBindTexture(GL_TEXTURE_2D, out.Get());
  glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, result.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return result;
}

void GlRenderDelegate::EnsureMipChain(GlTexture& t) {
  if (t._chain || !t._image) return;
  const ImageData& img = *t._image;
  const auto& cs = ColorSpaceTokens();
  const bool raw = img.colorSpace.IsEmpty() || img.colorSpace == cs.raw;
  // Every color image that is not 8-bit sRGB is converted to linear Rec.709 with an OCIO CPU
  // processor (cached per color space); 8-bit sRGB ones decode in hardware (GL_SRGB8_ALPHA8).
  const color::CpuTransform* toLinear = raw ? nullptr : TextureConversion(img.colorSpace, t.GetId());
  const std::size_t pixels = std::size_t(img.width) * img.height;
  auto rgba = std::make_shared<std::vector<float>>(pixels * 4);
  float* out = rgba->data();
  for (std::size_t p = 0; p < pixels; ++p) {
    float c[4] = {0, 0, 0, 1};
    for (int k = 0; k < img.channels; ++k) {
      if (img.format == ImageData::Format::UInt8) {
        c[k] = float(img.pixels[p * img.channels + k]) / 255.0f;
      } else if (img.format == ImageData::Format::UInt16) {
        std::uint16_t v;
        std::memcpy(&v, &img.pixels[(p * img.channels + k) * 2], 2);
        c[k] = float(v) / 65535.0f;
      } else {
        std::memcpy(&c[k], &img.pixels[(p * img.channels + k) * 4], 4);
      }
    }
    if (img.channels < 3) {
      const float a = img.channels == 2 ? c[1] : 1.0f;
      c[1] = c[2] = c[0];
      c[3] = a;
    }
    for (int k = 0; k < 4; ++k) out[p * 4 + k] = c[k];
  }
  if (toLinear) toLinear->Apply(out, pixels, 4);
  const auto* base = reinterpret_cast<const std::uint8_t*>(out);
  t._chain = BuildMipChain(std::move(rgba), base, img.width, img.height, MipChain::Format::Float32, 4, false);
  t._image.reset();
}

bool GlRenderDelegate::SkipsUnsampledTextureLevels() const {
  return ValueGetOr(GetRenderSetting(RenderSettingsTokens().skipUnsampledTextureLevels, true), true);
}

bool GlRenderDelegate::PacksTextureChannels() const {
  return ValueGetOr(GetRenderSetting(RenderSettingsTokens().packTextureChannels, true), true);
}

void GlRenderDelegate::UploadTexture(GlTexture& t, int finest, std::uint8_t channels) {
  if (!t._chain && !t._image) t.BuildChain();  // released after an earlier complete upload
  EnsureMipChain(t);
  if (!t._chain) return;
  const MipChain& chain = *t._chain;
  const int count = int(chain.levels.size());
  finest = std::clamp(finest, 0, count - 1);
  GLuint name = 0;
  glGenTextures(1, &name);
  t._texture.Reset(name);
  glBindTexture(GL_TEXTURE_2D, name);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  const bool u8 = chain.format == MipChain::Format::UInt8;
  const std::size_t elem = u8 ? 1 : 4;
  const GLenum type = u8 ? GL_UNSIGNED_BYTE : GL_FLOAT;
  // Channels the draws read and the chain stores (a missing alpha reads 1 without storage).
  std::uint8_t stored = 0;
  for (int c = 0; c < chain.channels; ++c) stored |= std::uint8_t(1u << c);
  const std::uint8_t wanted = std::uint8_t(channels & stored);
  int packed[4] = {0, 1, 2, 3};  // chain channel of each stored texture channel
  int k = 0;
  for (int c = 0; c < 4; ++c) {
    if (wanted & (1u << c)) packed[k++] = c;
  }
  // A raw texture read in one or two channels (occlusion: R; metallic-roughness: G, B) is
  // stored as R or RG and swizzled back; sRGB color textures keep RGB(A) for hardware decode.
  const bool pack = PacksTextureChannels() && !chain.srgb && k >= 1 && k <= 2;
  GLint internal;
  GLenum format;
  if (pack) {
    internal = u8 ? (k == 1 ? GL_R8 : GL_RG8) : (k == 1 ? GL_R32F : GL_RG32F);
    format = k == 1 ? GL_RED : GL_RG;
  } else {
    // 8-bit RGB and RGBA upload as they are (GL fills alpha 1 for RGB). sRGB is decided by
    // the texture's role, never by bit depth.
    internal = u8 ? (chain.srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8) : GL_RGBA32F;
    format = chain.channels == 3 ? GL_RGB : GL_RGBA;
  }
  // Every level comes from the CPU chain (the same box filter whichever level is the finest
  // uploaded, so skipping levels changes no pixel). Immutable storage for exactly the levels
  // uploaded (one allocation in the driver).
  const MipChain::Level& top = chain.levels[std::size_t(finest)];
  glTexStorage2D(GL_TEXTURE_2D, count - finest, GLenum(internal), top.width, top.height);
  std::vector<std::uint8_t> band;  // packed rows, reused level to level
  for (int l = finest; l < count; ++l) {
    const MipChain::Level& level = chain.levels[std::size_t(l)];
    if (!pack) {
      glTexSubImage2D(GL_TEXTURE_2D, l - finest, 0, 0, level.width, level.height, format, type, level.data);
      _textureBytesUploaded += chain.LevelBytes(std::size_t(l));
      continue;
    }
    const std::size_t texel = chain.BytesPerTexel(), out = elem * std::size_t(k);
    const int rows = std::max(1, int((std::size_t(1) << 18) / (out * std::size_t(level.width))));  // ~256 KiB per band
    band.resize(std::size_t(std::min(rows, level.height)) * std::size_t(level.width) * out);
    for (int y = 0; y < level.height; y += rows) {
      const int n = std::min(rows, level.height - y);
      const std::uint8_t* src = level.data + std::size_t(y) * std::size_t(level.width) * texel;
      const std::size_t texels = std::size_t(n) * std::size_t(level.width);
      for (std::size_t i = 0; i < texels; ++i) {
        for (int j = 0; j < k; ++j) std::memcpy(&band[i * out + std::size_t(j) * elem], src + i * texel + std::size_t(packed[j]) * elem, elem);
      }
      glTexSubImage2D(GL_TEXTURE_2D, l - finest, 0, y, level.width, n, format, type, band.data());
    }
    _textureBytesUploaded += std::size_t(level.width) * std::size_t(level.height) * out;
  }
  // The sampler sees the channels where the shader reads them: each wanted one from its
  // packed slot, the others as 0 (alpha 1). Unpacked textures keep the identity swizzle.
  GLint swizzle[4] = {GL_RED, GL_GREEN, GL_BLUE, GL_ALPHA};
  if (pack) {
    for (int c = 0; c < 4; ++c) swizzle[c] = c == 3 ? GL_ONE : GL_ZERO;
    for (int j = 0; j < k; ++j) swizzle[packed[j]] = j == 0 ? GL_RED : GL_GREEN;
  }
  glTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_RGBA, swizzle);
  _textureLevelsSkipped += std::uint64_t(finest);
  t._needsUpload = false;
  t._uploadedBase = finest;
  t._uploadedChannels = pack ? std::uint8_t(wanted | (stored ^ 0xF)) : 0xF;
  _texturesPacked += pack ? 1 : 0;
  if (finest == 0) t._chain.reset();  // everything is on the GPU now (BuildChain makes it again if needed)
  ++_texturesUploaded;
}

const color::CpuTransform* GlRenderDelegate::TextureConversion(const Token& colorSpace, const PrimPath& texture) {
  auto it = _textureConversions.find(colorSpace);
  if (it != _textureConversions.end()) return it->second ? &*it->second : nullptr;
  std::optional<color::CpuTransform> cpu;
  if (_colorConfig) {
    const std::string rec709 = color::FindLinearRec709(*_colorConfig);
    auto conv = _colorConfig->GetConversionCpu(colorSpace.GetString(), rec709);
    if (conv) cpu = std::move(*conv);
    else ReportError(texture.GetString() + ": " + conv.error().message + "; uploaded unconverted");
  }
  auto& slot = _textureConversions[colorSpace];
  slot = std::move(cpu);
  return slot ? &*slot : nullptr;
}

PrimFeatures GlRenderDelegate::FeaturesOf(const GlMesh& m) const {
  PrimFeatures f;
  f.kind = m._kind;
  f.hasNormals = m._normals.size() == m._points.size() && !m._normals.empty();
  f.hasTangents = m._tangents.size() == m._points.size() && !m._tangents.empty();
  f.hasColor0 = m._color0.size() == m._points.size() && !m._color0.empty();
  f.doubleSided = m._doubleSided;
  f.reference = ReferenceSamples() > 0;
  f.perSample = ValueGetOr(GetRenderSetting(RenderSettingsTokens().sampleShading, true), true);
  for (int s = 0; s < 4; ++s) {
    if (m._st[s].size() == m._points.size() && !m._st[s].empty()) f.texcoordSets |= 1u << s;
  }
  return f;
}

void GlRenderDelegate::UploadMesh(GlMesh& m, const GlMaterial& material) {
  // Upload only what the material reads (texcoord sets, tangents under a normal map, COLOR_0
  // when the model reads it) plus positions and normals; identical content is shared.
  const PrimFeatures f = EffectiveFeatures(material._compiled, FeaturesOf(m));
  if (!m._geometryDirty && f.Bits() == m._uploadedBits && m._geometry) return;
  GeometrySource src;
  src.kind = m._kind;
  src.points = m._points;
  src.normals = m._normals;
  src.tangents = m._tangents;
  src.color0 = m._color0;
  for (int k = 0; k < 4; ++k) src.st[k] = m._st[k];
  src.indices = &m.Indices();
  src.features = f;
  bool uploaded = false;
  std::shared_ptr<GlGeometry> geometry = _geometries.Acquire(src, uploaded);
  m._geometry = std::move(geometry);
  if (uploaded) ++_meshesUploaded;
  else ++_geometriesShared;
  // The geometry keeps the indices (its identity): the prim's copy goes.
  std::vector<std::uint32_t>().swap(m._indices);
  m._indicesInGeometry = true;
  m._uploadedBits = f.Bits();
  m._geometryDirty = false;
}

void GlRenderDelegate::PrefetchResources() {
  if (!_initialized) return;
  _context.MakeCurrent();
  if (UpdateColor()) {
    // The file read and the BRDF table on other threads, then the cubes, prefiltered as a
    // pass would. An error is met again, and reported, by the pass.
    const EnvironmentSettings env = CurrentEnvironmentSettings();
    SelectEnvironment(env).Prefetch(env);
    (void)PrepareEnvironment();
  }
  glFinish();          // done before another thread takes the context
  _context.Release();  // every later entry point makes it current where it runs
}

void GlRenderDelegate::CommitResources(RenderIndex& index) {
  if (!_initialized) return;
  _context.MakeCurrent();
  if (auto ok = UpdateColor(); !ok) {
    const std::string msg = ok.error().ToString();
    if (std::find(_errors.begin(), _errors.end(), msg) == _errors.end()) _errors.push_back(msg);
  }
  // The environment's file read and BRDF table run on other threads while the meshes,
  // programs and textures upload here and in the pass (PrepareEnvironment takes them).
  {
    const EnvironmentSettings env = CurrentEnvironmentSettings();
    SelectEnvironment(env).Prefetch(env);
  }
  // A new render index (the next scene of a batch): refiners of the last one are not kept.
  if (index.GetSerial() != _indexSerial) {
    if (_indexSerial != 0) _subdivision.Clear();
    _indexSerial = index.GetSerial();
  }
  const auto& types = PrimTypeTokens();
  // Nothing but transforms changed since the last commit: no geometry or program to make.
  const std::uint64_t version = _param.drawVersion.load();
  if (version == _committedVersion) return;
  _committedVersion = version;
  {
    // The passes rebuild their draw lists for the new version: the transform log restarts.
    std::lock_guard lock(_param.movedMutex);
    _param.movedBase += _param.moved.size();
    _param.moved.clear();
  }
  // Textures upload in the render pass, from the finest mip level its view samples.
  PrimPath lastMaterialId;  // neighbouring prims usually share their material
  const GlMaterial* lastMaterial = nullptr;
  for (const PrimPath& id : index.GetRprimIds()) {
    auto* m = dynamic_cast<GlMesh*>(index.GetRprim(id));
    if (!m || !m->_visible) continue;  // hidden prims upload nothing until shown
    if (!lastMaterial || m->_materialId != lastMaterialId) {
      auto* mat = dynamic_cast<GlMaterial*>(index.GetSprim(types.material, m->_materialId));
      lastMaterial = mat && mat->_compiled.valid ? mat : _fallbackMaterial.get();
      lastMaterialId = m->_materialId;
    }
    const GlMaterial& material = *lastMaterial;
    if (m->_control && !m->_control->refineWarning.empty()) ReportError(std::exchange(m->_control->refineWarning, std::string()));
    UploadMesh(*m, material);
    ProgramFor(material, *m);  // compile now, not mid-pass
    if (DrawsDepthFirst() && material._compiled.alphaMode == 0) DepthProgram();
  }
  _geometries.Purge();
}

namespace {
std::unique_ptr<GlProgram> Link(const ShaderSources& src, std::string& log) {
  const GLuint name = LinkProgram(src.vertex, src.fragment, log);
  if (!name) return nullptr;
  auto p = std::make_unique<GlProgram>();
  p->program.Reset(name);
  return p;
}
}  // namespace

GlProgram* GlRenderDelegate::ProgramFor(const GlMaterial& material, const GlMesh& mesh) {
  const PrimFeatures f = FeaturesOf(mesh);
  const ProgramKey key = MakeProgramKey(material._compiled, f);
  auto it = _programs.find(key);
  if (it != _programs.end()) return it->second.get();
  std::string log;
  auto program = Link(GenerateShaders(material._compiled, f), log);
  if (!program) {
    std::string first = log.substr(0, log.find('\n'));
    _errors.push_back(material.GetId().GetString() + ": shader compile failed: " + first);
    _programs[key] = nullptr;  // do not retry every frame
    return nullptr;
  }
  ++_programsCompiled;
  GlProgram* raw = program.get();
  _programs[key] = std::move(program);
  return raw;
}

GlProgram* GlRenderDelegate::DepthProgram() {
  if (!_depthProgramTried) {
    _depthProgramTried = true;  // a failure is kept too: the pre-pass then draws nothing
    std::string log;
    _depthProgram = Link(GenerateDepthShaders(), log);
    if (!_depthProgram) _errors.push_back("the depth pre-pass's program failed to compile: " + log.substr(0, log.find('\n')));
  }
  return _depthProgram.get();
}

GLuint GlRenderDelegate::SamplerFor(const SamplerState& s) {
  for (auto& [state, handle] : _samplers) {
    if (state == s) return handle.Get();
  }
  GLuint name = 0;
  glGenSamplers(1, &name);
  auto wrap = [](SamplerState::Wrap w) -> GLint {
    switch (w) {
      case SamplerState::Wrap::Clamp: return GL_CLAMP_TO_EDGE;
      case SamplerState::Wrap::Mirror: return GL_MIRRORED_REPEAT;
      case SamplerState::Wrap::Constant: return GL_CLAMP_TO_BORDER;
      default: return GL_REPEAT;
    }
  };
  glSamplerParameteri(name, GL_TEXTURE_WRAP_S, wrap(s.wrapS));
  glSamplerParameteri(name, GL_TEXTURE_WRAP_T, wrap(s.wrapT));
  using Mip = SamplerState::Mip;
  const GLint minFilter = s.mip == Mip::None      ? (s.minNearest ? GL_NEAREST : GL_LINEAR)
                          : s.mip == Mip::Nearest ? (s.minNearest ? GL_NEAREST_MIPMAP_NEAREST : GL_LINEAR_MIPMAP_NEAREST)
                                                  : (s.minNearest ? GL_NEAREST_MIPMAP_LINEAR : GL_LINEAR_MIPMAP_LINEAR);
  glSamplerParameteri(name, GL_TEXTURE_MIN_FILTER, minFilter);
  glSamplerParameteri(name, GL_TEXTURE_MAG_FILTER, s.nearest ? GL_NEAREST : GL_LINEAR);
  _samplers.emplace_back(s, SamplerHandle(name));
  return name;
}

GlProgram& GlRenderDelegate::BackgroundProgram() {
  if (_background) return *_background;
  // Full-screen triangle showing the default environment in the view direction.
  ShaderSources src;
  src.vertex = R"GLSL(#version 410 core
out vec2 v_ndc;
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
  v_ndc = p;
  gl_Position = vec4(p, 1.0, 1.0);
}
)GLSL";
  src.fragment = R"GLSL(#version 410 core
in vec2 v_ndc;
layout(location = 0) out vec4 o_color;
uniform mat4 u_inverseViewRotationProjection;
uniform sampler2D u_envEquirect;
uniform float u_envIntensity;
uniform mat3 u_envRotation;
uniform vec4 u_clearColor;
const float HD_PI = 3.14159265358979;
void main() {
  if (u_clearColor.a > 0.0) { o_color = u_clearColor; return; }
  vec4 w = u_inverseViewRotationProjection * vec4(v_ndc, 1.0, 1.0);
  vec3 e = u_envRotation * normalize(w.xyz / w.w);
  vec2 uv = vec2(0.5 + atan(e.z, e.x) / (2.0 * HD_PI), acos(clamp(e.y, -1.0, 1.0)) / HD_PI);
  o_color = vec4(u_envIntensity * textureLod(u_envEquirect, uv, 0.0).rgb, 1.0);
}
)GLSL";
  std::string log;
  _background = Link(src, log);
  if (!_background) {
    _errors.push_back("background shader failed: " + log.substr(0, log.find('\n')));
    _background = std::make_unique<GlProgram>();
  }
  return *_background;
}

}  // namespace hdgltf::gl

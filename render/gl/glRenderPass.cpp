#include "glRenderPass.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <cstddef>
#include <map>

#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "hdgltf/schema/tokens.h"

namespace hdgltf::gl {
namespace {

bool AllocateTexture(GlRenderBuffer& rb) {
  if (rb._texture) return false;
  GLuint t = 0;
  glGenTextures(1, &t);
  rb._texture.Reset(t);
  glBindTexture(GL_TEXTURE_2D, t);
  switch (rb._format) {
    case AovFormat::Float32x4:
    case AovFormat::Float32x3: glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, rb._width, rb._height, 0, GL_RGBA, GL_FLOAT, nullptr); break;
    case AovFormat::Float32:
      glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, rb._width, rb._height, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
      break;
    case AovFormat::Int32: glTexImage2D(GL_TEXTURE_2D, 0, GL_R32I, rb._width, rb._height, 0, GL_RED_INTEGER, GL_INT, nullptr); break;
    case AovFormat::UNorm8x4: glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, rb._width, rb._height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr); break;
  }
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return true;
}

glm::mat4 ToFloat(const glm::dmat4& m) { return glm::mat4(m); }

void SetUniform(GlProgram& p, const CompiledNetwork::Uniform& u, const glm::mat3& toWorking) {
  const GLint loc = p.Location(u.glslName);
  if (loc < 0) return;
  switch (u.type) {
    case NodeValueType::Boolean: glUniform1i(loc, ValueGetOr(u.value, false) ? 1 : 0); break;
    case NodeValueType::Integer: glUniform1i(loc, ValueGetOr(u.value, 0)); break;
    case NodeValueType::Float: glUniform1f(loc, ValueGetOr(u.value, 0.0f)); break;
    case NodeValueType::Vector2: glUniform2fv(loc, 1, glm::value_ptr(ValueGetOr(u.value, glm::vec2(0.0f)))); break;
    case NodeValueType::Vector3: glUniform3fv(loc, 1, glm::value_ptr(ValueGetOr(u.value, glm::vec3(0.0f)))); break;
    case NodeValueType::Vector4: glUniform4fv(loc, 1, glm::value_ptr(ValueGetOr(u.value, glm::vec4(0.0f)))); break;
    // Color inputs hold linear Rec.709 (glTF factors); they move to the working space.
    case NodeValueType::Color3: glUniform3fv(loc, 1, glm::value_ptr(toWorking * ValueGetOr(u.value, glm::vec3(0.0f)))); break;
    case NodeValueType::Color4: {
      const glm::vec4 c = ValueGetOr(u.value, glm::vec4(0.0f));
      const glm::vec4 w(toWorking * glm::vec3(c), c.a);
      glUniform4fv(loc, 1, glm::value_ptr(w));
      break;
    }
    case NodeValueType::Matrix33: glUniformMatrix3fv(loc, 1, GL_FALSE, glm::value_ptr(ValueGetOr(u.value, glm::mat3(1.0f)))); break;
    default: break;
  }
}

}  // namespace

bool GlRenderPass::EnsureTargets(int width, int height, int samples, const AovBindingVector& aovs) {
  const auto& a = AovTokens();
  const GlRenderBuffer* before[5] = {_color, _normal, _primId, _depth, _displayColor};
  _color = _normal = _primId = _depth = _displayColor = nullptr;
  for (const AovBinding& b : aovs) {
    auto* rb = dynamic_cast<GlRenderBuffer*>(b.renderBuffer);
    if (!rb || rb->_width != width || rb->_height != height) continue;
    if (b.aovName == a.color) _color = rb;
    else if (b.aovName == a.normal) _normal = rb;
    else if (b.aovName == a.primId) _primId = rb;
    else if (b.aovName == a.depth) _depth = rb;
    else if (b.aovName == a.displayColor) _displayColor = rb;
  }
  const GlRenderBuffer* now[5] = {_color, _normal, _primId, _depth, _displayColor};
  bool created = !std::equal(before, before + 5, now);
  for (GlRenderBuffer* rb : {_color, _normal, _primId, _depth, _displayColor}) {
    if (rb) created = AllocateTexture(*rb) || created;
  }
  const bool sizeChanged = width != _width || height != _height || samples != _samples;
  created = created || sizeChanged;
  _width = width;
  _height = height;
  _samples = samples;
  if (!_fbo) {
    GLuint f = 0;
    glGenFramebuffers(1, &f);
    _fbo.Reset(f);
  }
  if (!_depth && (sizeChanged || !_depthFallback)) {
    GLuint t = 0;
    glGenTextures(1, &t);
    _depthFallback.Reset(t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, width, height, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, _color ? _color->_texture.Get() : 0, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, _normal ? _normal->_texture.Get() : 0, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, _primId ? _primId->_texture.Get() : 0, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D,
                         _depth ? _depth->_texture.Get() : _depthFallback.Get(), 0);
  const bool msNormal = _normal != nullptr;
  if (samples > 1 && (sizeChanged || !_msFbo || msNormal != _msNormal)) {
    // Multisampled color (+ normal when that AOV is asked for) + depth; resolved into the
    // AOV textures by blits.
    GLuint f = 0;
    glGenFramebuffers(1, &f);
    _msFbo.Reset(f);
    _msColor[1].Reset();
    _msNormal = msNormal;
    glBindFramebuffer(GL_FRAMEBUFFER, f);
    for (int i = 0; i < (msNormal ? 2 : 1); ++i) {
      GLuint r = 0;
      glGenRenderbuffers(1, &r);
      _msColor[i].Reset(r);
      glBindRenderbuffer(GL_RENDERBUFFER, r);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA32F, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_RENDERBUFFER, r);
    }
    GLuint d = 0;
    glGenRenderbuffers(1, &d);
    _msDepth.Reset(d);
    glBindRenderbuffer(GL_RENDERBUFFER, d);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, d);
    // Where the driver puts the samples (the exact harness takes its answer there too).
    GLint count = 0;
    glGetIntegerv(GL_SAMPLES, &count);
    std::vector<glm::vec2> positions(std::size_t(std::max(count, 0)));
    for (GLint i = 0; i < count; ++i) glGetMultisamplefv(GL_SAMPLE_POSITION, GLuint(i), &positions[std::size_t(i)].x);
    _delegate.SetSamplePositions(std::move(positions));
    created = true;
  }
  if (samples <= 1) {
    // Single-sampled (or sample frames): multisampled targets of an earlier frame go.
    _msFbo.Reset();
    _msColor[0].Reset();
    _msColor[1].Reset();
    _msDepth.Reset();
    _delegate.SetSamplePositions({});
  }
  return created;
}

std::vector<GlRenderPass::Draw> GlRenderPass::CollectDraws() const {
  const auto& types = PrimTypeTokens();
  std::vector<Draw> draws;
  const std::vector<PrimPath> ids = _index.GetRprimIds();
  draws.reserve(ids.size());
  // Neighbouring prims usually share their material: its lookup is kept for the next.
  PrimPath lastMaterialId;
  const GlMaterial* lastMaterial = nullptr;
  for (const PrimPath& id : ids) {
    auto* m = dynamic_cast<GlMesh*>(_index.GetRprim(id));
    if (!m || !m->_visible || !m->_geometry || m->_geometry->indexCount == 0) continue;
    if (!lastMaterial || m->_materialId != lastMaterialId) {
      auto* mat = dynamic_cast<GlMaterial*>(_index.GetSprim(types.material, m->_materialId));
      lastMaterial = mat && mat->_compiled.valid ? mat : &_delegate.FallbackMaterial();
      lastMaterialId = m->_materialId;
    }
    const GlMaterial* material = lastMaterial;
    if (m->_instances.empty()) {
      draws.push_back({m, material, 0.0, &m->_transform, m->_leftHanded});
    } else {
      // The topology's orientation covers the node; a mirroring instance flips it again.
      const bool protoMirrored = glm::determinant(glm::dmat3(m->_transform)) < 0.0;
      for (const glm::dmat4& xf : m->_instances) {
        const bool mirrored = glm::determinant(glm::dmat3(xf)) < 0.0;
        draws.push_back({m, material, 0.0, &xf, m->_leftHanded != (mirrored != protoMirrored)});
      }
    }
  }
  return draws;
}

bool GlRenderPass::UpdateDrawLists() {
  GlRenderParam& param = _delegate.Param();
  const std::uint64_t version = param.drawVersion.load();
  const std::uint64_t settings = _delegate.GetRenderSettingsVersion();
  bool rebuild = version != _builtVersion || settings != _builtSettings;
  std::vector<GlRenderParam::Moved> moved;
  if (!rebuild) {
    std::lock_guard lock(param.movedMutex);
    if (_movedApplied < param.movedBase) {
      rebuild = true;  // the log was trimmed past what this pass applied
    } else {
      moved.assign(param.moved.begin() + std::ptrdiff_t(_movedApplied - param.movedBase), param.moved.end());
      _movedApplied = param.movedBase + param.moved.size();
    }
  }
  if (!rebuild) {
    std::size_t updated = 0;
    for (const auto& [m, before] : moved) {
      _damage.push_back(before);
      _damage.push_back(TransformedBounds(m->_extent, m->_transform));
      // None for a blend draw or an unbatched one: those read their transform in place.
      const auto [first, last] = std::equal_range(_slots.begin(), _slots.end(), Slot{m, 0, 0});
      for (auto it = first; it != last; ++it) {
        UpdateBatchInstance(_batches[it->batch], it->instance, _cells);
        ++updated;
      }
    }
    _delegate.CountInstancesUpdated(updated);
    return false;
  }
  _builtVersion = version;
  _builtSettings = settings;
  {
    std::lock_guard lock(param.movedMutex);
    _movedApplied = param.movedBase + param.moved.size();
  }
  _draws = CollectDraws();
  _opaque.clear();
  _blended.clear();
  _transmissive.clear();
  _captureNeeded = false;
  for (const Draw& d : _draws) {
    const bool transmits = d.material->_compiled.usesTransmission;
    _captureNeeded = _captureNeeded || transmits;
    (d.material->_compiled.alphaMode == 2 ? _blended : transmits ? _transmissive : _opaque).push_back(d);
  }
  _batches.clear();
  _slots.clear();
  _cells.Clear();
  if (_delegate.BatchesDraws()) {
    _batches = BuildBatches(_opaque, _cells);
    _slots.reserve(_opaque.size());
    _opaque.clear();
    for (std::size_t b = 0; b < _batches.size(); ++b) {
      for (std::size_t i = 0; i < _batches[b].members.size(); ++i) _slots.push_back({_batches[b].members[i], std::uint32_t(b), std::uint32_t(i)});
    }
    std::stable_sort(_slots.begin(), _slots.end());
    _delegate.CountBatchesBuilt(_batches.size());
  }
  return true;
}

bool GlRenderPass::PrepareTextures(const RenderPassState& state, const std::vector<Draw>& draws, int width, int height) {
  const auto& types = PrimTypeTokens();
  const bool skip = _delegate.SkipsUnsampledTextureLevels();
  std::map<GlTexture*, int> finest;  // ordered by address only for the loop below; uploads are independent
  std::map<GlTexture*, std::uint8_t> channels;  // union of the channels the draws read
  const glm::dmat4 viewProjection = state.projectionMatrix * state.viewMatrix;
  for (const Draw& d : draws) {
    const auto& slots = d.material->_compiled.textures;
    if (slots.empty()) continue;
    // The bound depends on the coordinate set, the texture size and its placement scale;
    // textures of one draw usually share all three.
    struct Key {
      int set, w, h;
      double area, minScale;
      double lod;
    };
    std::vector<Key> computed;
    for (const auto& slot : slots) {
      auto* tex = dynamic_cast<GlTexture*>(_index.GetBprim(types.texture, slot.texture));
      if (!tex || !tex->IsAvailable()) continue;
      const int levels = MipLevelCount(tex->_width, tex->_height);
      int level = 0;
      const GlMesh& m = *d.mesh;
      const int set = slot.uvSet;
      // Already on the GPU from level 0: no view can need more, nothing to bound.
      const bool complete = !tex->_needsUpload && tex->_uploadedBase == 0;
      // Only plain mipmapped lookups of a triangle mesh's TEXCOORD_n are bounded; anything
      // else (computed coordinates, no mipmaps, points and lines) keeps every level.
      if (!complete && skip && slot.sampler.mip != SamplerState::Mip::None && set >= 0 && set < 4 && m._kind == PrimitiveKind::Triangles &&
          m._st[set].size() == m._points.size() && !m._points.empty()) {
        auto same = [&](const Key& k) {
          return k.set == set && k.w == tex->_width && k.h == tex->_height && k.area == slot.uvAreaScale && k.minScale == slot.uvMinScale;
        };
        auto it = std::find_if(computed.begin(), computed.end(), same);
        if (it == computed.end()) {
          const TextureFootprint fp{tex->_width, tex->_height, slot.uvAreaScale, slot.uvMinScale};
          const std::vector<std::uint32_t>& indices = m.Indices();
          const double lod = MinLevelOfDetail(m._points.data(), m._st[set].data(), m._points.size(), indices.data(),
                                              indices.size(), viewProjection * *d.transform, width, height, fp);
          computed.push_back({set, tex->_width, tex->_height, slot.uvAreaScale, slot.uvMinScale, lod});
          it = computed.end() - 1;
        }
        level = FinestSampledLevel(it->lod, levels);
      }
      auto [it, inserted] = finest.emplace(tex, level);
      if (!inserted) it->second = std::min(it->second, level);
      channels[tex] |= slot.channels;
    }
  }
  bool uploaded = false;
  for (const auto& [tex, level] : finest) {
    const std::uint8_t read = channels[tex];
    // A new view may need finer levels, an edited material more channels: upload again.
    if (tex->_needsUpload || tex->_uploadedBase < 0 || level < tex->_uploadedBase || (read & ~tex->_uploadedChannels)) {
      _delegate.UploadTexture(*tex, std::min(level, tex->_uploadedBase < 0 ? level : tex->_uploadedBase), read);
      uploaded = true;
    }
  }
  return uploaded;
}

std::vector<GlRenderPass::LightUniforms> GlRenderPass::CollectLights(const RenderPassState& state) const {
  const auto& types = PrimTypeTokens();
  const glm::dvec3 eye = state.cameraPosition;
  const glm::mat3 toWorking = _delegate.ToWorking();
  std::vector<LightUniforms> lights;
  for (const PrimPath& id : _index.GetSprimIds(types.light)) {
    auto* l = dynamic_cast<Light*>(_index.GetSprim(types.light, id));
    if (!l || int(lights.size()) >= kMaxLights) continue;
    LightUniforms u;
    u.type = l->type == Light::Type::Directional ? 0 : l->type == Light::Type::Point ? 1 : 2;
    u.color = toWorking * (l->color * l->intensity);
    u.position = glm::vec3(glm::dvec3(l->transform[3]) - eye);
    u.direction = glm::vec3(glm::normalize(-glm::dvec3(l->transform[2])));  // local -Z
    u.range = l->range;
    const float cosOuter = std::cos(l->outerConeAngle), cosInner = std::cos(l->innerConeAngle);
    const float scale = 1.0f / std::max(0.001f, cosInner - cosOuter);
    u.cone = {scale, -cosOuter * scale};
    lights.push_back(u);
  }
  const Value defaultLighting = _delegate.GetRenderSetting(RenderSettingsTokens().defaultLighting, true);
  // The default key light joins the default environment only: an environment image given
  // by the user is the whole lighting of a scene without lights (as in the Khronos renderer).
  const bool userEnvironment =
      !ValueGetOr(_delegate.GetRenderSetting(RenderSettingsTokens().environmentMap, std::string()), std::string()).empty();
  if (lights.empty() && ValueGetOr(defaultLighting, true) && !userEnvironment) {
    lights.push_back({0, toWorking * glm::vec3(2.5f), glm::vec3(0.0f), glm::normalize(glm::vec3(-0.4f, -0.8f, -0.45f)), 0.0f, {1, 0}});
  }
  return lights;
}

void GlRenderPass::DrawScene(const RenderPassState& state, Phase phase) {
  const auto& types = PrimTypeTokens();
  const bool colorPass = phase == Phase::Color;
  if (colorPass && _captureNeeded && !_reuseCapture) CaptureTransmissionScene(state);
  // Camera-relative matrices: world -> camera-relative world is a translation by -eye in
  // double precision (the cells' offsets, uploaded by Execute); the view keeps only its rotation.
  // Everything shaded is in the working space: light and environment colors move there.
  const glm::mat3 toWorking = _delegate.ToWorking();
  glm::dmat4 viewRotation = state.viewMatrix;
  viewRotation[3] = glm::dvec4(0, 0, 0, 1);
  const glm::mat4 viewRotProj = ToFloat(state.projectionMatrix * viewRotation);

  const std::vector<LightUniforms>& lights = _lights;

  // Blend draws sorted back to front (most negative view z first); ties keep path order.
  const glm::dmat4 viewProjection = state.projectionMatrix * state.viewMatrix;
  const bool cull = _delegate.CullsToFrustum();
  const bool reference = _delegate.ReferenceSamples() > 0;
  for (Draw& d : _blended) {
    const glm::dvec3 center = d.mesh->_extent.IsEmpty() ? glm::dvec3(0.0) : (d.mesh->_extent.min + d.mesh->_extent.max) * 0.5;
    d.depth = (state.viewMatrix * *d.transform * glm::dvec4(center, 1.0)).z;
  }
  std::vector<const Draw*> blended;
  blended.reserve(_blended.size());
  for (const Draw& d : _blended) blended.push_back(&d);
  std::stable_sort(blended.begin(), blended.end(), [](const Draw* a, const Draw* b) { return a->depth < b->depth; });

  const GlProgram* lastProgram = nullptr;
  const GlMaterial* lastMaterial = nullptr;
  // The depth pre-pass draws through its vertex-only program (DepthProgram), counted apart.
  bool depthOnly = false;
  auto bindDepthProgram = [&](GlProgram* program) {
    glUseProgram(program->program.Get());
    if (program == lastProgram) return;
    lastProgram = program;
    lastMaterial = nullptr;
    glUniformMatrix4fv(program->Location("u_viewRotationProjection"), 1, GL_FALSE, glm::value_ptr(viewRotProj));
    glUniform1i(program->Location("u_cellOffsets"), _delegate.CellUnit());
  };
  // The program a draw of `material` uses in this pass (null: it skips the pass).
  auto programFor = [&](const GlMaterial& material, const GlMesh& mesh) -> GlProgram* {
    if (!depthOnly) return _delegate.ProgramFor(material, mesh);
    (void)mesh;
    return material._compiled.alphaMode == 0 ? _delegate.DepthProgram() : nullptr;
  };
  // Program, lights, environment, material uniforms and textures: once per run of draws
  // with the same program and material.
  auto bindMaterial = [&](GlProgram* program, const GlMaterial& material) {
    glUseProgram(program->program.Get());
    if (program == lastProgram && &material == lastMaterial) return;
    lastProgram = program;
    lastMaterial = &material;
    glUniformMatrix4fv(program->Location("u_viewRotationProjection"), 1, GL_FALSE, glm::value_ptr(viewRotProj));
    glUniform1i(program->Location("u_cellOffsets"), _delegate.CellUnit());
    glUniform1i(program->Location("u_lightCount"), int(lights.size()));
    for (std::size_t i = 0; i < lights.size(); ++i) {
      const std::string idx = "[" + std::to_string(i) + "]";
      glUniform1i(program->Location("u_lightType" + idx), lights[i].type);
      glUniform3fv(program->Location("u_lightColor" + idx), 1, glm::value_ptr(lights[i].color));
      glUniform3fv(program->Location("u_lightPosition" + idx), 1, glm::value_ptr(lights[i].position));
      glUniform3fv(program->Location("u_lightDirection" + idx), 1, glm::value_ptr(lights[i].direction));
      glUniform1f(program->Location("u_lightRange" + idx), lights[i].range);
      glUniform2fv(program->Location("u_lightCone" + idx), 1, glm::value_ptr(lights[i].cone));
    }
    _delegate.SetEnvironmentUniforms(*program);
    if (material._compiled.usesSheen) {
      _delegate.BindSheenTable();
      glUniform1i(program->Location("u_sheenAlbedo"), _delegate.SheenUnit());
    }
    if (material._compiled.usesTransmission) {
      glActiveTexture(GL_TEXTURE0 + GLenum(_delegate.TransmissionUnit()));
      glBindTexture(GL_TEXTURE_2D, _captureColor.Get());
      glBindSampler(GLuint(_delegate.TransmissionUnit()), 0);
      glUniform1i(program->Location("u_transmissionScene"), _delegate.TransmissionUnit());
    }
    glUniform1i(program->Location("u_refSamples"), _refSamplesPerFrame);
    glUniform1i(program->Location("u_refFrame"), _refFrame);
    glUniform1i(program->Location("u_sampleShare"), _frameShare);
    glUniform1i(program->Location("u_sampleShares"), _frameShares);
    for (const auto& u : material._compiled.uniforms) SetUniform(*program, u, toWorking);
    glUniformMatrix3fv(program->Location("u_toWorking"), 1, GL_FALSE, glm::value_ptr(toWorking));
    const auto& slots = material._compiled.textures;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      auto* tex = dynamic_cast<GlTexture*>(_index.GetBprim(types.texture, slots[i].texture));
      glActiveTexture(GL_TEXTURE0 + GLenum(i));
      glBindTexture(GL_TEXTURE_2D, tex ? tex->_texture.Get() : 0);
      glBindSampler(GLuint(i), _delegate.SamplerFor(slots[i].sampler));
      glUniform1i(program->Location(slots[i].glslName), GLint(i));
      _delegate.CountTextureBind();
    }
  };
  auto bind = [&](GlProgram* program, const GlMaterial& material) {
    if (depthOnly) bindDepthProgram(program);
    else bindMaterial(program, material);
  };
  // Culling: back faces unless double-sided; mirrored transforms flip the front face.
  // Points and lines are 1 pixel wide and never culled. Returns the draw mode.
  auto bindGeometry = [&](const GlMesh& mesh, bool leftHanded) {
    const bool triangles = mesh._kind == PrimitiveKind::Triangles;
    if (mesh._doubleSided || !triangles) glDisable(GL_CULL_FACE);
    else glEnable(GL_CULL_FACE);
    glFrontFace(leftHanded ? GL_CW : GL_CCW);
    glBindVertexArray(mesh._geometry->vao.Get());
    if (!triangles) {
      glLineWidth(1.0f);
      glPointSize(1.0f);
    }
    return triangles ? GLenum(GL_TRIANGLES) : mesh._kind == PrimitiveKind::Lines ? GLenum(GL_LINES) : GLenum(GL_POINTS);
  };
  constexpr GLuint kModel = 8, kNormal = 12, kIds = 15;
  // Outside the view (counted as culled), or outside the rectangle an incremental redraw
  // draws (not counted: it is drawn, in the frames that hold its pixels).
  auto skip = [&](const Range3d& bound, std::size_t instances) {
    if (cull && OutsideFrustum(bound, viewProjection)) {
      if (!depthOnly) _delegate.CountCulled(instances);
      return true;
    }
    return _redrawFrustum && OutsideFrustum(bound, *_redrawFrustum);
  };
  auto drawOne = [&](const Draw& d) {
    if ((cull || _redrawFrustum) && skip(TransformedBounds(d.mesh->_extent, *d.transform), 1)) return;
    GlProgram* program = programFor(*d.material, *d.mesh);
    if (!program || !program->program) return;
    bind(program, *d.material);
    if (reference && !depthOnly && d.material->_compiled.usesTransmission) BindVolumeTrace(d, *program, state.cameraPosition);
    const GLenum mode = bindGeometry(*d.mesh, d.leftHanded);
    // The instance record as constant attributes (the same values a batch's buffer holds).
    const InstanceRecord r = MakeInstanceRecord(*d.transform, _cells.Origin(d.cell), d.mesh->_primId, d.cell);
    for (GLuint l = kModel; l <= kIds; ++l) glDisableVertexAttribArray(l);
    for (GLuint c = 0; c < 4; ++c) glVertexAttrib4fv(kModel + c, r.model + 4 * c);
    for (GLuint c = 0; c < 3; ++c) glVertexAttrib3fv(kNormal + c, r.normal + 3 * c);
    glVertexAttribI2i(kIds, r.primId, r.cell);
    glDrawElements(mode, d.mesh->_geometry->indexCount, GL_UNSIGNED_INT, nullptr);
    if (depthOnly) _delegate.CountDepthPrepassDraw();
    else _delegate.CountDraw();
  };
  // The batch's records from instance `first` on, as per-instance attributes.
  auto pointRecords = [&](const DrawBatch& b, std::size_t first) {
    glBindBuffer(GL_ARRAY_BUFFER, b.records.Get());
    const GLsizei stride = sizeof(InstanceRecord);
    const std::size_t base = first * sizeof(InstanceRecord);
    auto at = [&](std::size_t offset) { return reinterpret_cast<const void*>(base + offset); };
    for (GLuint c = 0; c < 4; ++c) {
      glEnableVertexAttribArray(kModel + c);
      glVertexAttribPointer(kModel + c, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(InstanceRecord, model) + 16 * c));
      glVertexAttribDivisor(kModel + c, 1);
    }
    for (GLuint c = 0; c < 3; ++c) {
      glEnableVertexAttribArray(kNormal + c);
      glVertexAttribPointer(kNormal + c, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(InstanceRecord, normal) + 12 * c));
      glVertexAttribDivisor(kNormal + c, 1);
    }
    glEnableVertexAttribArray(kIds);
    glVertexAttribIPointer(kIds, 2, GL_INT, stride, at(offsetof(InstanceRecord, primId)));
    glVertexAttribDivisor(kIds, 1);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
  };
  // A batch: one draw for each run of consecutive cell ranges in view (one draw when all are).
  auto drawBatch = [&](const DrawBatch& b) {
    if (skip(b.bound, b.members.size())) return;
    GlProgram* program = programFor(*b.material, *b.mesh);
    if (!program || !program->program) return;
    bool bound = false;
    GLenum mode = GL_TRIANGLES;
    auto draw = [&](std::size_t first, std::size_t count) {
      if (count == 0) return;
      if (!bound) {
        bind(program, *b.material);
        mode = bindGeometry(*b.mesh, b.leftHanded);
        bound = true;
      }
      pointRecords(b, first);
      glDrawElementsInstanced(mode, b.geometry->indexCount, GL_UNSIGNED_INT, nullptr, GLsizei(count));
      if (depthOnly) _delegate.CountDepthPrepassDraw();
      else _delegate.CountDraw(count);
    };
    const bool whole = b.ranges.size() == 1 || !(cull || _redrawFrustum);
    if (whole) {
      draw(0, b.members.size());
      return;
    }
    std::size_t runFirst = 0, runCount = 0;
    for (const CellRange& r : b.ranges) {
      if (skip(r.bound, r.count)) {
        draw(runFirst, runCount);
        runFirst = r.first + r.count, runCount = 0;
        continue;
      }
      if (runCount == 0) runFirst = r.first;
      runCount += r.count;
    }
    draw(runFirst, runCount);
  };

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  // The depth pre-pass: the OPAQUE prims' depth first, through a position-only program, so that
  // the shaded draws run their fragment stage only where they are in front (GL_LEQUAL: the
  // same invariant positions give the same depths). On a software rasterizer the fragment
  // stage is most of a frame. MASK prims' coverage needs their alpha: they skip it. The
  // background follows it, where no opaque prim is.
  const bool depthFirst = colorPass && DrawsDepthFirst();
  if (depthFirst) {
    depthOnly = true;
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    for (const DrawBatch& b : _batches) drawBatch(b);
    for (const Draw& d : _opaque) drawOne(d);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    depthOnly = false;
    lastProgram = nullptr;
    if (_pendingBackground) {
      GLint buffers[3] = {GL_NONE, GL_NONE, GL_NONE};
      for (int i = 0; i < 3; ++i) glGetIntegerv(GL_DRAW_BUFFER0 + GLenum(i), &buffers[i]);
      DrawBackground(_pendingBackground->invViewRotProj, _pendingBackground->clear, true);
      const GLenum restore[3] = {GLenum(buffers[0]), GLenum(buffers[1]), GLenum(buffers[2])};
      glDrawBuffers(3, restore);
      glEnable(GL_DEPTH_TEST);
      glDepthMask(GL_TRUE);
    }
    glDepthFunc(GL_LEQUAL);
  }
  // (A transmission capture, drawn from within the color pass above, leaves it for the color pass.)
  if (colorPass) _pendingBackground.reset();
  for (const DrawBatch& b : _batches) drawBatch(b);
  for (const Draw& d : _opaque) drawOne(d);
  glDepthFunc(GL_LESS);
  if (phase == Phase::Capture) {
    glBindVertexArray(0);
    return;
  }
  for (const Draw& d : _transmissive) drawOne(d);
  if (colorPass && !blended.empty()) {
    glDepthMask(GL_FALSE);
    glEnablei(GL_BLEND, 0);
    glBlendFunci(0, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied "over"
    glColorMaski(1, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glColorMaski(2, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    for (const Draw* d : blended) drawOne(*d);
    glColorMaski(1, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glColorMaski(2, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDisablei(GL_BLEND, 0);
    glDepthMask(GL_TRUE);
  }
  glBindVertexArray(0);
}

bool GlRenderPass::DrawsDepthFirst() const {
  // Each draw of the pre-pass costs what a draw's state and vertices cost (about 10 us on
  // llvmpipe, per sample frame), so a frame of more than this many opaque draws goes without
  // (a scene of 10^4 materials: 0.3-0.5 s more with it; docs/rendering.md#many-prims).
  constexpr std::size_t kDepthPrepassMaxDraws = 64;
  return _delegate.DrawsDepthFirst() && _batches.size() + _opaque.size() <= kDepthPrepassMaxDraws;
}

void GlRenderPass::Background(const glm::mat4& invViewRotProj, const glm::vec4& clear) {
  if (DrawsDepthFirst()) _pendingBackground = PendingBackground{invViewRotProj, clear};
  else DrawBackground(invViewRotProj, clear);
}

void GlRenderPass::DrawBackground(const glm::mat4& invViewRotProj, const glm::vec4& clear, bool behindDepth) {
  GlProgram& bg = _delegate.BackgroundProgram();
  if (!bg.program) return;
  // Color attachment 0 only, no depth writes: the environment seen through each pixel (at
  // the far plane: behind any depth the pre-pass wrote).
  const GLenum colorOnly[1] = {GL_COLOR_ATTACHMENT0};
  glDrawBuffers(1, colorOnly);
  if (behindDepth) {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
  } else {
    glDisable(GL_DEPTH_TEST);
  }
  glDepthMask(GL_FALSE);
  glDisable(GL_CULL_FACE);
  glUseProgram(bg.program.Get());
  glUniformMatrix4fv(bg.Location("u_inverseViewRotationProjection"), 1, GL_FALSE, glm::value_ptr(invViewRotProj));
  _delegate.SetEnvironmentUniforms(bg);
  glUniform4fv(bg.Location("u_clearColor"), 1, glm::value_ptr(clear));
  DrawFullScreenTriangle();
  glDepthMask(GL_TRUE);
}

void GlRenderPass::DrawIds(const RenderPassState& state) {
  glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
  const GLenum idOnly[3] = {GL_NONE, GL_NONE, GL_COLOR_ATTACHMENT2};
  glDrawBuffers(3, idOnly);
  const GLint noPrim[4] = {-1, -1, -1, -1};
  const float one = 1.0f;
  glClearBufferiv(GL_COLOR, 2, noPrim);
  glClearBufferfv(GL_DEPTH, 0, &one);
  DrawScene(state, Phase::Ids);
}

void GlRenderPass::DrawFullScreenTriangle() {
  if (!_emptyVao) {
    GLuint vao = 0;
    glGenVertexArrays(1, &vao);
    _emptyVao.Reset(vao);
  }
  glBindVertexArray(_emptyVao.Get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
}

void GlRenderPass::Execute(const RenderPassState& state, const AovBindingVector& aovs) {
  _pendingBackground.reset();
  int width = state.viewport.z, height = state.viewport.w;
  for (const AovBinding& b : aovs) {
    if (b.renderBuffer && (width <= 0 || height <= 0)) {
      width = b.renderBuffer->GetWidth();
      height = b.renderBuffer->GetHeight();
    }
  }
  if (width <= 0 || height <= 0) return;
  const int requested = std::clamp(ValueGetOr(_delegate.GetRenderSetting(RenderSettingsTokens().msaaSamples, 1), 1), 1, 16);
  // Shaded per sample (the default), the samples are frames (RenderSampleFrames): as many as
  // asked for. Shaded per pixel, they are the driver's multisampled targets, up to its limit
  // (llvmpipe: 4; more would leave the framebuffer incomplete).
  const bool perSample = ValueGetOr(_delegate.GetRenderSetting(RenderSettingsTokens().sampleShading, true), true);
  const bool frames = requested > 1 && perSample && _delegate.ReferenceSamples() == 0;
  GLint maxSamples = 1;
  if (!frames) glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  const int samples = frames ? requested : std::min(requested, std::max(1, int(maxSamples)));
  if (samples < requested) {
    _delegate.ReportError("MSAA " + std::to_string(requested) + " is more than this GL driver supports; using " + std::to_string(samples));
  }
  const bool created = EnsureTargets(width, height, frames ? 1 : samples, aovs);
  if (frames) _delegate.SetSamplePositions(SampleFramePositions(samples));
  // Collected once per Execute: the MSAA id pass and the reference frames (their jitter
  // moves only the projection) draw the same list.
  const bool rebuilt = UpdateDrawLists();
  const bool uploaded = PrepareTextures(state, _draws, width, height);
  const glm::vec4 clear = ValueGetOr(_delegate.GetRenderSetting(RenderSettingsTokens().clearColor, glm::vec4(0.0f)), glm::vec4(0.0f));
  glm::dmat4 viewRotation = state.viewMatrix;
  viewRotation[3] = glm::dvec4(0, 0, 0, 1);
  const glm::mat4 invViewRotProj = ToFloat(glm::inverse(state.projectionMatrix * viewRotation));
  // The environment (cached across frames until a setting changes), bound to its units.
  if (auto ok = _delegate.PrepareEnvironment(); !ok) _delegate.ReportError(ok.error().ToString());
  _delegate.Environment().Bind(_delegate.EnvironmentUnit());
  _lights = CollectLights(state);
  // Single draws read their transform in place: their cells are found each frame, then
  // every cell's camera-relative offset is uploaded for this camera.
  for (std::vector<Draw>* list : {&_opaque, &_blended, &_transmissive}) {
    for (Draw& d : *list) d.cell = _cells.IndexOf(CellOrigin(*d.transform));
  }
  if (!_cells.Upload(state.cameraPosition, _delegate.CellUnit(), _delegate.MaxTextureSize())) {
    _delegate.ReportError("the scene places instances in " + std::to_string(_cells.Size()) +
                          " cells, more than this GL driver's texture holds");
  }

  // Incremental redraw: the same frame but for moved prims draws only their rectangle.
  FrameKey key{state.viewMatrix, state.projectionMatrix, state.cameraPosition, width, height, samples, _builtVersion,
               _delegate.GetRenderSettingsVersion(), &_delegate.Environment(), {}};
  for (const LightUniforms& l : _lights) {
    key.lights.insert(key.lights.end(), {float(l.type), l.color.x, l.color.y, l.color.z, l.position.x, l.position.y, l.position.z,
                                         l.direction.x, l.direction.y, l.direction.z, l.range, l.cone.x, l.cone.y});
  }
  // Every target still holds this pass's last frame (no other pass drew into it since).
  bool ours = true;
  for (const GlRenderBuffer* rb : {_color, _normal, _primId, _depth, _displayColor}) ours = ours && (!rb || rb->_drawnStamp == _lastStamp);
  std::optional<PixelRect> rect;
  // A transmissive draw reads the opaque scene anywhere on screen: every frame is whole.
  if (_haveLast && ours && !created && !rebuilt && !uploaded && key == _lastKey && _delegate.ReferenceSamples() == 0 &&
      _delegate.RedrawsIncrementally() && !_captureNeeded) {
    rect = DamageRect(_damage, state.projectionMatrix * state.viewMatrix, width, height);
    // Past half the frame a rectangle saves little.
    if (rect && 2 * std::int64_t(rect->z - rect->x) * (rect->w - rect->y) > std::int64_t(width) * height) rect.reset();
  }
  _damage.clear();
  _lastKey = std::move(key);
  _haveLast = true;
  _lastStamp = _delegate.NextFrameStamp();
  for (GlRenderBuffer* rb : {_color, _normal, _primId, _depth, _displayColor}) {
    if (rb) rb->_drawnStamp = _lastStamp;
  }
  if (rect && (rect->z <= rect->x || rect->w <= rect->y)) {
    _delegate.CountRedraw(0, true);  // nothing that moved is in view: every pixel stands
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return;
  }
  _delegate.CountRedraw(rect ? std::size_t(rect->z - rect->x) * std::size_t(rect->w - rect->y) : std::size_t(width) * height, bool(rect));
  if (rect) {
    glEnable(GL_SCISSOR_TEST);
    glScissor(rect->x, rect->y, rect->z - rect->x, rect->w - rect->y);
    _redrawFrustum = SubFrustum(state.projectionMatrix * state.viewMatrix, *rect, width, height);
  }

  auto clearAndBackground = [&](bool withBackground) {
    const GLenum bufs[3] = {GLenum(_color ? GL_COLOR_ATTACHMENT0 : GL_NONE), GLenum(_normal ? GL_COLOR_ATTACHMENT1 : GL_NONE),
                            GLenum(_primId ? GL_COLOR_ATTACHMENT2 : GL_NONE)};
    glDrawBuffers(3, bufs);
    glViewport(0, 0, width, height);
    const float zero[4] = {0, 0, 0, 0};
    const GLint noPrim[4] = {-1, -1, -1, -1};
    if (_color) glClearBufferfv(GL_COLOR, 0, zero);
    if (_normal) glClearBufferfv(GL_COLOR, 1, zero);
    if (_primId) glClearBufferiv(GL_COLOR, 2, noPrim);
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
    if (withBackground && _color) {
      Background(invViewRotProj, clear);
      glDrawBuffers(3, bufs);
    }
  };

  if (frames) {
    RenderSampleFrames(state, samples, [&] { clearAndBackground(true); });
  } else if (samples > 1 && _msFbo && _delegate.ReferenceSamples() == 0) {
    // MSAA shaded per pixel: color and normal at N samples, then resolved; primId is drawn
    // single-sampled in a second pass (integer ids cannot be averaged).
    glBindFramebuffer(GL_FRAMEBUFFER, _msFbo.Get());
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GLenum(_msNormal ? GL_COLOR_ATTACHMENT1 : GL_NONE)};
    glDrawBuffers(2, bufs);
    glViewport(0, 0, width, height);
    const float zero[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    glClearBufferfv(GL_COLOR, 0, zero);
    if (_msNormal) glClearBufferfv(GL_COLOR, 1, zero);
    glClearBufferfv(GL_DEPTH, 0, &one);
    // Background into the multisampled color, as in the single-sample path.
    Background(invViewRotProj, clear);
    glDrawBuffers(2, bufs);
    DrawScene(state, Phase::Color);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, _msFbo.Get());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, _fbo.Get());
    for (int i = 0; i < 2; ++i) {
      GlRenderBuffer* target = i == 0 ? _color : _normal;
      if (!target) continue;
      glReadBuffer(GL_COLOR_ATTACHMENT0 + i);
      const GLenum dst[3] = {GLenum(i == 0 ? GL_COLOR_ATTACHMENT0 : GL_NONE), GLenum(i == 1 ? GL_COLOR_ATTACHMENT1 : GL_NONE), GL_NONE};
      glDrawBuffers(3, dst);
      glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    if (_primId) DrawIds(state);
  } else if (const int total = _delegate.ReferenceSamples(); total > 0 && _color) {
    RenderReference(state, total, [&] { clearAndBackground(true); });
  } else {
    glBindFramebuffer(GL_FRAMEBUFFER, _fbo.Get());
    clearAndBackground(true);
    DrawScene(state, Phase::Color);
  }
  // Display-referred color: the OCIO display/view transform on the GPU, from the
  // scene-linear color AOV (working space) into the displayColor AOV.
  if (_displayColor && _color) {
    if (!_displayFbo) {
      GLuint f = 0;
      glGenFramebuffers(1, &f);
      _displayFbo.Reset(f);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, _displayFbo.Get());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, _displayColor->_texture.Get(), 0);
    const GLenum buf = GL_COLOR_ATTACHMENT0;
    glDrawBuffers(1, &buf);
    if (auto ok = _delegate.RunDisplayTransform(_color->_texture.Get(), width, height); !ok) _delegate.ReportError(ok.error().ToString());
  }
  glDisable(GL_SCISSOR_TEST);
  _redrawFrustum.reset();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glFinish();
}

std::unique_ptr<RenderPass> GlRenderDelegate::CreateRenderPass(RenderIndex& index) {
  return std::make_unique<GlRenderPass>(index, *this);
}

}  // namespace hdgltf::gl

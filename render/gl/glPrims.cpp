// The GL delegate's prims (textures, materials, meshes) and render buffers: Sync reads the
// scene delegate on worker threads; GL work happens in the delegate's CommitResources.
#include "glRenderDelegate.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "glBatches.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::gl {

// --- Prims: CPU side (Sync runs on worker threads; no GL calls here) ---------------------

void GlTexture::Sync(SceneDelegate* delegate, RenderParam*, DirtyBits* dirtyBits) {
  if (delegate && (*dirtyBits & BprimDirtyBits::DirtyTexture)) {
    const Value v = delegate->Get(GetId(), TextureTokens().image);  // decodes on first use
    auto* img = ValueGet<std::shared_ptr<const ImageData>>(v);
    _source = img ? *img : nullptr;
    _needsUpload = _source != nullptr;
    _available = _source != nullptr;
    _uploadedBase = -1;
    _uploadedChannels = 0;
    _width = _source ? _source->width : 0;
    _height = _source ? _source->height : 0;
    BuildChain();
  }
  *dirtyBits = 0;
}

void GlTexture::BuildChain() {
  _chain.reset();
  _image = _source;
  // 8-bit sRGB and raw images get their mip chain here, in parallel with the other bprims'
  // syncs (other color spaces need the delegate's OCIO conversion first: EnsureMipChain).
  const auto& cs = ColorSpaceTokens();
  if (!_image || _image->format != ImageData::Format::UInt8 ||
      !(_image->colorSpace.IsEmpty() || _image->colorSpace == cs.raw || _image->colorSpace == cs.srgb_texture)) {
    return;
  }
  const bool srgb = _image->colorSpace == cs.srgb_texture;
  const std::size_t pixels = std::size_t(_image->width) * _image->height;
  if (_image->channels == 4) {
    _chain = BuildMipChain(_image, _image->pixels.data(), _image->width, _image->height, MipChain::Format::UInt8, 4, srgb);
  } else {
    // Gray, gray + alpha and RGB expand to RGBA: hardware sRGB decode applies to gray too,
    // and the upload is a copy (llvmpipe converts GL_RGB to its RGBA storage texel by texel,
    // about 40 ms for a 2048^2 chain, on the render thread; here it runs with the other syncs).
    // In bands on TBB's workers (the syncs of the other textures share them).
    const int c = _image->channels;
    auto rgba = std::make_shared<std::vector<std::uint8_t>>(pixels * 4);
    const std::uint8_t* in = _image->pixels.data();
    std::uint8_t* out = rgba->data();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pixels, std::size_t(1) << 18), [&](const tbb::blocked_range<std::size_t>& r) {
      const std::uint8_t* src = in + r.begin() * std::size_t(c);
      std::uint8_t* d = out + r.begin() * 4;
      for (std::size_t p = r.begin(); p < r.end(); ++p, src += c, d += 4) {
        d[0] = src[0];
        d[1] = c >= 3 ? src[1] : src[0];
        d[2] = c >= 3 ? src[2] : src[0];
        d[3] = c == 2 ? src[1] : 255;
      }
    });
    const std::uint8_t* base = rgba->data();
    _chain = BuildMipChain(std::move(rgba), base, _image->width, _image->height, MipChain::Format::UInt8, 4, srgb);
  }
  _image.reset();  // the chain holds level 0
}

void GlMaterial::SetNetwork(const MaterialNetwork& net, const GlRenderParam& param) {
  auto available = [&param](const PrimPath& tex) {
    auto it = param.textures.find(tex);
    return it != param.textures.end() && it->second->IsAvailable();
  };
  _compiled = CompileNetwork(net, *param.registry, available);
  _errors = _compiled.errors;
}

void GlMaterial::Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) {
  // Params and resource both recompile the CPU description; only a changed structure
  // (signature) makes a new GL program, so a value edit re-uploads uniforms only.
  if (delegate && (*dirtyBits & (MaterialDirtyBits::DirtyParams | MaterialDirtyBits::DirtyResource))) {
    SetNetwork(delegate->GetMaterialResource(GetId()), *static_cast<GlRenderParam*>(param));
    static_cast<GlRenderParam*>(param)->MarkDrawChanged();  // alpha mode and validity select the draw lists
  }
  *dirtyBits = 0;
}

// GL objects die with their prim: on the delegate's context, whichever is current now.
void GlMesh::Finalize(RenderParam* param) {
  if (auto* p = static_cast<GlRenderParam*>(param); p && p->makeCurrent) p->makeCurrent();
}
void GlTexture::Finalize(RenderParam* param) {
  if (auto* p = static_cast<GlRenderParam*>(param); p && p->makeCurrent) p->makeCurrent();
}

DirtyBits GlMesh::GetInitialDirtyBitsMask() const {
  using B = RprimDirtyBits;
  return B::InitRepr | B::DirtyPoints | B::DirtyTopology | B::DirtyNormals | B::DirtyPrimvar | B::DirtyTransform |
         B::DirtyVisibility | B::DirtyMaterialId | B::DirtyDoubleSided | B::DirtyExtent | B::DirtyPrimID | B::DirtyCullStyle |
         B::DirtyDisplayStyle | B::DirtySubdivTags | B::DirtyInstancer | B::DirtyInstanceIndex;
}

void GlMesh::Sync(SceneDelegate* delegate, RenderParam* renderParam, DirtyBits* dirtyBits) {
  using B = RprimDirtyBits;
  const PrimPath& id = GetId();
  const auto& pv = PrimvarTokens();
  const DirtyBits bits = *dirtyBits;
  if ((bits & B::DirtyTopology) && _kind == PrimitiveKind::Lines) {
    EnsureControl().curves = delegate->GetBasisCurvesTopology(id);
    _geometryDirty = true;
  }
  if ((bits & (B::DirtyTopology | B::DirtySubdivTags)) && _kind == PrimitiveKind::Triangles) {
    Control& control = EnsureControl();
    control.topology = delegate->GetMeshTopology(id);
    control.topology.subdivTags = delegate->GetSubdivTags(id);
    _leftHanded = control.topology.orientation == Orientation::LeftHanded;
    _geometryDirty = true;
  }
  if (bits & B::DirtyDisplayStyle) {
    const DisplayStyle style = delegate->GetDisplayStyle(id);
    // The refineLevel render setting (>= 0) overrides the scene's level for meshes that
    // have a subdivision scheme, like Hydra's display-style refine level.
    auto* gp = static_cast<GlRenderParam*>(renderParam);
    const int setting = gp && gp->delegate ? ValueGetOr(gp->delegate->GetRenderSetting(RenderSettingsTokens().refineLevel, -1), -1) : -1;
    const int level = std::clamp(setting >= 0 ? setting : style.refineLevel, 0, 8);
    if (level != _refineLevel || style.adaptiveRefinement != _adaptive) _geometryDirty = true;
    _refineLevel = level;
    _adaptive = style.adaptiveRefinement;
  }
  if (bits & B::DirtyPoints) {
    _points = ValueGetOr(delegate->Get(id, pv.points), ValueArray<glm::vec3>());
    _geometryDirty = true;
  }
  if (bits & B::DirtyNormals) {
    _normals = ValueGetOr(delegate->Get(id, pv.normals), ValueArray<glm::vec3>());
    _tangents = ValueGetOr(delegate->Get(id, pv.tangents), ValueArray<glm::vec4>());
    _geometryDirty = true;
  }
  if (bits & B::DirtyPrimvar) {
    const Token sets[4] = {pv.st0, pv.st1, pv.st2, pv.st3};
    for (int s = 0; s < 4; ++s) _st[s] = ValueGetOr(delegate->Get(id, sets[s]), ValueArray<glm::vec2>());
    _color0 = ValueGetOr(delegate->Get(id, pv.color0), ValueArray<glm::vec4>());
    _geometryDirty = true;
  }
  const Range3d before = TransformedBounds(_extent, _transform);  // where it was drawn
  if (bits & B::DirtyTransform) _transform = delegate->GetTransform(id);
  if (bits & (B::DirtyTransform | B::DirtyInstancer | B::DirtyInstanceIndex)) _instances = ComputeInstanceTransforms(*delegate, id);
  if (bits & B::DirtyExtent) _extent = delegate->GetExtent(id);
  if (bits & B::DirtyVisibility) _visible = delegate->GetVisible(id);
  if (bits & (B::DirtyDoubleSided | B::DirtyCullStyle)) _doubleSided = delegate->GetDoubleSided(id);
  if (bits & B::DirtyMaterialId) _materialId = delegate->GetMaterialId(id);
  if (bits & B::DirtyPrimID) _primId = delegate->GetPrimId(id);
  if (_geometryDirty && _kind == PrimitiveKind::Lines) {
    _indices = EnsureControl().curves.LineSegments(_points.size());
  } else if (_geometryDirty && _kind == PrimitiveKind::Points) {
    _indices.resize(_points.size());
    for (std::size_t i = 0; i < _indices.size(); ++i) _indices[i] = std::uint32_t(i);
  } else if (_geometryDirty) {
    if (!_control) {  // dropped after the last triangulation (no subdivision)
      Control& control = EnsureControl();
      control.topology = delegate->GetMeshTopology(id);
      control.topology.subdivTags = delegate->GetSubdivTags(id);
    }
    Control& control = *_control;
    _indices = control.topology.Triangulate();
    control.refineWarning.clear();
    // Refine on this worker thread (CPU, OpenSubdiv) only when the mesh asks for it; the
    // refiner and stencils are shared through the cache, so moving points reuses them.
    auto* param = static_cast<GlRenderParam*>(renderParam);
    if (control.topology.scheme != SubdivisionScheme::None && _refineLevel > 0 && param && param->subdivision) {
      osd::SubdivInput in;
      in.topology = control.topology;
      in.level = _refineLevel;
      in.points = _points;
      for (const auto& st : _st) {
        if (st.size() == _points.size()) in.st.push_back(st);
      }
      in.color0 = _color0;
      auto refined = _adaptive ? osd::RefineAdaptive(in, *param->subdivision) : osd::Refine(in, *param->subdivision);
      if (refined) {
        _points = ValueArray<glm::vec3>(std::move(refined->points));
        _normals = ValueArray<glm::vec3>(std::move(refined->normals));
        std::size_t k = 0;
        for (auto& st : _st) {
          if (st.size() == in.points.size() && k < refined->st.size()) st = ValueArray<glm::vec2>(std::move(refined->st[k++]));
          else st = ValueArray<glm::vec2>();
        }
        _color0 = refined->color0.empty() ? ValueArray<glm::vec4>() : ValueArray<glm::vec4>(std::move(refined->color0));
        _indices = std::move(refined->triangles);
      } else {
        control.refineWarning = id.GetString() + ": " + refined.error().message + "; drawn unrefined";
      }
    }
  }
  // Drop primitives whose indices point past the points (a delegate bug must not make the
  // GPU read out of bounds).
  // Cached draw lists: a plain prim's transform rewrites its instance records only;
  // anything else (or an instanced prim's transforms, whose count may change) rebuilds them.
  if (auto* gp = static_cast<GlRenderParam*>(renderParam)) {
    const bool instanced = !_instances.empty() || (bits & (B::DirtyInstancer | B::DirtyInstanceIndex));
    if ((bits & ~DirtyBits(B::DirtyTransform)) || _geometryDirty || instanced) gp->MarkDrawChanged();
    else if (bits & B::DirtyTransform) gp->MarkMoved(this, before);
  }
  if (_geometryDirty) {
    const std::size_t n = _points.size();
    const std::size_t per = _kind == PrimitiveKind::Triangles ? 3 : _kind == PrimitiveKind::Lines ? 2 : 1;
    std::vector<std::uint32_t> safe;
    safe.reserve(_indices.size());
    for (std::size_t t = 0; t + per <= _indices.size(); t += per) {
      bool ok = true;
      for (std::size_t k = 0; k < per; ++k) ok = ok && _indices[t + k] < n;
      if (ok) safe.insert(safe.end(), _indices.begin() + std::ptrdiff_t(t), _indices.begin() + std::ptrdiff_t(t + per));
    }
    _indices.swap(safe);
    _indicesInGeometry = false;
    // Meshes drawn without subdivision need their control topology only to triangulate.
    if (_kind == PrimitiveKind::Triangles && _control && _control->topology.scheme == SubdivisionScheme::None) _control.reset();
  }
  *dirtyBits = 0;
}

bool GlRenderBuffer::Allocate(int width, int height, AovFormat format, bool multiSampled) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) return false;
  // The same description keeps the texture and its pixels (an incremental redraw adds to them).
  if (_texture && width == _width && height == _height && format == _format && multiSampled == _multiSampled) return true;
  _width = width;
  _height = height;
  _format = format;
  _multiSampled = multiSampled;
  _texture.Reset();  // (re)created by the render pass on the GL thread
  return true;
}

const void* GlRenderBuffer::Map() {
  if (!_texture) return nullptr;
  _cpu.resize(std::size_t(_width) * _height * AovFormatBytesPerPixel(_format));
  glBindTexture(GL_TEXTURE_2D, _texture.Get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  switch (_format) {
    case AovFormat::Float32x4: glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, _cpu.data()); break;
    case AovFormat::Float32x3: glGetTexImage(GL_TEXTURE_2D, 0, GL_RGB, GL_FLOAT, _cpu.data()); break;
    case AovFormat::Float32: glGetTexImage(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT, GL_FLOAT, _cpu.data()); break;
    case AovFormat::Int32: glGetTexImage(GL_TEXTURE_2D, 0, GL_RED_INTEGER, GL_INT, _cpu.data()); break;
    case AovFormat::UNorm8x4: glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_UNSIGNED_BYTE, _cpu.data()); break;
  }
  return _cpu.data();
}

GLint GlProgram::Location(const std::string& name) {
  auto it = locations.find(name);
  if (it != locations.end()) return it->second;
  const GLint loc = glGetUniformLocation(program.Get(), name.c_str());
  locations.emplace(name, loc);
  return loc;
}

}  // namespace hdgltf::gl

// The render index's pull queries (topology, primvars, transforms, materials, cameras, lights).
#include "gltfSceneDelegate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <cctype>
#include <cstring>
#include <optional>
#include <set>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>
#include <tiny_gltf.h>

#include "accessorReader.h"
#include "compression.h"
#include "deform.h"
#include "prepass.h"
#include "tangents.h"
#include "gltfSceneTypes.h"
#include "sandboxedFiles.h"
#include "hdgltf/schema/imageCache.h"
#include "hdgltf/schema/tokens.h"
#include "imageDecoder.h"
#include "materialTranslator.h"

namespace hdgltf::gltf {
namespace fs = std::filesystem;

MeshTopology GltfSceneDelegate::GetMeshTopology(const PrimPath& id) {
  auto it = _meshes.find(id);
  if (it == _meshes.end()) return MeshTopology();
  MeshTopology t = *it->second->topology;
  t.orientation = it->second->orientation;
  return t;
}

BasisCurvesTopology GltfSceneDelegate::GetBasisCurvesTopology(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it == _meshes.end() ? BasisCurvesTopology() : it->second->curves;
}

Range3d GltfSceneDelegate::GetExtent(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it == _meshes.end() ? Range3d() : it->second->extent;
}

glm::dmat4 GltfSceneDelegate::GetTransform(const PrimPath& id) {
  if (auto it = _meshes.find(id); it != _meshes.end()) {
    // Skinned points are in world space; instanced prims are placed by their instancer.
    const Mesh& m = *it->second;
    return m.skinned || !m.instancerId.IsEmpty() ? glm::dmat4(1.0) : _nodes[m.nodeIndex]->world;
  }
  if (auto it = _cameras.find(id); it != _cameras.end()) return _nodes[it->second]->world;
  if (auto it = _lights.find(id); it != _lights.end()) return _nodes[it->second]->world;
  if (auto it = _nodePaths.find(id); it != _nodePaths.end() && _nodes[it->second]) return _nodes[it->second]->world;
  return glm::dmat4(1.0);
}

bool GltfSceneDelegate::GetVisible(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it != _meshes.end() && _nodes[it->second->nodeIndex]->visible;
}

bool GltfSceneDelegate::GetDoubleSided(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it != _meshes.end() && it->second->doubleSided;
}

CullStyle GltfSceneDelegate::GetCullStyle(const PrimPath& id) {
  // glTF §3.9.6: single-sided materials cull back faces; doubleSided disables culling.
  return GetDoubleSided(id) ? CullStyle::Nothing : CullStyle::BackUnlessDoubleSided;
}

Value GltfSceneDelegate::Get(const PrimPath& id, const Token& key) {
  const auto& pv = PrimvarTokens();
  if (auto it = _meshes.find(id); it != _meshes.end()) {
    const Mesh& m = *it->second;
    if (key == pv.points) return m.points;
    if (key == pv.normals) return m.normals.empty() ? Value() : Value(m.normals);
    if (key == pv.tangents) return m.tangents.empty() ? Value() : Value(m.tangents);
    if (key == pv.color0) return m.color0.empty() ? Value() : Value(m.color0);
    const Token sets[4] = {pv.st0, pv.st1, pv.st2, pv.st3};
    for (std::size_t s = 0; s < 4 && s < m.texcoords.size(); ++s) {
      if (key == sets[s]) return m.texcoords[s];
    }
    return {};
  }
  if (auto it = _instancers.find(id); it != _instancers.end()) {
    if (key == pv.instanceTranslations) return it->second->translations.empty() ? Value() : Value(it->second->translations);
    if (key == pv.instanceRotations) return it->second->rotations.empty() ? Value() : Value(it->second->rotations);
    if (key == pv.instanceScales) return it->second->scales.empty() ? Value() : Value(it->second->scales);
    return {};
  }
  if (auto it = _textures.find(id); it != _textures.end()) {
    const auto& tt = TextureTokens();
    Texture& tex = *it->second;
    if (key == tt.colorSpace) return tex.colorSpace;
    if (key == tt.sourcePath) {
      const tinygltf::Image& img = _model->images[tex.imageIndex];
      return img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? std::string() : (fs::path(_baseDir) / img.uri).string();
    }
    if (key != tt.image) return {};
    // Decode on first request, once, whichever thread asks first.
    std::call_once(tex.once, [&] {
      const tinygltf::Image& img = _model->images[tex.imageIndex];
      const std::string ptr = "/images/" + std::to_string(tex.imageIndex);
      static const EncodedImage kNone;
      const EncodedImage& bytes = std::size_t(tex.imageIndex) < _encodedImages.size() ? _encodedImages[tex.imageIndex] : kNone;
      // Another load of this process may have decoded the same bytes (ImageCache).
      const std::string cacheKey = _imageCache && bytes.data ? ImageCacheKey(bytes.data, bytes.size, img.mimeType, tex.colorSpace) : std::string();
      if (!cacheKey.empty()) {
        if (auto hit = _imageCache->Find(cacheKey)) {
          tex.image = std::move(hit);
          return;
        }
      }
      ++_imagesDecoded;
      auto decoded = DecodeImage(bytes.data, bytes.size, img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? img.name : img.uri, img.mimeType,
                                 tex.colorSpace);
      if (!decoded) {
        Warn(decoded.error().message + "; the texture reads as its fallback", ptr);
        return;
      }
      tex.image = *decoded;
      if (!cacheKey.empty()) _imageCache->Insert(cacheKey, tex.image);
    });
    return tex.image ? Value(tex.image) : Value();
  }
  return {};
}

PrimvarDescriptorVector GltfSceneDelegate::GetPrimvarDescriptors(const PrimPath& id, Interpolation interpolation) {
  PrimvarDescriptorVector out;
  auto it = _meshes.find(id);
  if (it == _meshes.end() || interpolation != Interpolation::Vertex) return out;
  const auto& pv = PrimvarTokens();
  const Mesh& m = *it->second;
  out.push_back({pv.points, Interpolation::Vertex, PrimvarRole::Point, false});
  if (!m.normals.empty()) out.push_back({pv.normals, Interpolation::Vertex, PrimvarRole::Normal, false});
  if (!m.tangents.empty()) out.push_back({pv.tangents, Interpolation::Vertex, PrimvarRole::Vector, false});
  const Token sets[4] = {pv.st0, pv.st1, pv.st2, pv.st3};
  for (std::size_t s = 0; s < m.texcoords.size() && s < 4; ++s) {
    out.push_back({sets[s], Interpolation::Vertex, PrimvarRole::TextureCoordinate, false});
  }
  if (!m.color0.empty()) out.push_back({pv.color0, Interpolation::Vertex, PrimvarRole::Color, false});
  return out;
}

DisplayStyle GltfSceneDelegate::GetDisplayStyle(const PrimPath& id) {
  DisplayStyle s;
  auto it = _meshes.find(id);
  if (it == _meshes.end() || it->second->topology->scheme == SubdivisionScheme::None) return s;
  s.refineLevel = _refineLevelOverride >= 0 ? _refineLevelOverride : it->second->refineLevel;
  s.adaptiveRefinement = it->second->adaptive;
  return s;
}

SubdivTags GltfSceneDelegate::GetSubdivTags(const PrimPath& id) {
  auto it = _meshes.find(id);
  return it == _meshes.end() ? SubdivTags() : it->second->topology->subdivTags;
}

PrimPath GltfSceneDelegate::GetInstancerId(const PrimPath& prototypeId) {
  auto it = _meshes.find(prototypeId);
  return it == _meshes.end() ? PrimPath() : it->second->instancerId;
}

glm::dmat4 GltfSceneDelegate::GetInstancerTransform(const PrimPath& instancerId) {
  auto it = _instancers.find(instancerId);
  return it == _instancers.end() ? glm::dmat4(1.0) : _nodes[it->second->nodeIndex]->world;
}

std::vector<PrimPath> GltfSceneDelegate::GetInstancerIds() const {
  std::vector<PrimPath> out;
  for (const auto& [path, inst] : _instancers) out.push_back(path);
  return out;
}

PrimPath GltfSceneDelegate::GetMaterialId(const PrimPath& rprimId) {
  auto it = _meshes.find(rprimId);
  return it == _meshes.end() ? PrimPath() : it->second->materialId;
}

int GltfSceneDelegate::GetPrimId(const PrimPath& rprimId) {
  auto it = _meshes.find(rprimId);
  return it == _meshes.end() ? 0 : it->second->primId;
}

MaterialNetwork GltfSceneDelegate::GetMaterialResource(const PrimPath& materialId) {
  auto it = _materials.find(materialId);
  return it == _materials.end() ? MaterialNetwork() : it->second;
}

Value GltfSceneDelegate::GetCameraParamValue(const PrimPath& cameraId, const Token& key) {
  auto it = _cameras.find(cameraId);
  if (it == _cameras.end()) return {};
  const auto& t = CameraTokens();
  const int ci = _model->nodes[it->second].camera;
  const tinygltf::Camera& c = _model->cameras[ci];
  const bool ortho = c.type == "orthographic";
  if (key == t.projection) return ortho ? t.orthographic : t.perspective;
  if (key == t.sourceName) return c.name;
  if (key == t.sourceIndex) return ci;
  if (ortho) {
    if (key == t.xmag) return c.orthographic.xmag;
    if (key == t.ymag) return c.orthographic.ymag;
    if (key == t.znear) return c.orthographic.znear;
    if (key == t.zfar) return c.orthographic.zfar;
    return {};
  }
  if (key == t.yfov) return c.perspective.yfov;
  if (key == t.aspectRatio) return c.perspective.aspectRatio;
  if (key == t.znear) return c.perspective.znear;
  if (key == t.zfar) return c.perspective.zfar;  // 0 = infinite (§5.13)
  return {};
}

Value GltfSceneDelegate::GetLightParamValue(const PrimPath& lightId, const Token& key) {
  auto it = _lights.find(lightId);
  if (it == _lights.end()) return {};
  const auto& t = LightTokens();
  const tinygltf::Value& l = _model->nodes[it->second].extensions.at("KHR_lights_punctual").Get("light");
  const tinygltf::Light& light = _model->lights[l.GetNumberAsInt()];
  if (key == t.lightType) return light.type == "spot" ? t.spot : light.type == "point" ? t.point : t.directional;
  if (key == t.color) {
    glm::vec3 c(1.0f);
    for (int i = 0; i < 3 && i < int(light.color.size()); ++i) c[i] = float(light.color[i]);
    return c;
  }
  if (key == t.intensity) return light.intensity;
  if (key == t.range) return light.range;
  if (key == t.innerConeAngle) return light.spot.innerConeAngle;
  if (key == t.outerConeAngle) return light.spot.outerConeAngle;
  if (key == t.sourceName) return light.name;
  return {};
}

std::size_t GltfSceneDelegate::GetDecodedImageCount() const {
  FinishPrefetch();  // edits and counts never race the background decodes
  std::size_t n = 0;
  for (const auto& [path, tex] : _textures) n += tex->image ? 1 : 0;
  return n;
}

std::vector<PrimPath> GltfSceneDelegate::GetCameraIds() const {
  std::vector<std::pair<int, PrimPath>> ordered;
  for (const auto& [path, node] : _cameras) ordered.push_back({_model->nodes[node].camera * 100000 + node, path});
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<PrimPath> out;
  for (auto& o : ordered) out.push_back(o.second);
  return out;
}

}  // namespace hdgltf::gltf

// Scripted edits: each marks only the prims it affects dirty.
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
#include "hdgltf/schema/tokens.h"
#include "imageDecoder.h"
#include "materialTranslator.h"

namespace hdgltf::gltf {
namespace fs = std::filesystem;

// --- Edits ------------------------------------------------------------------------------

Expected<void> GltfSceneDelegate::SetMaterialParameter(const PrimPath& nodePath, const Token& input, const Value& value) {
  FinishPrefetch();  // edits and counts never race the background decodes
  const PrimPath material = nodePath.GetParent();
  auto it = _materials.find(material);
  if (it == _materials.end() || !it->second.nodes.count(nodePath)) {
    return MakeError(ErrorCode::InvalidValue, "no material node " + nodePath.GetString(), _file);
  }
  it->second.nodes[nodePath].parameters[input] = value;
  if (_index) _index->GetChangeTracker().MarkSprimDirty(material, MaterialDirtyBits::DirtyParams);
  return {};
}

Expected<void> GltfSceneDelegate::SetMaterialNetwork(const PrimPath& materialId, MaterialNetwork network) {
  FinishPrefetch();  // edits and counts never race the background decodes
  auto it = _materials.find(materialId);
  if (it == _materials.end()) return MakeError(ErrorCode::InvalidValue, "no material " + materialId.GetString(), _file);
  it->second = std::move(network);
  if (_index) _index->GetChangeTracker().MarkSprimDirty(materialId, MaterialDirtyBits::DirtyResource);
  return {};
}

void GltfSceneDelegate::UpdateWorldTransforms(int top) {
  std::vector<int> stack{top};
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    Node& n = *_nodes[k];
    const Node* parent = n.parent >= 0 ? _nodes[n.parent].get() : nullptr;
    n.world = parent ? parent->world * n.local : n.local;
    const bool wasVisible = n.visible;
    n.visible = (parent ? parent->visible : true) && n.visibleSelf;
    if (_index) {
      auto& tracker = _index->GetChangeTracker();
      DirtyBits bits = RprimDirtyBits::DirtyTransform;
      if (wasVisible != n.visible) bits |= RprimDirtyBits::DirtyVisibility;
      for (const PrimPath& r : n.rprims) {
        // An instanced prim is placed by its instancer, whose transform is this node's.
        const bool instanced = !_meshes[r]->instancerId.IsEmpty();
        tracker.MarkRprimDirty(r, instanced ? bits | RprimDirtyBits::DirtyInstancer : bits);
      }
      if (!n.camera.IsEmpty()) tracker.MarkSprimDirty(n.camera, CameraDirtyBits::DirtyTransform);
      if (!n.light.IsEmpty()) tracker.MarkSprimDirty(n.light, LightDirtyBits::DirtyTransform);
    }
    for (int child : _model->nodes[k].children) {
      if (child >= 0 && std::size_t(child) < _nodes.size() && _nodes[child] && _nodes[child]->parent == k) stack.push_back(child);
    }
  }
}

namespace {
int FindNode(const tinygltf::Model& model, const std::vector<std::unique_ptr<GltfSceneDelegate::Node>>& nodes,
             const std::string& name) {
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    if (nodes[i] && model.nodes[i].name == name) return int(i);
  }
  return -1;
}
}  // namespace

Expected<void> GltfSceneDelegate::SetNodeLocalTransform(const std::string& nodeName, const glm::dmat4& local) {
  FinishPrefetch();  // edits and counts never race the background decodes
  const int i = FindNode(*_model, _nodes, nodeName);
  if (i < 0) return MakeError(ErrorCode::InvalidValue, "no node named '" + nodeName + "' in the scene", _file);
  _nodes[i]->local = local;
  UpdateWorldTransforms(i);
  return {};
}

Expected<void> GltfSceneDelegate::SetNodeVisible(const std::string& nodeName, bool visible) {
  FinishPrefetch();  // edits and counts never race the background decodes
  const int i = FindNode(*_model, _nodes, nodeName);
  if (i < 0) return MakeError(ErrorCode::InvalidValue, "no node named '" + nodeName + "' in the scene", _file);
  _nodes[i]->visibleSelf = visible;
  const Node& n = *_nodes[i];
  const bool parentVisible = n.parent >= 0 ? _nodes[n.parent]->visible : true;
  // Only visibility changes here; transforms stay, so mark just DirtyVisibility.
  std::vector<int> stack{i};
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    Node& nk = *_nodes[k];
    const bool pv = nk.parent >= 0 && k != i ? _nodes[nk.parent]->visible : parentVisible;
    const bool was = nk.visible;
    nk.visible = pv && nk.visibleSelf;
    if (was != nk.visible && _index) {
      for (const PrimPath& r : nk.rprims) _index->GetChangeTracker().MarkRprimDirty(r, RprimDirtyBits::DirtyVisibility);
    }
    for (int child : _model->nodes[k].children) {
      if (child >= 0 && std::size_t(child) < _nodes.size() && _nodes[child] && _nodes[child]->parent == k) stack.push_back(child);
    }
  }
  if (visible) InsertVisibleTextures(true);
  return {};
}

Expected<void> GltfSceneDelegate::SetImage(const std::string& image, std::vector<std::uint8_t> encoded) {
  FinishPrefetch();  // no decode of the old bytes is in flight while they are replaced
  int index = -1;
  for (std::size_t i = 0; i < _model->images.size() && index < 0; ++i) {
    if (!image.empty() && _model->images[i].name == image) index = int(i);
  }
  if (index < 0 && !image.empty() && image.size() < 10 &&
      std::all_of(image.begin(), image.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    const int i = std::stoi(image);
    if (std::size_t(i) < _model->images.size()) index = i;
  }
  if (index < 0) return MakeError(ErrorCode::InvalidValue, "no image named '" + image + "' in the scene", _file);
  tinygltf::Image& img = _model->images[index];
  const std::string ptr = "/images/" + std::to_string(index);
  if (auto ok = ProbeImage(encoded.data(), encoded.size(), image, img.mimeType); !ok) {
    return MakeError(ErrorCode::ImageIO, ok.error().message + " (replacement for " + ptr + ")", _file, ptr);
  }
  if (_encodedImages.size() < _model->images.size()) _encodedImages.resize(_model->images.size());
  EncodedImage& e = _encodedImages[index];
  e.owned = std::move(encoded);
  e.data = e.owned.data();
  e.size = e.owned.size();
  // The bytes no longer come from a file: no source path, and the format is sniffed again.
  img.uri.clear();
  img.mimeType.clear();
  for (auto& [path, tex] : _textures) {
    if (tex->imageIndex != index) continue;
    auto fresh = std::make_unique<Texture>();
    fresh->imageIndex = index;
    fresh->colorSpace = tex->colorSpace;
    tex = std::move(fresh);
    if (_index && _insertedTextures.count(path)) _index->GetChangeTracker().MarkBprimDirty(path, BprimDirtyBits::DirtyTexture);
  }
  return {};
}

}  // namespace hdgltf::gltf

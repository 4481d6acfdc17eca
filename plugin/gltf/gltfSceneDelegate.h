#pragma once
// GltfSceneDelegate: translates a glTF 2.0 asset (.gltf/.glb, parsed by tinygltf) into
// render-index prims and answers the render index's pull queries.
// Prims it inserts:
//   rprims  "mesh"    <nodePath>/prim<k>       one per triangle primitive instance
//   sprims  "material" /Materials/<name>       one per glTF material used (+ a default)
//           "camera"  <nodePath>/camera        "light" <nodePath>/light
//   bprims  "texture" /Textures/image<i>_<cs>  one per (image, color space) a material of a
//                                              visible prim uses (hidden prims bring theirs when shown)
// Images are decoded (the image codec plugin) lazily, the first time a texture bprim asks, once each.
// Thread safety: after Populate, all Get* methods are safe to call concurrently.
// Edits (SetMaterialParameter, SetNodeTransform, SetVisible) mark only the affected prims dirty.
#include <atomic>
#include <map>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <tbb/task_group.h>

#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/sceneDelegate.h"

namespace tinygltf {
class Model;
class Value;
struct Primitive;
}

namespace hdgltf::gltf {

struct Prepass;  // prepass.h

class MaterialTranslator;

class GltfSceneDelegate : public SceneDelegate {
 public:
  GltfSceneDelegate();
  ~GltfSceneDelegate() override;

  Expected<void> Load(const SceneSource& source, const SceneLoadOptions& options) override;
  void Populate(RenderIndex& index) override;
  std::vector<Diagnostic> GetDiagnostics() const override;

  MeshTopology GetMeshTopology(const PrimPath& id) override;
  BasisCurvesTopology GetBasisCurvesTopology(const PrimPath& id) override;
  Range3d GetExtent(const PrimPath& id) override;
  glm::dmat4 GetTransform(const PrimPath& id) override;
  bool GetVisible(const PrimPath& id) override;
  bool GetDoubleSided(const PrimPath& id) override;
  CullStyle GetCullStyle(const PrimPath& id) override;
  Value Get(const PrimPath& id, const Token& key) override;
  PrimvarDescriptorVector GetPrimvarDescriptors(const PrimPath& id, Interpolation interpolation) override;
  PrimPath GetMaterialId(const PrimPath& rprimId) override;
  PrimPath GetInstancerId(const PrimPath& prototypeId) override;
  glm::dmat4 GetInstancerTransform(const PrimPath& instancerId) override;
  /// Instancer prims (EXT_mesh_gpu_instancing), one per instanced node: <nodePath>/instancer.
  std::vector<PrimPath> GetInstancerIds() const;
  DisplayStyle GetDisplayStyle(const PrimPath& id) override;
  SubdivTags GetSubdivTags(const PrimPath& id) override;
  int GetPrimId(const PrimPath& rprimId) override;
  MaterialNetwork GetMaterialResource(const PrimPath& materialId) override;
  Value GetCameraParamValue(const PrimPath& cameraId, const Token& key) override;
  Value GetLightParamValue(const PrimPath& lightId, const Token& key) override;

  // --- Scripted edits (call between renders, on the thread that drives the engine) ------
  /// Sets a parameter of a node in a material network; marks the material DirtyParams.
  Expected<void> SetMaterialParameter(const PrimPath& nodePath, const Token& input, const Value& value) override;
  /// How many texture images were decoded so far (each at most once, only when asked for).
  int GetImagesDecoded() const { return _imagesDecoded.load(); }
  std::vector<Diagnostic> GetValidationMessages() const override { return _validation; }
  /// Replaces a material's whole network (any registered material model); marks DirtyResource.
  Expected<void> SetMaterialNetwork(const PrimPath& materialId, MaterialNetwork network) override;
  /// Replaces a glTF node's local transform; marks the rprims/cameras/lights under it.
  Expected<void> SetNodeLocalTransform(const std::string& nodeName, const glm::dmat4& local) override;
  /// Shows or hides a glTF node and its descendants; marks their rprims DirtyVisibility.
  Expected<void> SetNodeVisible(const std::string& nodeName, bool visible) override;
  /// Replaces a glTF image's encoded bytes (checked from the header now, decoded when next
  /// asked for); marks DirtyTexture on the texture bprims that read it. Materials keep their
  /// programs: the texture prim paths do not change.
  Expected<void> SetImage(const std::string& image, std::vector<std::uint8_t> encoded) override;
  /// KHR_materials_variants (gltfVariants.cpp).
  std::vector<std::string> GetMaterialVariants() const override { return _variantNames; }
  std::string GetMaterialVariant() const override;
  Expected<void> SetMaterialVariant(const std::string& name) override;

  /// Posing statistics of the last Load: animation channels sampled, prims morphed / skinned.
  int GetAnimationChannelsApplied() const { return _animationChannelsApplied; }
  int GetMorphedPrimCount() const { return _morphedPrims; }
  int GetSkinnedPrimCount() const { return _skinnedPrims; }
  /// MikkTSpace tangent sets generated (normal-mapped prims without TANGENT), and the
  /// vertices split because their faces' UVs have opposite orientation.
  int GetGeneratedTangentSetCount() const { return _tangentsGenerated; }
  int GetTangentSplitVertexCount() const { return _tangentVerticesSplit; }
  /// Vertex arrays handed out as views of the parsed buffers (no copy).
  int GetZeroCopyArrayCount() const { return _zeroCopyArrays; }
  /// How many images have been decoded so far (laziness tests, statistics).
  std::size_t GetDecodedImageCount() const;
  /// Prim ids of the scene's glTF cameras in glTF camera-index order of first use.
  std::vector<PrimPath> GetCameraIds() const;

  struct Mesh;
  struct Instancer;
  /// Encoded bytes of one glTF image (owned, or a view of a parsed buffer).
  struct EncodedImage {
    std::vector<std::uint8_t> owned;     // external files and data: URIs
    const std::uint8_t* data = nullptr;  // owned.data(), or a view into a GLB/.bin buffer
    std::size_t size = 0;
  };
  struct Texture;
  struct Node;
  struct PrimitiveArrays;

 private:
  void Warn(const std::string& message, const std::string& pointer);
  void GuardValidation(const std::function<void()>& rules);
  /// Translates the scene's node forest below `root` (iterative; any depth).
  void TranslateHierarchy(const std::vector<int>& roots, const PrimPath& root);
  /// One node under its (already translated) parent; false when it was reached before.
  bool TranslateNode(int nodeIndex, int parentIndex, const PrimPath& root);
  void TranslatePrimitives(int nodeIndex, const PrimPath& nodePath, const glm::dmat4& world);
  PrimPath MaterialPathFor(int materialIndex);
  /// KHR_materials_variants: the root's variant names (and the selected one), a primitive's
  /// mappings, the material a variant binds to a mesh (-1: the default material).
  Expected<void> ReadMaterialVariants(const std::string& selected);
  int FindMaterialVariant(const std::string& name) const;
  Error UnknownVariant(const std::string& name, const std::string& pointer) const;  // names the variants there are
  using VariantMappings = std::vector<std::pair<int, int>>;  // (variant, material)
  VariantMappings ReadVariantMappings(const tinygltf::Primitive& prim, int meshIndex, int primIndex);
  static int MaterialIndexFor(int defaultMaterial, const VariantMappings& mappings, int variant);
  void BindMaterial(Mesh& mesh, int materialIndex);
  /// Recomputes world transforms and visibility below `nodeIndex` (iterative).
  void UpdateWorldTransforms(int nodeIndex);
  Expected<void> PoseDeformedMeshes();
  std::set<PrimPath> TexturesOf(const PrimPath& material) const;
  /// Textures of the materials bound to visible prims (what Populate inserts).
  std::set<PrimPath> VisibleTextures() const;
  /// The materials bound to visible prims, each once, in path order.
  std::vector<PrimPath> VisibleMaterials() const;
  /// Decodes VisibleTextures() in the background, largest encoded image first.
  void StartImagePrefetch();
  /// Waits for the background decodes (before edits, counts and destruction).
  void FinishPrefetch() const;
  void InsertVisibleTextures(bool markMaterials);
  template <class T>
  Expected<ValueArray<T>> ReadAttribute(int accessor, int components);
  void GenerateMissingTangents();
  void TranslateInstancer(int nodeIndex, const PrimPath& nodePath, const tinygltf::Value& ext, std::size_t firstRprim);
  void ApplySubdivisionExtras(int nodeIndex, int meshIndex, Mesh& mesh);

  std::shared_ptr<tinygltf::Model> _model;  // shared: zero-copy arrays view its buffers
  std::unique_ptr<MaterialTranslator> _materialTranslator;
  std::string _file;
  std::string _baseDir;
  int _sceneIndex = -1;
  int _refineLevelOverride = -1;
  /// Gives .gltf buffers without uri that no view reads an empty placeholder (warning);
  /// one that a view reads is an error. Rewrites `text` (and prepass.json) when it changes.
  Expected<void> SupplyBuffersWithoutUri(Prepass& prepass, bool& filtered, std::string& text);
  RenderIndex* _index = nullptr;  // held weakly, set by Populate

  std::vector<EncodedImage> _encodedImages;  // encoded bytes per glTF image, decoded lazily
  std::unordered_map<PrimPath, std::unique_ptr<Mesh>> _meshes;  // O(1) at any depth
  std::vector<PrimPath> _meshOrder;  // _meshes' ids in path order (deterministic walks)
  std::map<PrimPath, MaterialNetwork> _materials;
  std::unordered_map<int, PrimPath> _materialPaths;
  std::vector<std::string> _variantNames;  // KHR_materials_variants, in order
  int _variant = -1;                       // the selected one; -1: the default bindings
  std::vector<std::pair<PrimPath, VariantMappings>> _variantMeshes;  // the rprims whose primitive maps variants
  std::map<PrimPath, std::unique_ptr<Texture>> _textures;
  std::map<PrimPath, std::unique_ptr<Instancer>> _instancers;
  std::set<PrimPath> _insertedTextures;  // texture bprims in the index (visible prims' materials)
  std::unordered_map<PrimPath, int> _nodePaths;  // every scene node (Xform) -> glTF node index
  std::map<PrimPath, int> _cameras;  // -> glTF node index
  std::map<PrimPath, int> _lights;   // -> glTF node index
  std::vector<std::unique_ptr<Node>> _nodes;  // per glTF node index, scene nodes only
  std::map<std::string, std::shared_ptr<PrimitiveArrays>> _primitiveCache;  // by accessor set
  std::unordered_map<std::uint64_t, std::shared_ptr<PrimitiveArrays>> _primitiveByIndex;  // by mesh << 32 | primitive
  std::vector<Diagnostic> _diagnostics;
  std::vector<Diagnostic> _validation;  // SceneLoadOptions::validate: the validation pass (validator.h)
  mutable std::mutex _diagMutex;
  std::atomic<int> _imagesDecoded{0};
  std::shared_ptr<ImageCache> _imageCache;  // SceneLoadOptions::imageCache (decodes shared across loads)
  std::unique_ptr<tbb::task_group> _prefetch;  // background decodes started by Load; waited for on destruction
  int _animationChannelsApplied = 0, _morphedPrims = 0, _skinnedPrims = 0;
  int _tangentsGenerated = 0, _tangentVerticesSplit = 0;
  int _zeroCopyArrays = 0;
};

}  // namespace hdgltf::gltf

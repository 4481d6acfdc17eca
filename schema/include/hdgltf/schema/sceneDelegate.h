#pragma once
// SceneDelegate: the pull interface a render index uses to read a scene (Hydra's
// HdSceneDelegate), plus Load/Populate for file-backed delegates loaded as plugins.
// Spaces and units: transforms are object-to-world (parents included), column-major,
// double precision, meters, Y-up (glTF's convention). Extents are local (before transform).
// Thread safety: after Populate, every Get* method may be called concurrently from
// RenderIndex::SyncAll worker threads; implementations must make them safe for that.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "hdgltf/schema/materialNetwork.h"
#include "hdgltf/schema/meshTopology.h"
#include "hdgltf/schema/primvar.h"
#include "hdgltf/schema/result.h"
#include "hdgltf/schema/value.h"

namespace hdgltf {

class RenderIndex;

/// Axis-aligned box; empty when min > max.
struct HDGLTF_API Range3d {
  glm::dvec3 min{1e300}, max{-1e300};
  bool IsEmpty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
  void Extend(const glm::dvec3& p);
  void Extend(const Range3d& r);
};

enum class CullStyle { DontCare, Nothing, Back, Front, BackUnlessDoubleSided };

/// Per-prim display options (Hydra's HdDisplayStyle). refineLevel is 0..8.
struct DisplayStyle {
  int refineLevel = 0;
  bool flatShadingEnabled = false;
  bool displacementEnabled = true;
  /// hdgltf: evaluate the exact limit surface (feature-adaptive) instead of uniform refinement.
  bool adaptiveRefinement = false;
};

/// What to open: a file path, or bytes in memory named by `path` (its extension picks the
/// plugin; relative resources then resolve against `baseDirectory`, empty = none allowed).
struct SceneSource {
  std::string path;
  std::shared_ptr<const std::vector<std::uint8_t>> bytes;  ///< null: read `path` from disk
  std::string baseDirectory;
};

class ImageCache;  // imageCache.h

struct SceneLoadOptions {
  int sceneIndex = -1;        ///< -1: the asset's default scene
  std::string sceneName;      ///< when set, selects the scene by name
  double time = -1.0;         ///< animation time in seconds; < 0: the pose the nodes author (no animation)
  int refineLevel = -1;       ///< 0..8: overrides the refine level of every subdivided mesh
  /// Start decoding, in the background, the images the visible prims' materials read as soon
  /// as the scene is loaded (a renderer's Sync then finds them decoded or waits for them),
  /// so decoding overlaps with what the host does next (creating the GL context). For hosts
  /// that render next (`hdgltf render` sets it); off, images decode only when asked for.
  bool prefetchImages = false;
  /// Also run the format's validation pass (GetValidationMessages); its findings never
  /// make Load fail.
  bool validate = false;
  /// Decoded images shared with other loads of this process (batch jobs); null: none.
  std::shared_ptr<ImageCache> imageCache;
  /// The material variant (glTF: KHR_materials_variants) whose bindings the scene loads
  /// with, by name; empty: the default bindings. A name the scene lacks fails the load.
  std::string materialVariant;
};

class HDGLTF_API SceneDelegate {
 public:
  virtual ~SceneDelegate();

  /// Parses the source. Errors name the file and JSON pointer. Called once.
  virtual Expected<void> Load(const SceneSource& source, const SceneLoadOptions& options) = 0;
  /// Inserts this scene's prims into `index` (held weakly; it must outlive the delegate's use).
  virtual void Populate(RenderIndex& index) = 0;
  /// Warnings and notes collected while loading and populating.
  virtual std::vector<Diagnostic> GetDiagnostics() const { return {}; }
  /// With SceneLoadOptions::validate: the validation pass's messages (each with a code),
  /// also when Load failed.
  virtual std::vector<Diagnostic> GetValidationMessages() const { return {}; }

  // --- Rprim queries -----------------------------------------------------------------
  virtual MeshTopology GetMeshTopology(const PrimPath& id);
  virtual SubdivTags GetSubdivTags(const PrimPath& id);
  /// Topology of a basisCurves rprim (linear curves).
  virtual BasisCurvesTopology GetBasisCurvesTopology(const PrimPath& id);
  virtual Range3d GetExtent(const PrimPath& id);
  /// Object-to-world of a prim; also answers for the transform-only ancestors of prims
  /// (glTF nodes: Xforms), so a writer can rebuild the hierarchy with local transforms.
  virtual glm::dmat4 GetTransform(const PrimPath& id);
  virtual bool GetVisible(const PrimPath& id);
  virtual bool GetDoubleSided(const PrimPath& id);
  virtual CullStyle GetCullStyle(const PrimPath& id);
  virtual DisplayStyle GetDisplayStyle(const PrimPath& id);
  /// Named data of a prim ("points", "normals", "st0", "displayColor", "image", ...).
  /// Returns an empty Value when the prim has no such data.
  virtual Value Get(const PrimPath& id, const Token& key);
  virtual PrimvarDescriptorVector GetPrimvarDescriptors(const PrimPath& id, Interpolation interpolation);
  virtual PrimPath GetMaterialId(const PrimPath& rprimId);
  /// Integer id a picking/primId AOV reports for this rprim (>= 0).
  virtual int GetPrimId(const PrimPath& rprimId);

  // --- Sprim queries -----------------------------------------------------------------
  virtual MaterialNetwork GetMaterialResource(const PrimPath& materialId);
  virtual Value GetCameraParamValue(const PrimPath& cameraId, const Token& key);
  virtual Value GetLightParamValue(const PrimPath& lightId, const Token& key);

  // --- Instancing ---------------------------------------------------------------------
  // An instanced rprim names its instancer; the instancer's primvars (Get with
  // instanceTranslations vec3, instanceRotations vec4 quaternion xyzw, instanceScales vec3)
  // place each instance, and its transform places them all (Hydra's HdInstancer contract).
  // Instance i draws at GetInstancerTransform * T_i * R_i * S_i * GetTransform(rprim).
  virtual PrimPath GetInstancerId(const PrimPath& prototypeId);
  /// Which instances of the instancer draw this prototype; empty = all of them.
  virtual ValueArray<int> GetInstanceIndices(const PrimPath& instancerId, const PrimPath& prototypeId);
  virtual glm::dmat4 GetInstancerTransform(const PrimPath& instancerId);

  // --- Scripted edits (hosts, Python) --------------------------------------------------
  // Each marks only the prims it affects dirty in the index it populated; the next render
  // re-syncs just those. The defaults return ErrorCode::Unsupported.
  /// Sets `input` of material network node `nodePath` (a child of the material's path).
  virtual Expected<void> SetMaterialParameter(const PrimPath& nodePath, const Token& input, const Value& value);
  /// Replaces a material's whole network.
  virtual Expected<void> SetMaterialNetwork(const PrimPath& materialId, MaterialNetwork network);
  /// Sets the local transform of the scene node named `nodeName` (its descendants follow).
  virtual Expected<void> SetNodeLocalTransform(const std::string& nodeName, const glm::dmat4& local);
  virtual Expected<void> SetNodeVisible(const std::string& nodeName, bool visible);
  /// Replaces the encoded bytes (PNG, JPEG, ...) of the image named `image` (its name, or
  /// its index in decimal); the texture prims that read it re-sync, nothing else.
  virtual Expected<void> SetImage(const std::string& image, std::vector<std::uint8_t> encoded);

  // --- Material variants (glTF: KHR_materials_variants) -----------------------------------
  /// The variants the scene offers, in their order (empty: none).
  virtual std::vector<std::string> GetMaterialVariants() const { return {}; }
  /// The selected variant; empty: the default bindings.
  virtual std::string GetMaterialVariant() const { return {}; }
  /// Selects a variant by name (empty: the default bindings). Marks DirtyMaterialId and
  /// DirtyDoubleSided on exactly the rprims whose material changes; a material or texture
  /// that no prim used before enters the index.
  virtual Expected<void> SetMaterialVariant(const std::string& name);
};

/// World transforms of every instance of `rprimId` per the instancing contract above;
/// empty when the prim has no instancer (draw it once with GetTransform).
HDGLTF_API std::vector<glm::dmat4> ComputeInstanceTransforms(SceneDelegate& delegate, const PrimPath& rprimId);

}  // namespace hdgltf

#pragma once
// Dirty bits in Hydra's layout (HdChangeTracker::RprimDirtyBits, HdMaterial/HdCamera/HdLight
// bits) and the ChangeTracker that records, per prim, what changed and a version counter.
// Use the named bits everywhere; never write their numeric values.
// Thread safety: Mark*/Get* may be called from one thread at a time (the scene-edit thread);
// RenderIndex::SyncAll reads bits before its parallel phase and cleans them after it.
//   tracker.MarkRprimDirty(path, RprimDirtyBits::DirtyTransform);
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "hdgltf/schema/primPath.h"

namespace hdgltf {

using DirtyBits = std::uint32_t;

/// Rprim dirty bits, bit n = 1 << n in Hydra's order.
struct RprimDirtyBits {
  enum : DirtyBits {
    Clean = 0,
    InitRepr = 1u << 0,
    Varying = 1u << 1,
    DirtyPrimID = 1u << 2,
    DirtyExtent = 1u << 3,
    DirtyDisplayStyle = 1u << 4,
    DirtyPoints = 1u << 5,
    DirtyPrimvar = 1u << 6,
    DirtyMaterialId = 1u << 7,
    DirtyTopology = 1u << 8,
    DirtyTransform = 1u << 9,
    DirtyVisibility = 1u << 10,
    DirtyNormals = 1u << 11,
    DirtyDoubleSided = 1u << 12,
    DirtyCullStyle = 1u << 13,
    DirtySubdivTags = 1u << 14,
    DirtyWidths = 1u << 15,
    DirtyInstancer = 1u << 16,
    DirtyInstanceIndex = 1u << 17,
    DirtyRepr = 1u << 18,
    DirtyRenderTag = 1u << 19,
    DirtyComputationPrimvarDesc = 1u << 20,
    DirtyCategories = 1u << 21,
    DirtyVolumeField = 1u << 22,
    AllSceneDirtyBits = (1u << 24) - 1,
    CustomBitsBegin = 1u << 24,
    AllDirty = ~Varying,
  };
  /// "DirtyPoints|DirtyTransform" for logs and test messages.
  HDGLTF_API static std::string ToString(DirtyBits bits);
};

/// Material sprim bits (HdMaterial).
struct MaterialDirtyBits {
  enum : DirtyBits {
    Clean = 0,
    DirtyParams = 1u << 2,
    DirtyResource = 1u << 3,
    AllDirty = DirtyParams | DirtyResource,
  };
};

/// Camera sprim bits (HdCamera).
struct CameraDirtyBits {
  enum : DirtyBits {
    Clean = 0,
    DirtyTransform = 1u << 0,
    DirtyParams = 1u << 1,
    DirtyClipPlanes = 1u << 2,
    DirtyWindowPolicy = 1u << 3,
    AllDirty = DirtyTransform | DirtyParams | DirtyClipPlanes | DirtyWindowPolicy,
  };
};

/// Light sprim bits (HdLight).
struct LightDirtyBits {
  enum : DirtyBits {
    Clean = 0,
    DirtyTransform = 1u << 0,
    DirtyParams = 1u << 1,
    DirtyShadowParams = 1u << 2,
    DirtyCollection = 1u << 3,
    DirtyResource = 1u << 4,
    AllDirty = DirtyTransform | DirtyParams | DirtyShadowParams | DirtyCollection | DirtyResource,
  };
};

/// Bprim bits: textures (image content / sampler params) and render buffers (description).
struct BprimDirtyBits {
  enum : DirtyBits {
    Clean = 0,
    DirtyDescription = 1u << 0,
    DirtyParams = 1u << 1,
    DirtyTexture = 1u << 2,
    AllDirty = DirtyDescription | DirtyParams | DirtyTexture,
  };
};

enum class PrimKind { Rprim, Sprim, Bprim };

class HDGLTF_API ChangeTracker {
 public:
  /// Registers a prim with its initial dirty bits (called by RenderIndex::Insert*).
  void PrimInserted(PrimKind kind, const PrimPath& id, DirtyBits initialBits);
  void PrimRemoved(PrimKind kind, const PrimPath& id);

  /// ORs `bits` into the prim's dirty bits and bumps its version. Unknown ids are ignored.
  void MarkRprimDirty(const PrimPath& id, DirtyBits bits);
  void MarkSprimDirty(const PrimPath& id, DirtyBits bits);
  void MarkBprimDirty(const PrimPath& id, DirtyBits bits);
  void MarkDirty(PrimKind kind, const PrimPath& id, DirtyBits bits);
  /// Marks every rprim bound to nothing in particular: all rprims get `bits`.
  void MarkAllRprimsDirty(DirtyBits bits);

  DirtyBits GetDirtyBits(PrimKind kind, const PrimPath& id) const;
  /// Keeps only the `Varying` bit (so Hydra-style "was dirty last time" tests work).
  void MarkClean(PrimKind kind, const PrimPath& id, DirtyBits remaining = RprimDirtyBits::Clean);
  /// Version of the prim: increments on every mark; 0 for unknown prims.
  std::uint64_t GetVersion(PrimKind kind, const PrimPath& id) const;
  /// Increments on every change anywhere (insert, remove, mark).
  std::uint64_t GetSceneStateVersion() const { return _sceneStateVersion; }
  /// Prims of `kind` with any bit set except Varying, sorted by path.
  std::vector<PrimPath> GetDirtyPrims(PrimKind kind) const;
  /// The prims of `kind` with any bit set except Varying, each once, in no particular
  /// order, and forgets them: a prim is listed again when it is next marked (or cleaned
  /// with bits remaining). Cost proportional to the prims marked since the last take, not to
  /// the scene: what RenderIndex::SyncAll iterates.
  std::vector<PrimPath> TakeDirtyPrims(PrimKind kind);

 private:
  struct Entry {
    DirtyBits bits = 0;
    std::uint64_t version = 0;
    bool listed = false;  // in the kind's dirty list, not taken yet
  };
  std::unordered_map<PrimPath, Entry>& MapFor(PrimKind kind);
  const std::unordered_map<PrimPath, Entry>& MapFor(PrimKind kind) const;
  std::vector<PrimPath>& ListFor(PrimKind kind) { return _dirtyLists[int(kind)]; }
  void List(PrimKind kind, const PrimPath& id, Entry& e);
  std::unordered_map<PrimPath, Entry> _rprims, _sprims, _bprims;
  // Per kind, the prims marked since the last take (a removed prim's id may linger until
  // then; the take skips it).
  std::vector<PrimPath> _dirtyLists[3];
  std::uint64_t _sceneStateVersion = 1;
};

}  // namespace hdgltf

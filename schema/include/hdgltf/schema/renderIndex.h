#pragma once
// RenderIndex: the prims of a scene as the render delegate created them, with their scene
// delegates and dirty state (Hydra's HdRenderIndex). SyncAll pulls only dirty prims, in
// parallel (TBB), in the order bprims, sprims, rprims (textures and materials before meshes).
//   RenderIndex index(renderDelegate);        // delegate held weakly
//   sceneDelegate->Populate(index);           // Insert* calls
//   index.SyncAll();
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "hdgltf/schema/changeTracker.h"
#include "hdgltf/schema/prim.h"
#include "hdgltf/schema/renderDelegate.h"

namespace hdgltf {

class SceneDelegate;

class HDGLTF_API RenderIndex {
 public:
  explicit RenderIndex(RenderDelegate& renderDelegate);
  ~RenderIndex();
  RenderIndex(const RenderIndex&) = delete;
  RenderIndex& operator=(const RenderIndex&) = delete;

  /// Insert creates the prim through the render delegate. Returns false when the delegate
  /// does not support the type or the id is taken (the scene delegate then reports it).
  bool InsertRprim(const Token& typeId, SceneDelegate* delegate, const PrimPath& id);
  bool InsertSprim(const Token& typeId, SceneDelegate* delegate, const PrimPath& id);
  bool InsertBprim(const Token& typeId, SceneDelegate* delegate, const PrimPath& id);
  void RemoveRprim(const PrimPath& id);
  void RemoveSprim(const PrimPath& id);
  void RemoveBprim(const PrimPath& id);
  /// Removes every prim (Finalize is called on each).
  void Clear();

  Rprim* GetRprim(const PrimPath& id) const;
  Sprim* GetSprim(const Token& typeId, const PrimPath& id) const;
  Bprim* GetBprim(const Token& typeId, const PrimPath& id) const;
  Token GetRprimType(const PrimPath& id) const;
  /// Ids of the prims of one kind, sorted by path (deterministic order).
  std::vector<PrimPath> GetRprimIds() const;
  std::size_t GetRprimCount() const { return _rprims.size(); }
  std::vector<PrimPath> GetSprimIds(const Token& typeId) const;
  std::vector<PrimPath> GetBprimIds(const Token& typeId) const;
  SceneDelegate* GetSceneDelegateFor(const PrimPath& id) const;

  /// Syncs every dirty prim once: bprims, then sprims, then rprims, each group in parallel.
  /// A change of the render delegate's settings since the last call marks every rprim
  /// DirtyDisplayStyle first (settings such as refineLevel change how prims draw).
  /// Returns how many prims were synced.
  std::size_t SyncAll();

  ChangeTracker& GetChangeTracker() { return _tracker; }
  const ChangeTracker& GetChangeTracker() const { return _tracker; }
  RenderDelegate& GetRenderDelegate() const { return _renderDelegate; }
  /// A number no other index of this process has had (starting at 1): a render delegate
  /// that outlives its index (batch jobs) tells a new scene from the last one by it.
  std::uint64_t GetSerial() const { return _serial; }

 private:
  template <class P>
  struct Entry {
    Token typeId;
    SceneDelegate* delegate = nullptr;  // held weakly
    std::unique_ptr<P> prim;
  };
  template <class P>
  std::size_t SyncGroup(PrimKind kind, std::unordered_map<PrimPath, Entry<P>>& prims);

  RenderDelegate& _renderDelegate;  // held weakly
  ChangeTracker _tracker;
  // Hashed by path identity (O(1) lookups at any depth); sorted id lists are built with
  // PrimPath::Sort, the rprims' cached until the next insert or remove.
  std::unordered_map<PrimPath, Entry<Rprim>> _rprims;
  std::unordered_map<PrimPath, Entry<Sprim>> _sprims;
  std::unordered_map<PrimPath, Entry<Bprim>> _bprims;
  // Rprim ids in insertion order; sorted lazily. A scene delegate that inserts in path
  // order (ours do) never pays for a sort.
  mutable std::mutex _idsMutex;
  mutable std::vector<PrimPath> _rprimIds;
  mutable bool _rprimIdsValid = true;   // false after a removal: rebuilt from the map
  mutable bool _rprimIdsSorted = true;
  std::uint64_t _settingsVersion = 0;
  std::uint64_t _serial = 0;
};

}  // namespace hdgltf

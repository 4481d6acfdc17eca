#pragma once
// Base classes of the prims a render delegate creates (Hydra's HdRprim, HdSprim, HdBprim).
// A prim pulls its data from its scene delegate in Sync(), on a worker thread: Sync must only
// read from the delegate and write the prim's own CPU-side state (no GL calls). GPU work
// happens in RenderDelegate::CommitResources on the rendering thread.
#include <memory>

#include "hdgltf/schema/changeTracker.h"
#include "hdgltf/schema/primPath.h"

namespace hdgltf {

class SceneDelegate;

/// Render-delegate-specific state shared with its prims (Hydra's HdRenderParam).
class HDGLTF_API RenderParam {
 public:
  virtual ~RenderParam();
};

class HDGLTF_API Rprim {
 public:
  explicit Rprim(PrimPath id) : _id(id) {}
  virtual ~Rprim();
  const PrimPath& GetId() const { return _id; }
  /// Bits to set when the prim is inserted (usually everything it can sync).
  virtual DirtyBits GetInitialDirtyBitsMask() const = 0;
  /// Pulls what `*dirtyBits` says changed; leaves the bits it did not handle set.
  virtual void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) = 0;
  /// Called before destruction, on the rendering thread.
  virtual void Finalize(RenderParam* /*param*/) {}
  /// Number of Sync calls so far (for tests that count work per prim).
  std::uint64_t GetSyncCount() const { return _syncCount; }
  void IncrementSyncCount() { ++_syncCount; }

 private:
  PrimPath _id;
  std::uint64_t _syncCount = 0;
};

class HDGLTF_API Sprim {
 public:
  explicit Sprim(PrimPath id) : _id(id) {}
  virtual ~Sprim();
  const PrimPath& GetId() const { return _id; }
  virtual DirtyBits GetInitialDirtyBitsMask() const = 0;
  virtual void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) = 0;
  virtual void Finalize(RenderParam* /*param*/) {}
  std::uint64_t GetSyncCount() const { return _syncCount; }
  void IncrementSyncCount() { ++_syncCount; }

 private:
  PrimPath _id;
  std::uint64_t _syncCount = 0;
};

class HDGLTF_API Bprim {
 public:
  explicit Bprim(PrimPath id) : _id(id) {}
  virtual ~Bprim();
  const PrimPath& GetId() const { return _id; }
  virtual DirtyBits GetInitialDirtyBitsMask() const = 0;
  virtual void Sync(SceneDelegate* delegate, RenderParam* param, DirtyBits* dirtyBits) = 0;
  virtual void Finalize(RenderParam* /*param*/) {}
  std::uint64_t GetSyncCount() const { return _syncCount; }
  void IncrementSyncCount() { ++_syncCount; }

 private:
  PrimPath _id;
  std::uint64_t _syncCount = 0;
};

}  // namespace hdgltf

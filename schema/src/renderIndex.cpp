#include "hdgltf/schema/renderIndex.h"

#include <atomic>

#include <tbb/parallel_for.h>

#include "hdgltf/schema/sceneDelegate.h"

namespace hdgltf {

RenderIndex::RenderIndex(RenderDelegate& renderDelegate) : _renderDelegate(renderDelegate) {
  static std::atomic<std::uint64_t> serials{0};
  _serial = ++serials;
}

RenderIndex::~RenderIndex() { Clear(); }

bool RenderIndex::InsertRprim(const Token& typeId, SceneDelegate* delegate, const PrimPath& id) {
  if (id.IsEmpty() || _rprims.count(id)) return false;
  std::unique_ptr<Rprim> prim = _renderDelegate.CreateRprim(typeId, id);
  if (!prim) return false;
  _tracker.PrimInserted(PrimKind::Rprim, id, prim->GetInitialDirtyBitsMask());
  _rprims[id] = Entry<Rprim>{typeId, delegate, std::move(prim)};
  std::lock_guard lock(_idsMutex);
  if (_rprimIdsValid) {
    if (_rprimIdsSorted && !_rprimIds.empty() && !(_rprimIds.back() < id)) _rprimIdsSorted = false;
    _rprimIds.push_back(id);
  }
  return true;
}

bool RenderIndex::InsertSprim(const Token& typeId, SceneDelegate* delegate, const PrimPath& id) {
  if (id.IsEmpty() || _sprims.count(id)) return false;
  std::unique_ptr<Sprim> prim = _renderDelegate.CreateSprim(typeId, id);
  if (!prim) return false;
  _tracker.PrimInserted(PrimKind::Sprim, id, prim->GetInitialDirtyBitsMask());
  _sprims[id] = Entry<Sprim>{typeId, delegate, std::move(prim)};
  return true;
}

bool RenderIndex::InsertBprim(const Token& typeId, SceneDelegate* delegate, const PrimPath& id) {
  if (id.IsEmpty() || _bprims.count(id)) return false;
  std::unique_ptr<Bprim> prim = _renderDelegate.CreateBprim(typeId, id);
  if (!prim) return false;
  _tracker.PrimInserted(PrimKind::Bprim, id, prim->GetInitialDirtyBitsMask());
  _bprims[id] = Entry<Bprim>{typeId, delegate, std::move(prim)};
  return true;
}

template <class P>
static void RemoveFrom(std::unordered_map<PrimPath, P>& m, const PrimPath& id, ChangeTracker& tracker, PrimKind kind,
                       RenderParam* param) {
  auto it = m.find(id);
  if (it == m.end()) return;
  it->second.prim->Finalize(param);
  m.erase(it);
  tracker.PrimRemoved(kind, id);
}

void RenderIndex::RemoveRprim(const PrimPath& id) {
  {
    std::lock_guard lock(_idsMutex);
    _rprimIdsValid = false;
  }
  RemoveFrom(_rprims, id, _tracker, PrimKind::Rprim, _renderDelegate.GetRenderParam());
}
void RenderIndex::RemoveSprim(const PrimPath& id) {
  RemoveFrom(_sprims, id, _tracker, PrimKind::Sprim, _renderDelegate.GetRenderParam());
}
void RenderIndex::RemoveBprim(const PrimPath& id) {
  RemoveFrom(_bprims, id, _tracker, PrimKind::Bprim, _renderDelegate.GetRenderParam());
}

void RenderIndex::Clear() {
  RenderParam* param = _renderDelegate.GetRenderParam();
  // Rprims first: they may refer to materials and textures.
  for (auto& [id, e] : _rprims) e.prim->Finalize(param);
  for (auto& [id, e] : _sprims) e.prim->Finalize(param);
  for (auto& [id, e] : _bprims) e.prim->Finalize(param);
  for (auto& [id, e] : _rprims) _tracker.PrimRemoved(PrimKind::Rprim, id);
  for (auto& [id, e] : _sprims) _tracker.PrimRemoved(PrimKind::Sprim, id);
  for (auto& [id, e] : _bprims) _tracker.PrimRemoved(PrimKind::Bprim, id);
  _rprims.clear();
  _sprims.clear();
  _bprims.clear();
  std::lock_guard lock(_idsMutex);
  _rprimIds.clear();
  _rprimIdsValid = true;
  _rprimIdsSorted = true;
}

Rprim* RenderIndex::GetRprim(const PrimPath& id) const {
  auto it = _rprims.find(id);
  return it == _rprims.end() ? nullptr : it->second.prim.get();
}

Sprim* RenderIndex::GetSprim(const Token& typeId, const PrimPath& id) const {
  auto it = _sprims.find(id);
  return it == _sprims.end() || it->second.typeId != typeId ? nullptr : it->second.prim.get();
}

Bprim* RenderIndex::GetBprim(const Token& typeId, const PrimPath& id) const {
  auto it = _bprims.find(id);
  return it == _bprims.end() || it->second.typeId != typeId ? nullptr : it->second.prim.get();
}

Token RenderIndex::GetRprimType(const PrimPath& id) const {
  auto it = _rprims.find(id);
  return it == _rprims.end() ? Token() : it->second.typeId;
}

std::vector<PrimPath> RenderIndex::GetRprimIds() const {
  std::lock_guard lock(_idsMutex);
  if (!_rprimIdsValid) {
    _rprimIds.clear();
    _rprimIds.reserve(_rprims.size());
    for (const auto& [id, e] : _rprims) _rprimIds.push_back(id);
    _rprimIdsValid = true;
    _rprimIdsSorted = false;
  }
  if (!_rprimIdsSorted) {
    PrimPath::Sort(_rprimIds);
    _rprimIdsSorted = true;
  }
  return _rprimIds;
}

std::vector<PrimPath> RenderIndex::GetSprimIds(const Token& typeId) const {
  std::vector<PrimPath> ids;
  for (const auto& [id, e] : _sprims) {
    if (e.typeId == typeId) ids.push_back(id);
  }
  PrimPath::Sort(ids);
  return ids;
}

std::vector<PrimPath> RenderIndex::GetBprimIds(const Token& typeId) const {
  std::vector<PrimPath> ids;
  for (const auto& [id, e] : _bprims) {
    if (e.typeId == typeId) ids.push_back(id);
  }
  PrimPath::Sort(ids);
  return ids;
}

SceneDelegate* RenderIndex::GetSceneDelegateFor(const PrimPath& id) const {
  if (auto it = _rprims.find(id); it != _rprims.end()) return it->second.delegate;
  if (auto it = _sprims.find(id); it != _sprims.end()) return it->second.delegate;
  if (auto it = _bprims.find(id); it != _bprims.end()) return it->second.delegate;
  return nullptr;
}

template <class P>
std::size_t RenderIndex::SyncGroup(PrimKind kind, std::unordered_map<PrimPath, Entry<P>>& prims) {
  // Collect serially (the tracker is not thread safe), sync in parallel, clean serially.
  struct Work {
    Entry<P>* entry;
    PrimPath id;
    DirtyBits bits;
  };
  // Any order: prims sync independently (in parallel), so no sorted dirty list is needed.
  // Only the prims marked since the last sync are visited (the tracker's dirty list), so an
  // unchanged frame or a one-prim edit costs nothing per prim of the scene.
  std::vector<Work> work;
  const DirtyBits ignore = kind == PrimKind::Rprim ? DirtyBits(RprimDirtyBits::Varying) : DirtyBits(0);
  for (PrimPath& id : _tracker.TakeDirtyPrims(kind)) {
    auto it = prims.find(id);
    if (it == prims.end()) continue;
    // Varying is the tracker's own hint; prims see only what changed.
    const DirtyBits bits = _tracker.GetDirtyBits(kind, id) & ~ignore;
    if (bits) work.push_back({&it->second, std::move(id), bits});
  }
  RenderParam* param = _renderDelegate.GetRenderParam();
  tbb::parallel_for(std::size_t(0), work.size(), [&](std::size_t i) {
    Work& w = work[i];
    w.entry->prim->IncrementSyncCount();
    w.entry->prim->Sync(w.entry->delegate, param, &w.bits);
  });
  for (const Work& w : work) {
    // Bits a prim left set stay dirty only if it asked (custom bits); scene bits are consumed.
    _tracker.MarkClean(kind, w.id, w.bits & ~RprimDirtyBits::AllSceneDirtyBits);
  }
  return work.size();
}

std::size_t RenderIndex::SyncAll() {
  if (_settingsVersion != 0 && _settingsVersion != _renderDelegate.GetRenderSettingsVersion()) {
    _tracker.MarkAllRprimsDirty(RprimDirtyBits::DirtyDisplayStyle);
  }
  _settingsVersion = _renderDelegate.GetRenderSettingsVersion();
  std::size_t n = 0;
  n += SyncGroup(PrimKind::Bprim, _bprims);
  n += SyncGroup(PrimKind::Sprim, _sprims);
  n += SyncGroup(PrimKind::Rprim, _rprims);
  return n;
}

}  // namespace hdgltf

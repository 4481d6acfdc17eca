#include "hdgltf/schema/changeTracker.h"

#include <algorithm>

namespace hdgltf {

std::string RprimDirtyBits::ToString(DirtyBits bits) {
  struct Named {
    DirtyBits bit;
    const char* name;
  };
  static const Named kNames[] = {
      {InitRepr, "InitRepr"}, {Varying, "Varying"}, {DirtyPrimID, "DirtyPrimID"}, {DirtyExtent, "DirtyExtent"},
      {DirtyDisplayStyle, "DirtyDisplayStyle"}, {DirtyPoints, "DirtyPoints"}, {DirtyPrimvar, "DirtyPrimvar"},
      {DirtyMaterialId, "DirtyMaterialId"}, {DirtyTopology, "DirtyTopology"}, {DirtyTransform, "DirtyTransform"},
      {DirtyVisibility, "DirtyVisibility"}, {DirtyNormals, "DirtyNormals"}, {DirtyDoubleSided, "DirtyDoubleSided"},
      {DirtyCullStyle, "DirtyCullStyle"}, {DirtySubdivTags, "DirtySubdivTags"}, {DirtyWidths, "DirtyWidths"},
      {DirtyInstancer, "DirtyInstancer"}, {DirtyInstanceIndex, "DirtyInstanceIndex"}, {DirtyRepr, "DirtyRepr"},
      {DirtyRenderTag, "DirtyRenderTag"}, {DirtyComputationPrimvarDesc, "DirtyComputationPrimvarDesc"},
      {DirtyCategories, "DirtyCategories"}, {DirtyVolumeField, "DirtyVolumeField"},
  };
  if (bits == Clean) return "Clean";
  std::string s;
  DirtyBits rest = bits;
  for (const auto& n : kNames) {
    if (bits & n.bit) {
      if (!s.empty()) s += "|";
      s += n.name;
      rest &= ~n.bit;
    }
  }
  if (rest) {
    if (!s.empty()) s += "|";
    s += "Custom(" + std::to_string(rest) + ")";
  }
  return s;
}

std::unordered_map<PrimPath, ChangeTracker::Entry>& ChangeTracker::MapFor(PrimKind kind) {
  return kind == PrimKind::Rprim ? _rprims : kind == PrimKind::Sprim ? _sprims : _bprims;
}
const std::unordered_map<PrimPath, ChangeTracker::Entry>& ChangeTracker::MapFor(PrimKind kind) const {
  return kind == PrimKind::Rprim ? _rprims : kind == PrimKind::Sprim ? _sprims : _bprims;
}

void ChangeTracker::List(PrimKind kind, const PrimPath& id, Entry& e) {
  if (e.listed) return;
  e.listed = true;
  ListFor(kind).push_back(id);
}

void ChangeTracker::PrimInserted(PrimKind kind, const PrimPath& id, DirtyBits initialBits) {
  Entry& e = MapFor(kind)[id];
  e.bits = initialBits;
  ++e.version;
  ++_sceneStateVersion;
  if (initialBits) List(kind, id, e);
}

void ChangeTracker::PrimRemoved(PrimKind kind, const PrimPath& id) {
  MapFor(kind).erase(id);
  ++_sceneStateVersion;
}

void ChangeTracker::MarkDirty(PrimKind kind, const PrimPath& id, DirtyBits bits) {
  auto& m = MapFor(kind);
  auto it = m.find(id);
  if (it == m.end() || bits == 0) return;
  it->second.bits |= bits;
  ++it->second.version;
  ++_sceneStateVersion;
  List(kind, id, it->second);
}

void ChangeTracker::MarkRprimDirty(const PrimPath& id, DirtyBits bits) { MarkDirty(PrimKind::Rprim, id, bits); }
void ChangeTracker::MarkSprimDirty(const PrimPath& id, DirtyBits bits) { MarkDirty(PrimKind::Sprim, id, bits); }
void ChangeTracker::MarkBprimDirty(const PrimPath& id, DirtyBits bits) { MarkDirty(PrimKind::Bprim, id, bits); }

void ChangeTracker::MarkAllRprimsDirty(DirtyBits bits) {
  for (auto& [id, e] : _rprims) {
    e.bits |= bits;
    ++e.version;
    if (bits) List(PrimKind::Rprim, id, e);
  }
  ++_sceneStateVersion;
}

DirtyBits ChangeTracker::GetDirtyBits(PrimKind kind, const PrimPath& id) const {
  const auto& m = MapFor(kind);
  auto it = m.find(id);
  return it == m.end() ? 0 : it->second.bits;
}

void ChangeTracker::MarkClean(PrimKind kind, const PrimPath& id, DirtyBits remaining) {
  auto& m = MapFor(kind);
  auto it = m.find(id);
  if (it == m.end()) return;
  // Hydra keeps Varying set on prims that changed, as a hint for the next frame.
  const DirtyBits varying = it->second.bits ? DirtyBits(RprimDirtyBits::Varying) : DirtyBits(0);
  it->second.bits = (kind == PrimKind::Rprim ? varying : 0) | (remaining & ~RprimDirtyBits::Varying);
  if (remaining & ~RprimDirtyBits::Varying) List(kind, id, it->second);
}

std::uint64_t ChangeTracker::GetVersion(PrimKind kind, const PrimPath& id) const {
  const auto& m = MapFor(kind);
  auto it = m.find(id);
  return it == m.end() ? 0 : it->second.version;
}

std::vector<PrimPath> ChangeTracker::GetDirtyPrims(PrimKind kind) const {
  std::vector<PrimPath> out;
  const DirtyBits ignore = kind == PrimKind::Rprim ? DirtyBits(RprimDirtyBits::Varying) : DirtyBits(0);
  const auto& m = MapFor(kind);
  // Every dirty prim is listed (marking lists it; only a take unlists it, and a take
  // returns every dirty prim it unlists).
  for (const PrimPath& id : _dirtyLists[int(kind)]) {
    auto it = m.find(id);
    if (it != m.end() && it->second.listed && (it->second.bits & ~ignore)) out.push_back(id);
  }
  PrimPath::Sort(out);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<PrimPath> ChangeTracker::TakeDirtyPrims(PrimKind kind) {
  std::vector<PrimPath> listed;
  listed.swap(ListFor(kind));
  const DirtyBits ignore = kind == PrimKind::Rprim ? DirtyBits(RprimDirtyBits::Varying) : DirtyBits(0);
  auto& m = MapFor(kind);
  std::vector<PrimPath> out;
  out.reserve(listed.size());
  for (PrimPath& id : listed) {
    auto it = m.find(id);
    if (it == m.end() || !it->second.listed) continue;  // removed, or a second listing of one id
    it->second.listed = false;
    if (it->second.bits & ~ignore) out.push_back(std::move(id));
  }
  return out;
}

}  // namespace hdgltf

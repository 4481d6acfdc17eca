#include "subdivision.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>

#include <glm/geometric.hpp>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>

namespace hdgltf::osd {
using namespace OpenSubdiv;

struct SubdivisionCache::Entry {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  std::unique_ptr<const Far::StencilTable> vertexStencils;
  std::unique_ptr<const Far::StencilTable> fvarStencils;
  int level = 0;
};

namespace {

// Primvar element types for OpenSubdiv's templated interpolation (Clear + AddWithWeight).
template <int N>
struct Elem {
  float v[N];
  void Clear(void* = nullptr) {
    for (float& x : v) x = 0.0f;
  }
  void AddWithWeight(const Elem& src, float w) {
    for (int i = 0; i < N; ++i) v[i] += w * src.v[i];
  }
  void AddWithWeight(const Elem& src, float w, float, float) { AddWithWeight(src, w); }
};
using E3 = Elem<3>;

std::uint64_t Mix(std::uint64_t h, std::uint64_t v) { return (h ^ v) * 1099511628211ull; }

Sdc::SchemeType SchemeOf(SubdivisionScheme s) {
  switch (s) {
    case SubdivisionScheme::Loop: return Sdc::SCHEME_LOOP;
    case SubdivisionScheme::Bilinear: return Sdc::SCHEME_BILINEAR;
    default: return Sdc::SCHEME_CATMARK;
  }
}

Sdc::Options OptionsOf(const SubdivTags& t) {
  Sdc::Options o;
  using VB = SubdivTags::VertexBoundary;
  o.SetVtxBoundaryInterpolation(t.vertexInterpolation == VB::None       ? Sdc::Options::VTX_BOUNDARY_NONE
                                : t.vertexInterpolation == VB::EdgeOnly ? Sdc::Options::VTX_BOUNDARY_EDGE_ONLY
                                                                        : Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using FB = SubdivTags::FaceVaryingBoundary;
  Sdc::Options::FVarLinearInterpolation fv = Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1;
  switch (t.faceVaryingInterpolation) {
    case FB::None: fv = Sdc::Options::FVAR_LINEAR_NONE; break;
    case FB::CornersOnly: fv = Sdc::Options::FVAR_LINEAR_CORNERS_ONLY; break;
    case FB::CornersPlus1: fv = Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1; break;
    case FB::CornersPlus2: fv = Sdc::Options::FVAR_LINEAR_CORNERS_PLUS2; break;
    case FB::Boundaries: fv = Sdc::Options::FVAR_LINEAR_BOUNDARIES; break;
    case FB::All: fv = Sdc::Options::FVAR_LINEAR_ALL; break;
  }
  o.SetFVarLinearInterpolation(fv);
  return o;
}

bool Finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

std::uint64_t SubdivisionCache::GetRefinerBuildCount() const {
  std::lock_guard lock(_mutex);
  return _builds;
}

std::size_t SubdivisionCache::GetEntryCount() const {
  std::lock_guard lock(_mutex);
  return _entries.size();
}

Expected<std::shared_ptr<const SubdivisionCache::Entry>> SubdivisionCache::Get(const MeshTopology& welded,
                                                                               int originalVertexCount,
                                                                               const std::vector<int>& fvarIndices, int level) {
  std::uint64_t key = welded.ComputeHash();
  key = Mix(key, std::uint64_t(level));
  key = Mix(key, std::uint64_t(originalVertexCount));
  for (int i : fvarIndices) key = Mix(key, std::uint64_t(std::uint32_t(i)));
  {
    std::lock_guard lock(_mutex);
    if (auto it = _entries.find(key); it != _entries.end()) return it->second;
  }
  // Build outside the lock: refinement is the expensive part and other prims may proceed.
  int weldedCount = 0;
  for (int i : welded.faceVertexIndices) weldedCount = std::max(weldedCount, i + 1);
  if (welded.scheme == SubdivisionScheme::Loop) {
    for (int n : welded.faceVertexCounts) {
      if (n != 3) return MakeError(ErrorCode::Unsupported, "Loop subdivision needs triangles only");
    }
  }
  // Crease chains -> vertex pairs with one weight per edge.
  const SubdivTags& tags = welded.subdivTags;
  std::vector<int> creasePairs;
  std::vector<float> creaseWeights;
  std::size_t at = 0;
  for (std::size_t c = 0; c < tags.creaseLengths.size(); ++c) {
    const int len = tags.creaseLengths[c];
    for (int k = 0; k + 1 < len && at + k + 1 < tags.creaseIndices.size(); ++k) {
      creasePairs.push_back(tags.creaseIndices[at + k]);
      creasePairs.push_back(tags.creaseIndices[at + k + 1]);
      const bool perChain = tags.creaseWeights.size() == tags.creaseLengths.size();
      const std::size_t wi = perChain ? c : creaseWeights.size();
      creaseWeights.push_back(wi < tags.creaseWeights.size() ? tags.creaseWeights[wi] : 10.0f);
    }
    at += std::size_t(std::max(len, 0));
  }
  Far::TopologyDescriptor desc;
  desc.numVertices = weldedCount;
  desc.numFaces = int(welded.faceVertexCounts.size());
  desc.numVertsPerFace = welded.faceVertexCounts.data();
  desc.vertIndicesPerFace = welded.faceVertexIndices.data();
  desc.numCreases = int(creaseWeights.size());
  desc.creaseVertexIndexPairs = creasePairs.data();
  desc.creaseWeights = creaseWeights.data();
  desc.numCorners = int(std::min(tags.cornerIndices.size(), tags.cornerWeights.size()));
  desc.cornerVertexIndices = tags.cornerIndices.data();
  desc.cornerWeights = tags.cornerWeights.data();
  desc.numHoles = int(welded.holeIndices.size());
  desc.holeIndices = welded.holeIndices.data();
  Far::TopologyDescriptor::FVarChannel channel;
  channel.numValues = originalVertexCount;
  channel.valueIndices = fvarIndices.data();
  desc.numFVarChannels = 1;
  desc.fvarChannels = &channel;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  auto entry = std::make_shared<Entry>();
  entry->level = level;
  entry->refiner.reset(Factory::Create(desc, Factory::Options(SchemeOf(welded.scheme), OptionsOf(tags))));
  if (!entry->refiner) return MakeError(ErrorCode::Unsupported, "OpenSubdiv cannot build this topology");
  Far::TopologyRefiner::UniformOptions uniform(level);
  uniform.fullTopologyInLastLevel = true;
  entry->refiner->RefineUniform(uniform);
  Far::StencilTableFactory::Options so;
  so.generateIntermediateLevels = false;
  so.generateOffsets = true;
  so.interpolationMode = Far::StencilTableFactory::INTERPOLATE_VERTEX;
  entry->vertexStencils.reset(Far::StencilTableFactory::Create(*entry->refiner, so));
  so.interpolationMode = Far::StencilTableFactory::INTERPOLATE_FACE_VARYING;
  so.fvarChannel = 0;
  entry->fvarStencils.reset(Far::StencilTableFactory::Create(*entry->refiner, so));
  if (!entry->vertexStencils || !entry->fvarStencils) return MakeError(ErrorCode::Unsupported, "OpenSubdiv built no stencils");
  std::lock_guard lock(_mutex);
  auto [it, inserted] = _entries.emplace(key, entry);
  if (inserted) ++_builds;
  return std::shared_ptr<const Entry>(it->second);
}

Expected<SubdivResult> Refine(const SubdivInput& in, SubdivisionCache& cache) {
  const std::size_t n = in.points.size();
  if (in.level < 1 || in.level > 8) return MakeError(ErrorCode::InvalidValue, "refine level must be 1..8");
  if (in.topology.scheme == SubdivisionScheme::None) return MakeError(ErrorCode::InvalidValue, "mesh has no subdivision scheme");
  if (auto ok = in.topology.Validate(n); !ok) return ok.error();
  for (std::size_t i = 0; i < n; ++i) {
    if (!Finite(in.points[i])) return MakeError(ErrorCode::InvalidValue, "non-finite point " + std::to_string(i));
  }
  // Weld positions that glTF split at UV seams (exact equality): the surface stays closed,
  // and the original vertices become the face-varying values.
  std::map<std::array<std::uint32_t, 3>, int> weldIndex;
  std::vector<int> weld(n);
  std::vector<glm::vec3> welded;
  for (std::size_t i = 0; i < n; ++i) {
    std::array<std::uint32_t, 3> key;
    std::memcpy(key.data(), &in.points[i], 12);
    auto [it, inserted] = weldIndex.emplace(key, int(welded.size()));
    if (inserted) welded.push_back(in.points[i]);
    weld[i] = it->second;
  }
  MeshTopology topo = in.topology;
  std::vector<int> fvar = topo.faceVertexIndices;  // original vertex per face corner
  for (int& v : topo.faceVertexIndices) v = weld[std::size_t(v)];
  auto remap = [&](std::vector<int>& idx) {
    for (int& v : idx) v = (v >= 0 && std::size_t(v) < n) ? weld[std::size_t(v)] : 0;
  };
  remap(topo.subdivTags.creaseIndices);
  remap(topo.subdivTags.cornerIndices);
  auto entry = cache.Get(topo, int(n), fvar, in.level);
  if (!entry) return entry.error();
  const SubdivisionCache::Entry& e = **entry;

  SubdivResult r;
  r.level = in.level;
  // Vertex data through the stencils (a change of points reuses them: no refiner rebuild).
  std::vector<E3> src(welded.size()), fine(std::size_t(e.vertexStencils->GetNumStencils()));
  for (std::size_t i = 0; i < welded.size(); ++i) std::memcpy(src[i].v, &welded[i], 12);
  e.vertexStencils->UpdateValues(src.data(), fine.data());
  // Limit positions and tangents at the refined vertices.
  std::vector<E3> limit(fine.size()), du(fine.size()), dv(fine.size());
  {
    E3* finePtr = fine.data();
    E3* limitPtr = limit.data();
    E3* duPtr = du.data();
    E3* dvPtr = dv.data();
    Far::PrimvarRefiner(*e.refiner).Limit(finePtr, limitPtr, duPtr, dvPtr);
  }

  const Far::TopologyLevel& last = e.refiner->GetLevel(in.level);
  const int fineValues = last.GetNumFVarValues(0);
  r.points.assign(std::size_t(fineValues), glm::vec3(0.0f));
  r.limitPoints.assign(std::size_t(fineValues), glm::vec3(0.0f));
  r.normals.assign(std::size_t(fineValues), glm::vec3(0.0f));
  std::vector<glm::vec3> vertexNormal(fine.size());
  std::vector<glm::vec3> faceSum(fine.size(), glm::vec3(0.0f));
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const auto verts = last.GetFaceVertices(f);
    const auto values = last.GetFaceFVarValues(f, 0);
    // Triangle fan of each refined face (quads for Catmull-Clark, triangles for Loop).
    for (int k = 1; k + 1 < verts.size(); ++k) {
      r.triangles.insert(r.triangles.end(), {std::uint32_t(values[0]), std::uint32_t(values[k]), std::uint32_t(values[k + 1])});
      const glm::vec3 a(fine[verts[0]].v[0], fine[verts[0]].v[1], fine[verts[0]].v[2]);
      const glm::vec3 b(fine[verts[k]].v[0], fine[verts[k]].v[1], fine[verts[k]].v[2]);
      const glm::vec3 c(fine[verts[k + 1]].v[0], fine[verts[k + 1]].v[1], fine[verts[k + 1]].v[2]);
      const glm::vec3 fn = glm::cross(b - a, c - a);
      for (int q : {0, k, k + 1}) faceSum[std::size_t(verts[q])] += fn;
    }
    for (int k = 0; k < verts.size(); ++k) {
      const std::size_t vtx = std::size_t(verts[k]), val = std::size_t(values[k]);
      r.points[val] = glm::vec3(fine[vtx].v[0], fine[vtx].v[1], fine[vtx].v[2]);
      r.limitPoints[val] = glm::vec3(limit[vtx].v[0], limit[vtx].v[1], limit[vtx].v[2]);
    }
  }
  // Limit normals, oriented like the faces; degenerate tangents fall back to face normals.
  for (std::size_t v = 0; v < fine.size(); ++v) {
    glm::vec3 nrm = glm::cross(glm::vec3(du[v].v[0], du[v].v[1], du[v].v[2]), glm::vec3(dv[v].v[0], dv[v].v[1], dv[v].v[2]));
    const float len = glm::length(nrm);
    const float faceLen = glm::length(faceSum[v]);
    if (!(len > 1e-20f) || !std::isfinite(len)) nrm = faceLen > 0.0f ? faceSum[v] / faceLen : glm::vec3(0, 1, 0);
    else nrm /= len;
    if (glm::dot(nrm, faceSum[v]) < 0.0f) nrm = -nrm;
    vertexNormal[v] = nrm;
  }
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const auto verts = last.GetFaceVertices(f);
    const auto values = last.GetFaceFVarValues(f, 0);
    for (int k = 0; k < verts.size(); ++k) r.normals[std::size_t(values[k])] = vertexNormal[std::size_t(verts[k])];
  }
  // Face-varying data (UV sets, colors) through the face-varying stencils.
  auto fvInterp = [&](const float* data, int comps, std::vector<float>& out) {
    out.assign(std::size_t(fineValues) * comps, 0.0f);
    if (comps == 2) {
      std::vector<Elem<2>> s(n), d(std::size_t(e.fvarStencils->GetNumStencils()));
      std::memcpy(s.data(), data, n * 8);
      e.fvarStencils->UpdateValues(s.data(), d.data());
      std::memcpy(out.data(), d.data(), std::min(out.size(), d.size() * 2) * 4);
    } else {
      std::vector<Elem<4>> s(n), d(std::size_t(e.fvarStencils->GetNumStencils()));
      std::memcpy(s.data(), data, n * 16);
      e.fvarStencils->UpdateValues(s.data(), d.data());
      std::memcpy(out.data(), d.data(), std::min(out.size(), d.size() * 4) * 4);
    }
  };
  std::vector<float> tmp;
  for (const auto& st : in.st) {
    if (st.size() != n) continue;
    fvInterp(&st.data()->x, 2, tmp);
    std::vector<glm::vec2> out{std::size_t(fineValues), glm::vec2(0.0f)};
    std::memcpy(out.data(), tmp.data(), out.size() * 8);
    r.st.push_back(std::move(out));
  }
  if (in.color0.size() == n) {
    fvInterp(&in.color0.data()->x, 4, tmp);
    r.color0.resize(std::size_t(fineValues));
    std::memcpy(r.color0.data(), tmp.data(), r.color0.size() * 16);
  }
  return r;
}

LimitError MeasureLimitError(const SubdivResult& r) {
  LimitError e;
  if (r.points.empty()) return e;
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : r.limitPoints) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double diag = std::max(1e-30, double(glm::length(hi - lo)));
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    const double d = double(glm::length(r.points[i] - r.limitPoints[i])) / diag;
    e.maxDistance = std::max(e.maxDistance, d);
    e.meanDistance += d;
  }
  e.meanDistance /= double(r.points.size());
  std::size_t count = 0;
  for (std::size_t t = 0; t + 2 < r.triangles.size(); t += 3) {
    const glm::vec3 a = r.points[r.triangles[t]], b = r.points[r.triangles[t + 1]], c = r.points[r.triangles[t + 2]];
    const glm::vec3 fn = glm::cross(b - a, c - a);
    const float len = glm::length(fn);
    if (!(len > 0.0f)) continue;  // zero-area triangles have no normal to compare
    for (int k = 0; k < 3; ++k) {
      const double cosA = std::clamp(double(glm::dot(fn / len, r.normals[r.triangles[t + k]])), -1.0, 1.0);
      const double deg = std::acos(cosA) * 57.29577951308232;
      e.maxNormalDegrees = std::max(e.maxNormalDegrees, deg);
      e.meanNormalDegrees += deg;
      ++count;
    }
  }
  if (count) e.meanNormalDegrees /= double(count);
  return e;
}

}  // namespace hdgltf::osd

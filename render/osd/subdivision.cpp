#include "subdivision.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/bfr/tessellation.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/stencilTable.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>

namespace hdgltf::osd {
using namespace OpenSubdiv;

struct SubdivisionCache::Entry {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  // The float factory is used directly: Far::StencilTableFactory::Create downcasts its result
  // (undefined behaviour UBSan reports), the real-typed tables need no cast.
  std::unique_ptr<const Far::StencilTableReal<float>> vertexStencils;
  std::unique_ptr<const Far::StencilTableReal<float>> fvarStencils;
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

// dP/du made orthogonal to the normal; any perpendicular when it degenerates (poles).
glm::vec3 OrthoTangent(const glm::vec3& du, const glm::vec3& n) {
  glm::vec3 t = du - n * glm::dot(n, du);
  float len = glm::length(t);
  if (!(len > 1e-20f) || !std::isfinite(len)) {
    t = std::abs(n.x) < 0.9f ? glm::cross(n, glm::vec3(1, 0, 0)) : glm::cross(n, glm::vec3(0, 1, 0));
    len = glm::length(t);
  }
  return len > 0.0f ? t / len : glm::vec3(1, 0, 0);
}

}  // namespace

std::uint64_t SubdivisionCache::GetRefinerBuildCount() const {
  std::lock_guard lock(_mutex);
  return _builds;
}

std::size_t SubdivisionCache::GetEntryCount() const {
  std::lock_guard lock(_mutex);
  return _entries.size();
}

void SubdivisionCache::Clear() {
  std::lock_guard lock(_mutex);
  _entries.clear();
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
  if (level > 0) {
    Far::TopologyRefiner::UniformOptions uniform(level);
    uniform.fullTopologyInLastLevel = true;
    entry->refiner->RefineUniform(uniform);
    Far::StencilTableFactory::Options so;
    so.generateIntermediateLevels = false;
    so.generateOffsets = true;
    so.interpolationMode = Far::StencilTableFactory::INTERPOLATE_VERTEX;
    entry->vertexStencils.reset(Far::StencilTableFactoryReal<float>::Create(*entry->refiner, so));
    so.interpolationMode = Far::StencilTableFactory::INTERPOLATE_FACE_VARYING;
    so.fvarChannel = 0;
    entry->fvarStencils.reset(Far::StencilTableFactoryReal<float>::Create(*entry->refiner, so));
    if (!entry->vertexStencils || !entry->fvarStencils) return MakeError(ErrorCode::Unsupported, "OpenSubdiv built no stencils");
  }  // level 0: the unrefined base, for limit evaluation with Bfr
  std::lock_guard lock(_mutex);
  auto [it, inserted] = _entries.emplace(key, entry);
  if (inserted) ++_builds;
  return std::shared_ptr<const Entry>(it->second);
}

namespace {
// The control mesh with positions welded (glTF splits them at UV seams): welded topology,
// the original vertex per face corner (the face-varying channel), and the welded points.
struct Welded {
  MeshTopology topology;
  std::vector<int> fvar;
  std::vector<glm::vec3> points;
};

Expected<Welded> Weld(const SubdivInput& in) {
  const std::size_t n = in.points.size();
  if (in.topology.scheme == SubdivisionScheme::None) return MakeError(ErrorCode::InvalidValue, "mesh has no subdivision scheme");
  if (auto ok = in.topology.Validate(n); !ok) return ok.error();
  for (std::size_t i = 0; i < n; ++i) {
    if (!Finite(in.points[i])) return MakeError(ErrorCode::InvalidValue, "non-finite point " + std::to_string(i));
  }
  Welded w;
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& k) const {
      return std::size_t(k[0]) * 73856093u ^ std::size_t(k[1]) * 19349663u ^ std::size_t(k[2]) * 83492791u;
    }
  };
  std::unordered_map<std::array<std::uint32_t, 3>, int, KeyHash> weldIndex;
  weldIndex.reserve(n);
  std::vector<int> weld(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<std::uint32_t, 3> key;
    std::memcpy(key.data(), &in.points[i], 12);
    auto [it, inserted] = weldIndex.emplace(key, int(w.points.size()));
    if (inserted) w.points.push_back(in.points[i]);
    weld[i] = it->second;
  }
  w.topology = in.topology;
  w.fvar = w.topology.faceVertexIndices;  // original vertex per face corner
  for (int& v : w.topology.faceVertexIndices) v = weld[std::size_t(v)];
  auto remap = [&](std::vector<int>& idx) {
    for (int& v : idx) v = (v >= 0 && std::size_t(v) < n) ? weld[std::size_t(v)] : 0;
  };
  remap(w.topology.subdivTags.creaseIndices);
  remap(w.topology.subdivTags.cornerIndices);
  return w;
}

bool AllQuads(const MeshTopology& t) {
  return t.scheme == SubdivisionScheme::CatmullClark &&
         std::all_of(t.faceVertexCounts.begin(), t.faceVertexCounts.end(), [](int c) { return c == 4; });
}
}  // namespace

Expected<SubdivResult> Refine(const SubdivInput& in, SubdivisionCache& cache) {
  const std::size_t n = in.points.size();
  if (in.level < 1 || in.level > 8) return MakeError(ErrorCode::InvalidValue, "refine level must be 1..8");
  auto weldedOr = Weld(in);
  if (!weldedOr) return weldedOr.error();
  const std::vector<glm::vec3>& welded = weldedOr->points;
  auto entry = cache.Get(weldedOr->topology, int(n), weldedOr->fvar, in.level);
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
  r.tangents.assign(std::size_t(fineValues), glm::vec4(1, 0, 0, 1));
  std::vector<glm::vec3> vertexNormal(fine.size());
  std::vector<glm::vec4> vertexTangent(fine.size());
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
  // Parameters of the refined faces within their base faces (all-quad Catmull-Clark), from
  // the parent relations: a corner's child vertex keeps the corner's parameter, an edge's
  // child vertex sits at the edge's middle, a face's at its center.
  if (in.computeParams && AllQuads(in.topology)) {
    struct Rect {
      int face;
      std::vector<glm::vec2> c;  // parameter of each face corner, in face-vertex order
    };
    std::vector<Rect> rects;
    const Far::TopologyLevel& base = e.refiner->GetLevel(0);
    for (int f = 0; f < base.GetNumFaces(); ++f) rects.push_back({f, {{0, 0}, {1, 0}, {1, 1}, {0, 1}}});
    for (int l = 1; l <= in.level; ++l) {
      const Far::TopologyLevel& parent = e.refiner->GetLevel(l - 1);
      const Far::TopologyLevel& child = e.refiner->GetLevel(l);
      std::vector<Rect> next(std::size_t(child.GetNumFaces()));
      std::map<int, glm::vec2> local;
      for (int p = 0; p < parent.GetNumFaces(); ++p) {
        const Rect& pr = rects[std::size_t(p)];
        const auto verts = parent.GetFaceVertices(p);
        const auto edges = parent.GetFaceEdges(p);
        local.clear();
        glm::vec2 center(0.0f);
        for (int k = 0; k < verts.size(); ++k) {
          local[parent.GetVertexChildVertex(verts[k])] = pr.c[std::size_t(k)];
          center += pr.c[std::size_t(k)];
          // Edge k joins corners k and k+1 (OpenSubdiv's face-edge order).
          local[parent.GetEdgeChildVertex(edges[k])] = (pr.c[std::size_t(k)] + pr.c[std::size_t((k + 1) % verts.size())]) * 0.5f;
        }
        local[parent.GetFaceChildVertex(p)] = center / float(verts.size());
        for (int kid : parent.GetFaceChildFaces(p)) {
          Rect& cr = next[std::size_t(kid)];
          cr.face = pr.face;
          for (int v : child.GetFaceVertices(kid)) cr.c.push_back(local[v]);
        }
      }
      rects.swap(next);
    }
    for (int f = 0; f < last.GetNumFaces(); ++f) {
      const Rect& rc = rects[std::size_t(f)];
      for (std::size_t k = 1; k + 1 < rc.c.size(); ++k) {
        for (std::size_t q : {std::size_t(0), k, k + 1}) r.cornerParams.push_back({rc.face, rc.c[q].x, rc.c[q].y});
      }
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
    vertexTangent[v] = glm::vec4(OrthoTangent(glm::vec3(du[v].v[0], du[v].v[1], du[v].v[2]), nrm), 1.0f);
  }
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const auto verts = last.GetFaceVertices(f);
    const auto values = last.GetFaceFVarValues(f, 0);
    for (int k = 0; k < verts.size(); ++k) {
      r.normals[std::size_t(values[k])] = vertexNormal[std::size_t(verts[k])];
      r.tangents[std::size_t(values[k])] = vertexTangent[std::size_t(verts[k])];
    }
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

namespace {
using PD = Bfr::Surface<float>::PointDescriptor;
}  // namespace

Expected<SubdivResult> RefineAdaptive(const SubdivInput& in, SubdivisionCache& cache) {
  const std::size_t n = in.points.size();
  if (in.level < 0 || in.level > 8) return MakeError(ErrorCode::InvalidValue, "refine level must be 0..8");
  auto w = Weld(in);
  if (!w) return w.error();
  auto entry = cache.Get(w->topology, int(n), w->fvar, 0);
  if (!entry) return entry.error();
  Bfr::RefinerSurfaceFactory<> factory(*(*entry)->refiner);
  Bfr::Surface<float> surface, fvSurface;
  SubdivResult r;
  r.level = in.level;
  r.adaptive = true;
  r.st.resize(in.st.size());
  const int rate = 1 << in.level;
  std::vector<float> patch, fvPatch, coords, uvPatch;
  std::vector<int> facets;
  const int faces = int(w->topology.faceVertexCounts.size());
  for (int f = 0; f < faces; ++f) {
    if (!factory.InitVertexSurface(f, &surface)) continue;  // holes have no surface
    const bool fv = factory.InitFaceVaryingSurface(f, &fvSurface, 0);  // channel 0: the original vertices
    patch.resize(std::size_t(surface.GetNumPatchPoints()) * 3);
    surface.PreparePatchPoints(&w->points[0].x, PD(3), patch.data(), PD(3));
    Bfr::Tessellation tess(surface.GetParameterization(), rate);
    coords.resize(std::size_t(tess.GetNumCoords()) * 2);
    tess.GetCoords(coords.data());
    facets.resize(std::size_t(tess.GetNumFacets()) * std::size_t(tess.GetFacetSize()));
    tess.GetFacets(facets.data());
    const std::uint32_t base = std::uint32_t(r.points.size());
    for (int c = 0; c < tess.GetNumCoords(); ++c) {
      float P[3], Du[3], Dv[3];
      surface.Evaluate(&coords[std::size_t(c) * 2], patch.data(), PD(3), P, Du, Dv);
      const glm::vec3 p(P[0], P[1], P[2]);
      glm::vec3 nrm = glm::cross(glm::vec3(Du[0], Du[1], Du[2]), glm::vec3(Dv[0], Dv[1], Dv[2]));
      const float len = glm::length(nrm);
      nrm = len > 1e-20f && std::isfinite(len) ? nrm / len : glm::vec3(0, 0, 0);
      r.points.push_back(p);
      r.limitPoints.push_back(p);
      r.normals.push_back(nrm);
      r.tangents.push_back(glm::vec4(OrthoTangent(glm::vec3(Du[0], Du[1], Du[2]), nrm), 1.0f));
    }
    // Face-varying data: each UV set and COLOR_0 over the same face-varying surface.
    auto evalFv = [&](const float* values, int comps, auto emit) {
      if (!fv) {
        for (int c = 0; c < tess.GetNumCoords(); ++c) emit(nullptr);
        return;
      }
      uvPatch.resize(std::size_t(fvSurface.GetNumPatchPoints()) * comps);
      fvSurface.PreparePatchPoints(values, PD(comps), uvPatch.data(), PD(comps));
      float out[4];
      for (int c = 0; c < tess.GetNumCoords(); ++c) {
        fvSurface.Evaluate(&coords[std::size_t(c) * 2], uvPatch.data(), PD(comps), out);
        emit(out);
      }
    };
    for (std::size_t k = 0; k < in.st.size(); ++k) {
      if (in.st[k].size() != n) continue;
      evalFv(&in.st[k].data()->x, 2, [&](const float* o) { r.st[k].push_back(o ? glm::vec2(o[0], o[1]) : glm::vec2(0.0f)); });
    }
    if (in.color0.size() == n) {
      evalFv(&in.color0.data()->x, 4, [&](const float* o) { r.color0.push_back(o ? glm::vec4(o[0], o[1], o[2], o[3]) : glm::vec4(1.0f)); });
    }
    const int fs = tess.GetFacetSize();
    for (int t = 0; t < tess.GetNumFacets(); ++t) {
      const int* q = &facets[std::size_t(t) * std::size_t(fs)];
      const int corners = (fs == 4 && q[3] >= 0) ? 4 : 3;
      for (int k = 1; k + 1 < corners; ++k) {
        for (int idx : {q[0], q[k], q[k + 1]}) {
          r.triangles.push_back(base + std::uint32_t(idx));
          if (in.computeParams) r.cornerParams.push_back({f, coords[std::size_t(idx) * 2], coords[std::size_t(idx) * 2 + 1]});
        }
      }
    }
  }
  // Orient normals like the triangles (Bfr's du x dv follows the face winding); fill any
  // degenerate normal from the triangles around it.
  std::vector<glm::vec3> faceSum(r.points.size(), glm::vec3(0.0f));
  for (std::size_t t = 0; t + 2 < r.triangles.size(); t += 3) {
    const glm::vec3 a = r.points[r.triangles[t]], b = r.points[r.triangles[t + 1]], c = r.points[r.triangles[t + 2]];
    const glm::vec3 fn = glm::cross(b - a, c - a);
    for (int k = 0; k < 3; ++k) faceSum[r.triangles[t + std::size_t(k)]] += fn;
  }
  for (std::size_t v = 0; v < r.points.size(); ++v) {
    if (glm::length(r.normals[v]) == 0.0f) {
      const float l = glm::length(faceSum[v]);
      r.normals[v] = l > 0.0f ? faceSum[v] / l : glm::vec3(0, 1, 0);
    } else if (glm::dot(r.normals[v], faceSum[v]) < 0.0f) {
      r.normals[v] = -r.normals[v];
    }
  }
  for (auto& st : r.st) {
    if (st.size() != r.points.size()) st.clear();
  }
  r.st.erase(std::remove_if(r.st.begin(), r.st.end(), [](const auto& v) { return v.empty(); }), r.st.end());
  return r;
}

Expected<LimitError> MeasureSurfaceError(const SubdivInput& in, const SubdivResult& r, SubdivisionCache& cache) {
  if (r.cornerParams.size() != r.triangles.size() || r.triangles.empty()) {
    return MakeError(ErrorCode::Unsupported, "no surface parameters for this result (only all-quad Catmull-Clark meshes or adaptive)");
  }
  auto w = Weld(in);
  if (!w) return w.error();
  auto entry = cache.Get(w->topology, int(in.points.size()), w->fvar, 0);
  if (!entry) return entry.error();
  Bfr::RefinerSurfaceFactory<> factory(*(*entry)->refiner);
  // One surface and patch-point set per base face, made on first use.
  std::map<int, std::pair<Bfr::Surface<float>, std::vector<float>>> surfaces;
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : w->points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double diag = std::max(1e-30, double(glm::length(hi - lo)));
  LimitError e;
  std::size_t samples = 0;
  for (std::size_t t = 0; t + 2 < r.triangles.size(); t += 3) {
    const auto& p0 = r.cornerParams[t];
    const int face = p0.face;
    auto it = surfaces.find(face);
    if (it == surfaces.end()) {
      Bfr::Surface<float> s;
      if (!factory.InitVertexSurface(face, &s)) continue;
      std::vector<float> pp(std::size_t(s.GetNumPatchPoints()) * 3);
      s.PreparePatchPoints(&w->points[0].x, PD(3), pp.data(), PD(3));
      it = surfaces.emplace(face, std::make_pair(s, std::move(pp))).first;
    }
    const float uv[2] = {(r.cornerParams[t].u + r.cornerParams[t + 1].u + r.cornerParams[t + 2].u) / 3.0f,
                         (r.cornerParams[t].v + r.cornerParams[t + 1].v + r.cornerParams[t + 2].v) / 3.0f};
    float P[3], Du[3], Dv[3];
    it->second.first.Evaluate(uv, it->second.second.data(), PD(3), P, Du, Dv);
    const glm::vec3 a = r.points[r.triangles[t]], b = r.points[r.triangles[t + 1]], c = r.points[r.triangles[t + 2]];
    const glm::vec3 centroid = (a + b + c) / 3.0f;
    const double d = double(glm::length(centroid - glm::vec3(P[0], P[1], P[2]))) / diag;
    e.maxDistance = std::max(e.maxDistance, d);
    e.meanDistance += d;
    const glm::vec3 fn = glm::cross(b - a, c - a);
    const glm::vec3 ln = glm::cross(glm::vec3(Du[0], Du[1], Du[2]), glm::vec3(Dv[0], Dv[1], Dv[2]));
    if (glm::length(fn) > 0.0f && glm::length(ln) > 0.0f) {
      const double cosA = std::abs(double(glm::dot(glm::normalize(fn), glm::normalize(ln))));
      const double deg = std::acos(std::min(1.0, cosA)) * 57.29577951308232;
      e.maxNormalDegrees = std::max(e.maxNormalDegrees, deg);
      e.meanNormalDegrees += deg;
    }
    ++samples;
  }
  if (samples) {
    e.meanDistance /= double(samples);
    e.meanNormalDegrees /= double(samples);
  }
  return e;
}

Expected<std::size_t> RefineFloor(const SubdivInput& in) {
  auto w = Weld(in);
  if (!w) return w.error();
  const MeshTopology& t = w->topology;
  Far::TopologyDescriptor desc;
  desc.numVertices = int(w->points.size());
  desc.numFaces = int(t.faceVertexCounts.size());
  desc.numVertsPerFace = t.faceVertexCounts.data();
  desc.vertIndicesPerFace = t.faceVertexIndices.data();
  Far::TopologyDescriptor::FVarChannel channel;
  channel.numValues = int(in.points.size());
  channel.valueIndices = w->fvar.data();
  desc.numFVarChannels = 1;
  desc.fvarChannels = &channel;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(
      Factory::Create(desc, Factory::Options(SchemeOf(t.scheme), OptionsOf(t.subdivTags))));
  if (!refiner) return MakeError(ErrorCode::Unsupported, "OpenSubdiv cannot build this topology");
  Far::TopologyRefiner::UniformOptions uniform(in.level);
  uniform.fullTopologyInLastLevel = true;
  refiner->RefineUniform(uniform);
  Far::StencilTableFactory::Options so;
  so.generateIntermediateLevels = false;
  so.generateOffsets = true;
  std::unique_ptr<const Far::StencilTableReal<float>> vs(Far::StencilTableFactoryReal<float>::Create(*refiner, so));
  so.interpolationMode = Far::StencilTableFactory::INTERPOLATE_FACE_VARYING;
  std::unique_ptr<const Far::StencilTableReal<float>> fs(Far::StencilTableFactoryReal<float>::Create(*refiner, so));
  std::vector<E3> src(w->points.size()), dst(std::size_t(vs->GetNumStencils()));
  for (std::size_t i = 0; i < w->points.size(); ++i) std::memcpy(src[i].v, &w->points[i], 12);
  vs->UpdateValues(src.data(), dst.data());
  // The same outputs as Refine: face-varying data through its stencils, limit tangents.
  for (const auto& st : in.st) {
    if (st.size() != in.points.size()) continue;
    std::vector<Elem<2>> s2(st.size()), d2(std::size_t(fs->GetNumStencils()));
    std::memcpy(s2.data(), st.data(), st.size() * 8);
    fs->UpdateValues(s2.data(), d2.data());
  }
  std::vector<E3> limit(dst.size()), du(dst.size()), dv(dst.size());
  E3* finePtr = dst.data();
  E3* limitPtr = limit.data();
  E3* duPtr = du.data();
  E3* dvPtr = dv.data();
  Far::PrimvarRefiner(*refiner).Limit(finePtr, limitPtr, duPtr, dvPtr);
  return dst.size();
}

}  // namespace hdgltf::osd

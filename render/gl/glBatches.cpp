#include "glBatches.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <iterator>

#include <glm/matrix.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "glRenderDelegate.h"

namespace hdgltf::gl {

glm::dvec3 CellOrigin(const glm::dmat4& xf) {
  const glm::dvec3 t(xf[3]);
  return glm::floor(t / kInstanceCellSize) * kInstanceCellSize;
}

InstanceRecord MakeInstanceRecord(const glm::dmat4& xf, const glm::dvec3& cellOrigin, int primId, int cell) {
  InstanceRecord r{};
  glm::dmat4 local = xf;
  local[3] = glm::dvec4(glm::dvec3(xf[3]) - cellOrigin, xf[3].w);
  for (int c = 0; c < 4; ++c) {
    for (int k = 0; k < 4; ++k) r.model[c * 4 + k] = float(local[c][k]);
  }
  const glm::mat3 n = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(xf))));
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) r.normal[c * 3 + k] = n[c][k];
  }
  r.primId = primId;
  r.cell = cell;
  return r;
}

Range3d TransformedBounds(const Range3d& local, const glm::dmat4& xf) {
  Range3d out;
  if (local.IsEmpty()) return out;
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 p(i & 1 ? local.max.x : local.min.x, i & 2 ? local.max.y : local.min.y, i & 4 ? local.max.z : local.min.z);
    out.Extend(glm::dvec3(xf * glm::dvec4(p, 1.0)));
  }
  return out;
}

bool OutsideFrustum(const Range3d& world, const glm::dmat4& viewProjection) {
  if (world.IsEmpty()) return false;  // unknown extent: drawn
  // All eight corners beyond one clip plane (x, y, z against ±w).
  int outside[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 p(i & 1 ? world.max.x : world.min.x, i & 2 ? world.max.y : world.min.y, i & 4 ? world.max.z : world.min.z);
    const glm::dvec4 c = viewProjection * glm::dvec4(p, 1.0);
    for (int a = 0; a < 3; ++a) {
      outside[2 * a] += c[a] < -c.w;
      outside[2 * a + 1] += c[a] > c.w;
    }
  }
  for (int k : outside) {
    if (k == 8) return true;
  }
  return false;
}

std::size_t CellTable::KeyHash::operator()(const Key& k) const noexcept {
  std::size_t h = std::hash<std::int64_t>()(k.x);
  auto mix = [&](std::int64_t v) { h ^= std::hash<std::int64_t>()(v) + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2); };
  mix(k.y);
  mix(k.z);
  return h;
}

int CellTable::IndexOf(const glm::dvec3& origin) {
  const glm::dvec3 c = glm::floor(origin / kInstanceCellSize + 0.5);  // origin is a multiple of the cell size
  // A translation past 2^62 cells (or not finite) shares one cell: nothing drawn there is
  // precise anyway, and the key stays defined.
  constexpr double kLimit = 4.6e18;
  const bool representable = std::abs(c.x) < kLimit && std::abs(c.y) < kLimit && std::abs(c.z) < kLimit;
  const Key key = representable ? Key{std::int64_t(c.x), std::int64_t(c.y), std::int64_t(c.z)}
                                : Key{INT64_MIN, INT64_MIN, INT64_MIN};
  auto [it, inserted] = _index.emplace(key, int(_origins.size()));
  if (inserted) _origins.push_back(origin);
  return it->second;
}

void CellTable::Clear() {
  _index.clear();
  _origins.clear();
}

bool CellTable::Upload(const glm::dvec3& eye, int unit, int maxTextureSize) {
  const std::size_t n = std::max<std::size_t>(1, _origins.size());
  const std::size_t rows = (n + kCellTextureWidth - 1) / kCellTextureWidth;
  if (rows > std::size_t(std::max(1, maxTextureSize))) return false;
  _offsets.assign(rows * kCellTextureWidth * 4, 0.0f);
  for (std::size_t i = 0; i < _origins.size(); ++i) {
    const glm::vec3 o(_origins[i] - eye);  // double precision, then float
    _offsets[4 * i] = o.x, _offsets[4 * i + 1] = o.y, _offsets[4 * i + 2] = o.z;
  }
  glActiveTexture(GL_TEXTURE0 + GLenum(unit));
  if (!_texture || int(rows) != _rows) {
    GLuint t = 0;
    glGenTextures(1, &t);
    _texture.Reset(t);
    _rows = int(rows);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kCellTextureWidth, _rows, 0, GL_RGBA, GL_FLOAT, _offsets.data());
  } else {
    glBindTexture(GL_TEXTURE_2D, _texture.Get());
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, kCellTextureWidth, _rows, GL_RGBA, GL_FLOAT, _offsets.data());
  }
  glBindSampler(GLuint(unit), 0);  // the texture's own (nearest, one level) state
  return true;
}

namespace {

struct BatchKey {
  const GlGeometry* geometry;
  const GlMaterial* material;
  bool leftHanded, doubleSided;
  bool operator==(const BatchKey& o) const {
    return geometry == o.geometry && material == o.material && leftHanded == o.leftHanded && doubleSided == o.doubleSided;
  }
};
struct BatchKeyHash {
  std::size_t operator()(const BatchKey& k) const noexcept {
    std::size_t h = std::hash<const void*>()(k.geometry);
    auto mix = [&](std::size_t v) { h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2); };
    mix(std::hash<const void*>()(k.material));
    mix(std::size_t(k.leftHanded) * 2 + std::size_t(k.doubleSided));
    return h;
  }
};

// f(i) for every instance i < n, on TBB threads when there are many (f writes slot i only).
template <class F>
void ForEachInstance(std::size_t n, const F& f) {
  if (n < 8192) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) f(i);
  });
}

void UploadRecords(DrawBatch& b, const CellTable& cells) {
  std::vector<InstanceRecord> records(b.transforms.size());
  ForEachInstance(records.size(), [&](std::size_t i) {
    records[i] = MakeInstanceRecord(*b.transforms[i], cells.Origin(b.cells[i]), b.members[i]->_primId, b.cells[i]);
  });
  GLuint buf = 0;
  glGenBuffers(1, &buf);
  b.records.Reset(buf);
  glBindBuffer(GL_ARRAY_BUFFER, buf);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(records.size() * sizeof(InstanceRecord)), records.data(), GL_DYNAMIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

// Orders the instances of `b` by cell (stable: draw order within a cell) and cuts the runs.
void SortByCell(DrawBatch& b) {
  const std::size_t n = b.cells.size();
  if (!std::is_sorted(b.cells.begin(), b.cells.end())) {
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = std::uint32_t(i);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return b.cells[x] < b.cells[y]; });
    std::vector<const glm::dmat4*> transforms(n);
    std::vector<GlMesh*> members(n);
    std::vector<int> cellOf(n);
    for (std::size_t i = 0; i < n; ++i) {
      transforms[i] = b.transforms[order[i]];
      members[i] = b.members[order[i]];
      cellOf[i] = b.cells[order[i]];
    }
    b.transforms = std::move(transforms);
    b.members = std::move(members);
    b.cells = std::move(cellOf);
  }
  std::vector<Range3d> world(n);
  ForEachInstance(n, [&](std::size_t i) { world[i] = TransformedBounds(b.members[i]->_extent, *b.transforms[i]); });
  for (std::size_t i = 0; i < n; ++i) {
    if (b.ranges.empty() || b.cells[i] != b.cells[b.ranges.back().first]) b.ranges.push_back({std::uint32_t(i), 0, {}});
    CellRange& r = b.ranges.back();
    ++r.count;
    r.bound.Extend(world[i]);
    b.bound.Extend(world[i]);
  }
}

}  // namespace

std::vector<DrawBatch> BuildBatches(const std::vector<DrawItem>& draws, CellTable& cells) {
  std::vector<DrawBatch> batches;
  std::unordered_map<BatchKey, std::size_t, BatchKeyHash> index;
  for (const DrawItem& d : draws) {
    const GlGeometry* g = d.mesh->_geometry.get();
    if (!g) continue;
    const BatchKey key{g, d.material, d.leftHanded, d.mesh->_doubleSided};
    auto [it, inserted] = index.emplace(key, batches.size());
    if (inserted) {
      batches.emplace_back();
      DrawBatch& b = batches.back();
      b.mesh = d.mesh;
      b.material = d.material;
      b.geometry = g;
      b.leftHanded = d.leftHanded;
    }
    DrawBatch& b = batches[it->second];
    b.transforms.push_back(d.transform);
    b.members.push_back(d.mesh);
    b.cells.push_back(cells.IndexOf(CellOrigin(*d.transform)));
  }
  for (DrawBatch& b : batches) {
    SortByCell(b);
    UploadRecords(b, cells);
  }
  return batches;
}

void UpdateBatchInstance(DrawBatch& b, std::size_t slot, CellTable& cells) {
  const glm::dmat4& xf = *b.transforms[slot];
  const int cell = cells.IndexOf(CellOrigin(xf));
  b.cells[slot] = cell;
  const InstanceRecord r = MakeInstanceRecord(xf, cells.Origin(cell), b.members[slot]->_primId, cell);
  glBindBuffer(GL_ARRAY_BUFFER, b.records.Get());
  glBufferSubData(GL_ARRAY_BUFFER, GLintptr(slot * sizeof(InstanceRecord)), sizeof(InstanceRecord), &r);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  const Range3d world = TransformedBounds(b.members[slot]->_extent, xf);
  auto range = std::upper_bound(b.ranges.begin(), b.ranges.end(), std::uint32_t(slot),
                                [](std::uint32_t s, const CellRange& c) { return s < c.first; });
  if (range != b.ranges.begin()) std::prev(range)->bound.Extend(world);
  b.bound.Extend(world);
}

}  // namespace hdgltf::gl

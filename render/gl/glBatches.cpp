#include "glBatches.h"

#include <cmath>

#include <glm/matrix.hpp>

#include "glRenderDelegate.h"

namespace hdgltf::gl {

glm::dvec3 CellOrigin(const glm::dmat4& xf) {
  const glm::dvec3 t(xf[3]);
  return glm::floor(t / kInstanceCellSize) * kInstanceCellSize;
}

InstanceRecord MakeInstanceRecord(const glm::dmat4& xf, const glm::dvec3& cellOrigin, int primId) {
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

namespace {

struct BatchKey {
  const GlGeometry* geometry;
  const GlMaterial* material;
  bool leftHanded, doubleSided;
  std::int64_t cell[3];
  bool operator==(const BatchKey& o) const {
    return geometry == o.geometry && material == o.material && leftHanded == o.leftHanded && doubleSided == o.doubleSided &&
           cell[0] == o.cell[0] && cell[1] == o.cell[1] && cell[2] == o.cell[2];
  }
};
struct BatchKeyHash {
  std::size_t operator()(const BatchKey& k) const noexcept {
    std::size_t h = std::hash<const void*>()(k.geometry);
    auto mix = [&](std::size_t v) { h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2); };
    mix(std::hash<const void*>()(k.material));
    mix(std::size_t(k.leftHanded) * 2 + std::size_t(k.doubleSided));
    for (std::int64_t c : k.cell) mix(std::hash<std::int64_t>()(c));
    return h;
  }
};

void UploadRecords(DrawBatch& b) {
  std::vector<InstanceRecord> records;
  records.reserve(b.transforms.size());
  for (std::size_t i = 0; i < b.transforms.size(); ++i) {
    records.push_back(MakeInstanceRecord(*b.transforms[i], b.cellOrigin, b.members[i]->_primId));
  }
  GLuint buf = 0;
  glGenBuffers(1, &buf);
  b.records.Reset(buf);
  glBindBuffer(GL_ARRAY_BUFFER, buf);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(records.size() * sizeof(InstanceRecord)), records.data(), GL_DYNAMIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

}  // namespace

std::vector<DrawBatch> BuildBatches(const std::vector<DrawItem>& draws) {
  std::vector<DrawBatch> batches;
  std::unordered_map<BatchKey, std::size_t, BatchKeyHash> index;
  for (const DrawItem& d : draws) {
    const GlGeometry* g = d.mesh->_geometry.get();
    if (!g) continue;
    const glm::dvec3 origin = CellOrigin(*d.transform);
    const glm::dvec3 cell = origin / kInstanceCellSize;
    const BatchKey key{g, d.material, d.leftHanded, d.mesh->_doubleSided,
                       {std::int64_t(cell.x), std::int64_t(cell.y), std::int64_t(cell.z)}};
    auto [it, inserted] = index.emplace(key, batches.size());
    if (inserted) {
      batches.emplace_back();
      DrawBatch& b = batches.back();
      b.mesh = d.mesh;
      b.material = d.material;
      b.geometry = g;
      b.leftHanded = d.leftHanded;
      b.cellOrigin = origin;
    }
    DrawBatch& b = batches[it->second];
    b.transforms.push_back(d.transform);
    b.members.push_back(d.mesh);
    b.bound.Extend(TransformedBounds(d.mesh->_extent, *d.transform));
  }
  for (DrawBatch& b : batches) UploadRecords(b);
  return batches;
}

bool UpdateBatchInstance(DrawBatch& b, std::size_t slot) {
  const glm::dmat4& xf = *b.transforms[slot];
  if (CellOrigin(xf) != b.cellOrigin) return false;
  const InstanceRecord r = MakeInstanceRecord(xf, b.cellOrigin, b.members[slot]->_primId);
  glBindBuffer(GL_ARRAY_BUFFER, b.records.Get());
  glBufferSubData(GL_ARRAY_BUFFER, GLintptr(slot * sizeof(InstanceRecord)), sizeof(InstanceRecord), &r);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  b.bound.Extend(TransformedBounds(b.members[slot]->_extent, xf));
  return true;
}

}  // namespace hdgltf::gl

#pragma once
// Instanced draw batches: opaque and mask draws that share geometry (GlGeometry), material,
// winding and sidedness are drawn with one glDrawElementsInstanced per 32-unit cell of
// space, from a per-batch buffer of instance records (model matrix relative to the cell's
// corner, normal matrix, prim id). The cell keeps float precision far from the origin (the
// shader adds the cell's camera-relative offset, computed in double precision per frame),
// and makes batches spatially compact, so culling a batch's bounds is effective.
// A single draw (blend, or batching off) feeds the same record as constant attributes, so
// batching changes no pixel.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/mat4x4.hpp>

#include "glGeometry.h"
#include "hdgltf/schema/sceneDelegate.h"

namespace hdgltf::gl {

class GlMesh;
class GlMaterial;

/// Edge of the cells instances are placed relative to (scene units).
inline constexpr double kInstanceCellSize = 32.0;

/// One instance as the vertex shader reads it (attribute locations 8..15, divisor 1).
struct InstanceRecord {
  float model[16];   ///< object -> cell-relative world (column major)
  float normal[9];   ///< inverse transpose of the model's 3x3 (columns)
  std::int32_t primId;
};
static_assert(sizeof(InstanceRecord) == 104, "tight instance records");

/// Corner of the cell that `xf`'s translation lies in.
glm::dvec3 CellOrigin(const glm::dmat4& xf);
InstanceRecord MakeInstanceRecord(const glm::dmat4& xf, const glm::dvec3& cellOrigin, int primId);

/// One draw: a prim, or one instance of an instanced prim.
struct DrawItem {
  GlMesh* mesh;
  const GlMaterial* material;
  double depth;  // view-space z of the bounds center (blend sorting)
  const glm::dmat4* transform;
  bool leftHanded;
};

struct DrawBatch {
  GlMesh* mesh = nullptr;  // the first member (its features select the program)
  const GlMaterial* material = nullptr;
  const GlGeometry* geometry = nullptr;
  bool leftHanded = false;
  glm::dvec3 cellOrigin{0.0};
  std::vector<const glm::dmat4*> transforms;  // per instance
  std::vector<GlMesh*> members;               // per instance
  Range3d bound;                              // world bounds of every instance
  BufferHandle records;
};

/// World-space bounds of `local` placed by `xf`.
Range3d TransformedBounds(const Range3d& local, const glm::dmat4& xf);
/// True when `world` lies entirely outside one plane of the view frustum (conservative).
bool OutsideFrustum(const Range3d& world, const glm::dmat4& viewProjection);

/// Groups `draws` (opaque and mask, in draw order) into batches, uploads their records.
/// Batches keep the order of their first draw.
std::vector<DrawBatch> BuildBatches(const std::vector<DrawItem>& draws);
/// Rewrites instance `slot` of `batch` from its transform (after a transform edit) and
/// grows the batch bounds; false when the instance left the batch's cell (rebuild).
bool UpdateBatchInstance(DrawBatch& batch, std::size_t slot);

}  // namespace hdgltf::gl

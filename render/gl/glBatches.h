#pragma once
// Instanced draw batches: opaque and mask draws that share geometry (GlGeometry), material,
// winding and sidedness are drawn with glDrawElementsInstanced from a per-batch buffer of
// instance records (model matrix relative to the corner of the 32-unit cell its translation
// lies in, normal matrix, prim id, cell number). The cells keep float precision far from the
// origin: each frame, the camera-relative offset of every cell is computed in double
// precision and uploaded to a small texture (CellTable), which the vertex shader adds to the
// record's translation. A batch is therefore not bound to a cell: its instances are sorted by
// cell, and each run of one cell (CellRange) keeps its own bounds, so culling still works
// cell by cell while a batch whose cells are all in view is one draw.
// A single draw (blend, or batching off) feeds the same record as constant attributes, so
// batching changes no pixel.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <glm/mat4x4.hpp>

#include "glGeometry.h"
#include "glResources.h"
#include "shaderGen.h"
#include "hdgltf/schema/sceneDelegate.h"

namespace hdgltf::gl {

class GlMesh;
class GlMaterial;

/// Edge of the cells instances are placed relative to (scene units).
inline constexpr double kInstanceCellSize = 32.0;

/// One instance as the vertex shader reads it (attribute locations 8..15, divisor 1).
struct InstanceRecord {
  float model[16];       ///< object -> cell-relative world (column major)
  float normal[9];       ///< inverse transpose of the model's 3x3 (columns)
  std::int32_t primId;   ///< location 15 .x
  std::int32_t cell;     ///< location 15 .y: CellTable number
};
static_assert(sizeof(InstanceRecord) == 108, "tight instance records");

/// Corner of the cell that `xf`'s translation lies in.
glm::dvec3 CellOrigin(const glm::dmat4& xf);
InstanceRecord MakeInstanceRecord(const glm::dmat4& xf, const glm::dvec3& cellOrigin, int primId, int cell);

/// The cells instances are placed in, numbered in the order they are first met.
class CellTable {
 public:
  /// The number of the cell whose corner is `origin` (a CellOrigin), added when new.
  int IndexOf(const glm::dvec3& origin);
  std::size_t Size() const { return _origins.size(); }
  const glm::dvec3& Origin(int cell) const { return _origins[std::size_t(cell)]; }
  void Clear();
  /// Writes float(origin - eye), each cell's corner relative to the camera in double
  /// precision and then rounded, into an RGBA32F texture and binds it to `unit`. False when
  /// the table exceeds the driver's texture size (`maxTextureSize` rows).
  bool Upload(const glm::dvec3& eye, int unit, int maxTextureSize);
  /// The offsets of the last Upload (tests).
  const std::vector<float>& Offsets() const { return _offsets; }

 private:
  struct Key {
    std::int64_t x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const noexcept;
  };
  std::unordered_map<Key, int, KeyHash> _index;
  std::vector<glm::dvec3> _origins;
  std::vector<float> _offsets;
  TextureHandle _texture;
  int _rows = 0;
};

/// One draw: a prim, or one instance of an instanced prim.
struct DrawItem {
  GlMesh* mesh;
  const GlMaterial* material;
  double depth;  // view-space z of the bounds center (blend sorting)
  const glm::dmat4* transform;
  bool leftHanded;
  int cell = 0;  // CellTable number of the transform's cell (set per frame for single draws)
};

/// Instances [first, first + count) of a batch, all in one cell.
struct CellRange {
  std::uint32_t first = 0, count = 0;
  Range3d bound;  // world bounds of those instances (grown when one moves)
};

struct DrawBatch {
  GlMesh* mesh = nullptr;  // the first member (its features select the program)
  const GlMaterial* material = nullptr;
  const GlGeometry* geometry = nullptr;
  bool leftHanded = false;
  std::vector<const glm::dmat4*> transforms;  // per instance, sorted by cell
  std::vector<GlMesh*> members;               // per instance
  std::vector<int> cells;                     // per instance
  std::vector<CellRange> ranges;              // runs of one cell, in instance order
  Range3d bound;                              // world bounds of every instance
  BufferHandle records;
};

/// World-space bounds of `local` placed by `xf`.
Range3d TransformedBounds(const Range3d& local, const glm::dmat4& xf);
/// True when `world` lies entirely outside one plane of the view frustum (conservative).
bool OutsideFrustum(const Range3d& world, const glm::dmat4& viewProjection);

/// Groups `draws` (opaque and mask, in draw order) into batches, numbers their cells in
/// `cells`, uploads their records. Batches keep the order of their first draw; within a
/// batch, instances keep their draw order within each cell.
std::vector<DrawBatch> BuildBatches(const std::vector<DrawItem>& draws, CellTable& cells);
/// Rewrites instance `slot` of `batch` from its transform (after a transform edit): its
/// record names the cell it is in now, and the bounds of its range and of the batch grow to
/// cover it (culling stays conservative; no rebuild).
void UpdateBatchInstance(DrawBatch& batch, std::size_t slot, CellTable& cells);

}  // namespace hdgltf::gl

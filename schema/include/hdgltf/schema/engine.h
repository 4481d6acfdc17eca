#pragma once
// Engine and tasks (Hydra's HdEngine / HdTask). Engine::Execute runs, in order:
//   1. RenderIndex::SyncAll  2. Task::Prepare for each task
//   3. RenderDelegate::CommitResources  4. Task::Execute for each task, in order.
//   RenderTask task(params);  Engine engine;  engine.Execute(index, {&task});
#include <memory>
#include <vector>

#include "hdgltf/schema/renderDelegate.h"
#include "hdgltf/schema/renderIndex.h"

namespace hdgltf {

class HDGLTF_API Task {
 public:
  virtual ~Task();
  virtual void Prepare(RenderIndex& index) = 0;
  virtual void Execute(RenderIndex& index) = 0;
};

/// Draws the index through the render delegate's render pass into the bound AOVs.
/// The camera comes from a camera sprim (cameraId) or from explicit matrices.
class HDGLTF_API RenderTask : public Task {
 public:
  struct Params {
    PrimPath cameraId;          ///< camera sprim; empty: use viewMatrix/projectionMatrix
    glm::dmat4 viewMatrix{1.0};
    glm::dmat4 projectionMatrix{1.0};
    glm::ivec4 viewport{0, 0, 0, 0};
    AovBindingVector aovBindings;  ///< renderBufferId of each must name a "renderBuffer" bprim
  };
  explicit RenderTask(Params params) : _params(std::move(params)) {}
  void SetParams(Params params) { _params = std::move(params); }
  const Params& GetParams() const { return _params; }
  void Prepare(RenderIndex& index) override;
  void Execute(RenderIndex& index) override;
  const RenderPassState& GetRenderPassState() const { return _state; }

 private:
  Params _params;
  RenderPassState _state;
  AovBindingVector _resolvedAovs;
  std::unique_ptr<RenderPass> _pass;
};

class HDGLTF_API Engine {
 public:
  /// Runs one frame. Tasks are held weakly.
  void Execute(RenderIndex& index, const std::vector<Task*>& tasks);
  /// Prims synced by the last Execute.
  std::size_t GetLastSyncCount() const { return _lastSyncCount; }

 private:
  std::size_t _lastSyncCount = 0;
};

}  // namespace hdgltf

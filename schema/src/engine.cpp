#include "hdgltf/schema/engine.h"

#include <glm/matrix.hpp>

#include "hdgltf/schema/camera.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf {

Task::~Task() = default;

void RenderTask::Prepare(RenderIndex& index) {
  const auto& types = PrimTypeTokens();
  // Resolve the camera: a camera sprim if named, else the explicit matrices.
  const double aspect = _params.viewport.w > 0 ? double(_params.viewport.z) / double(_params.viewport.w) : 1.0;
  _state.viewport = _params.viewport;
  if (!_params.cameraId.IsEmpty()) {
    if (auto* cam = dynamic_cast<Camera*>(index.GetSprim(types.camera, _params.cameraId))) {
      _state.viewMatrix = cam->ComputeView();
      _state.projectionMatrix = cam->ComputeProjection(aspect);
      _state.cameraPosition = glm::dvec3(cam->transform[3]);
    }
  } else {
    _state.viewMatrix = _params.viewMatrix;
    _state.projectionMatrix = _params.projectionMatrix;
    _state.cameraPosition = glm::dvec3(glm::inverse(_params.viewMatrix)[3]);
  }
  // Resolve AOV bindings to render buffers (held weakly).
  _resolvedAovs = _params.aovBindings;
  for (AovBinding& b : _resolvedAovs) {
    if (!b.renderBuffer) b.renderBuffer = dynamic_cast<RenderBuffer*>(index.GetBprim(types.renderBuffer, b.renderBufferId));
  }
  if (!_pass) _pass = index.GetRenderDelegate().CreateRenderPass(index);
}

void RenderTask::Execute(RenderIndex&) {
  if (_pass) _pass->Execute(_state, _resolvedAovs);
}

void Engine::Execute(RenderIndex& index, const std::vector<Task*>& tasks) {
  _lastSyncCount = index.SyncAll();
  for (Task* t : tasks) t->Prepare(index);
  index.GetRenderDelegate().CommitResources(index);
  for (Task* t : tasks) t->Execute(index);
}

}  // namespace hdgltf

#include "hdgltf/schema/engine.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "../support/fakeDelegates.h"

using namespace hdgltf;
using namespace hdgltf::test;

namespace {
class RecordingTask : public Task {
 public:
  explicit RecordingTask(SyncLog& log) : _log(log) {}
  void Prepare(RenderIndex&) override { _log.Add("prepare"); }
  void Execute(RenderIndex&) override { _log.Add("task-execute"); }

 private:
  SyncLog& _log;
};
}  // namespace

TEST(Engine, ExecuteRunsSyncPrepareCommitExecuteInOrder) {
  FakeRenderDelegate rd;
  RenderIndex index(rd);
  index.InsertRprim(PrimTypeTokens().mesh, nullptr, P("/a"));
  RecordingTask task(rd.log);
  Engine engine;
  engine.Execute(index, {&task});
  EXPECT_EQ(rd.log.events, (std::vector<std::string>{"rprim:/a", "prepare", "commit", "task-execute"}));
  EXPECT_EQ(engine.GetLastSyncCount(), 1u);
}

TEST(Engine, RenderTaskResolvesCameraSprimAndRunsThePass) {
  FakeRenderDelegate rd;
  FakeSceneDelegate sd;
  RenderIndex index(rd);
  sd.transforms[P("/cam")] = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, 5));
  index.InsertSprim(PrimTypeTokens().camera, &sd, P("/cam"));
  RenderTask::Params params;
  params.cameraId = P("/cam");
  params.viewport = {0, 0, 200, 100};
  RenderTask task(params);
  Engine engine;
  engine.Execute(index, {&task});
  EXPECT_EQ(rd.log.events.back(), "execute");
  const RenderPassState& s = task.GetRenderPassState();
  EXPECT_DOUBLE_EQ(s.cameraPosition.z, 5.0);
  EXPECT_DOUBLE_EQ(s.viewMatrix[3].z, -5.0);
  // Perspective projection follows the image aspect (2:1).
  EXPECT_NEAR(s.projectionMatrix[1][1] / s.projectionMatrix[0][0], 2.0, 1e-9);
}

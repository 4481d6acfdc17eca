#pragma once
// In-memory scene and render delegates for schema tests (the shape of Hydra's
// HdUnitTestDelegate): prims count their syncs and record the bits they saw.
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "hdgltf/schema/camera.h"
#include "hdgltf/schema/renderDelegate.h"
#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/sceneDelegate.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::test {

struct SyncLog {
  std::mutex mutex;
  std::vector<std::string> events;  // "rprim:/a", "sprim:/m", "bprim:/t", "commit", ...
  std::map<std::string, DirtyBits> lastBits;
  void Add(const std::string& e, DirtyBits bits = 0) {
    std::lock_guard lock(mutex);
    events.push_back(e);
    lastBits[e] = bits;
  }
};

class FakeRprim : public Rprim {
 public:
  FakeRprim(PrimPath id, SyncLog& log) : Rprim(id), _log(log) {}
  DirtyBits GetInitialDirtyBitsMask() const override { return RprimDirtyBits::AllDirty; }
  void Sync(SceneDelegate* d, RenderParam*, DirtyBits* bits) override {
    _log.Add("rprim:" + GetId().GetString(), *bits);
    if (d && (*bits & RprimDirtyBits::DirtyTransform)) transform = d->GetTransform(GetId());
    *bits = 0;
  }
  glm::dmat4 transform{1.0};

 private:
  SyncLog& _log;
};

class FakeSprim : public Sprim {
 public:
  FakeSprim(PrimPath id, SyncLog& log) : Sprim(id), _log(log) {}
  DirtyBits GetInitialDirtyBitsMask() const override { return MaterialDirtyBits::AllDirty; }
  void Sync(SceneDelegate*, RenderParam*, DirtyBits* bits) override {
    _log.Add("sprim:" + GetId().GetString(), *bits);
    *bits = 0;
  }

 private:
  SyncLog& _log;
};

class FakeBprim : public Bprim {
 public:
  FakeBprim(PrimPath id, SyncLog& log) : Bprim(id), _log(log) {}
  DirtyBits GetInitialDirtyBitsMask() const override { return BprimDirtyBits::AllDirty; }
  void Sync(SceneDelegate*, RenderParam*, DirtyBits* bits) override {
    _log.Add("bprim:" + GetId().GetString(), *bits);
    *bits = 0;
  }

 private:
  SyncLog& _log;
};

class FakeRenderPass : public RenderPass {
 public:
  explicit FakeRenderPass(SyncLog& log) : _log(log) {}
  void Execute(const RenderPassState&, const AovBindingVector&) override { _log.Add("execute"); }

 private:
  SyncLog& _log;
};

class FakeRenderDelegate : public RenderDelegate {
 public:
  SyncLog log;
  Expected<void> Initialize() override { return {}; }
  std::vector<Token> GetSupportedRprimTypes() const override { return {PrimTypeTokens().mesh}; }
  std::vector<Token> GetSupportedSprimTypes() const override {
    return {PrimTypeTokens().material, PrimTypeTokens().camera, PrimTypeTokens().light};
  }
  std::vector<Token> GetSupportedBprimTypes() const override { return {PrimTypeTokens().texture}; }
  std::unique_ptr<Rprim> CreateRprim(const Token& t, const PrimPath& id) override {
    return t == PrimTypeTokens().mesh ? std::make_unique<FakeRprim>(id, log) : nullptr;
  }
  std::unique_ptr<Sprim> CreateSprim(const Token& t, const PrimPath& id) override {
    if (t == PrimTypeTokens().camera) return std::make_unique<Camera>(id);
    if (t == PrimTypeTokens().light) return std::make_unique<Light>(id);
    return t == PrimTypeTokens().material ? std::make_unique<FakeSprim>(id, log) : nullptr;
  }
  std::unique_ptr<Bprim> CreateBprim(const Token& t, const PrimPath& id) override {
    return t == PrimTypeTokens().texture ? std::make_unique<FakeBprim>(id, log) : nullptr;
  }
  std::unique_ptr<RenderPass> CreateRenderPass(RenderIndex&) override { return std::make_unique<FakeRenderPass>(log); }
  void CommitResources(RenderIndex&) override { log.Add("commit"); }
};

/// A scene delegate over plain maps (transforms by path).
class FakeSceneDelegate : public SceneDelegate {
 public:
  std::map<PrimPath, glm::dmat4> transforms;
  Expected<void> Load(const SceneSource&, const SceneLoadOptions&) override { return {}; }
  void Populate(RenderIndex&) override {}
  glm::dmat4 GetTransform(const PrimPath& id) override {
    auto it = transforms.find(id);
    return it == transforms.end() ? glm::dmat4(1.0) : it->second;
  }
};

inline PrimPath P(const char* text) { return PrimPath::Parse(text).value(); }

}  // namespace hdgltf::test

#pragma once
// A render delegate that only records prims: reads a scene through its scene delegate
// plugin without rendering (hdgltf info, validate, bench). Every prim type is accepted.
#include <memory>

#include "hdgltf/schema/renderDelegate.h"
#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::cli {

class RecordingRenderDelegate : public RenderDelegate {
  template <class Base>
  class Prim : public Base {
   public:
    using Base::Base;
    DirtyBits GetInitialDirtyBitsMask() const override { return 0; }
    void Sync(SceneDelegate*, RenderParam*, DirtyBits* b) override { *b = 0; }
  };

 public:
  Expected<void> Initialize() override { return {}; }
  std::vector<Token> GetSupportedRprimTypes() const override { return PrimTypeTokens().allTokens; }
  std::vector<Token> GetSupportedSprimTypes() const override { return PrimTypeTokens().allTokens; }
  std::vector<Token> GetSupportedBprimTypes() const override { return PrimTypeTokens().allTokens; }
  std::unique_ptr<Rprim> CreateRprim(const Token&, const PrimPath& id) override { return std::make_unique<Prim<Rprim>>(id); }
  std::unique_ptr<Sprim> CreateSprim(const Token&, const PrimPath& id) override { return std::make_unique<Prim<Sprim>>(id); }
  std::unique_ptr<Bprim> CreateBprim(const Token&, const PrimPath& id) override { return std::make_unique<Prim<Bprim>>(id); }
  std::unique_ptr<RenderPass> CreateRenderPass(RenderIndex&) override { return nullptr; }
  void CommitResources(RenderIndex&) override {}
};

}  // namespace hdgltf::cli

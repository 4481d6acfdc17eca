#pragma once
// RenderDelegate: creates prims of the types it supports and executes render passes
// (Hydra's HdRenderDelegate). Render settings are plain key/value pairs with descriptors.
// Thread safety: Create*/Destroy*, CommitResources and render passes run on the rendering
// thread; prim Sync calls run in parallel (see prim.h).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "hdgltf/schema/aov.h"
#include "hdgltf/schema/prim.h"
#include "hdgltf/schema/result.h"
#include "hdgltf/schema/value.h"

namespace hdgltf {

class RenderIndex;

/// One render setting the delegate understands (Hydra's HdRenderSettingDescriptor).
struct RenderSettingDescriptor {
  std::string name;   ///< for people ("MSAA samples")
  Token key;          ///< "msaaSamples"
  Value defaultValue;
};

/// Camera and viewport a render pass draws with.
struct RenderPassState {
  glm::dmat4 viewMatrix{1.0};        ///< world to camera
  glm::dmat4 projectionMatrix{1.0};  ///< camera to clip (GL conventions, -1..1 depth)
  glm::dvec3 cameraPosition{0.0};    ///< world space, for camera-relative rendering
  glm::ivec4 viewport{0, 0, 0, 0};   ///< x, y, width, height in pixels
};

/// Draws the prims of an index into AOVs (Hydra's HdRenderPass).
class HDGLTF_API RenderPass {
 public:
  virtual ~RenderPass();
  virtual void Execute(const RenderPassState& state, const AovBindingVector& aovs) = 0;
};

class HDGLTF_API RenderDelegate {
 public:
  virtual ~RenderDelegate();

  /// Acquires what the delegate needs (a GL context, say). Called once before use.
  virtual Expected<void> Initialize() = 0;

  virtual std::vector<Token> GetSupportedRprimTypes() const = 0;
  virtual std::vector<Token> GetSupportedSprimTypes() const = 0;
  virtual std::vector<Token> GetSupportedBprimTypes() const = 0;

  /// Creates a prim of a supported type; nullptr for an unsupported one.
  virtual std::unique_ptr<Rprim> CreateRprim(const Token& typeId, const PrimPath& id) = 0;
  virtual std::unique_ptr<Sprim> CreateSprim(const Token& typeId, const PrimPath& id) = 0;
  virtual std::unique_ptr<Bprim> CreateBprim(const Token& typeId, const PrimPath& id) = 0;

  virtual std::unique_ptr<RenderPass> CreateRenderPass(RenderIndex& index) = 0;
  /// Uploads, compiles and refines whatever the last SyncAll changed.
  virtual void CommitResources(RenderIndex& index) = 0;
  /// Prepares, before any scene, what the render settings alone decide (the GL delegate:
  /// its color processors, the environment's prefiltered textures and BRDF table). A hint
  /// (not in Hydra): a host calls it after setting them, e.g. on another thread while a scene
  /// loads. It may run on any thread while nothing else uses the delegate, and leaves nothing
  /// bound to that thread (the GL delegate releases its context), so the delegate goes on
  /// where the host renders. CommitResources and the passes still do whatever it has not;
  /// errors wait for the render that meets them.
  virtual void PrefetchResources() {}
  virtual RenderParam* GetRenderParam() { return nullptr; }

  virtual std::vector<RenderSettingDescriptor> GetRenderSettingDescriptors() const { return {}; }
  /// Stores a setting and bumps the settings version (only when the value changes).
  void SetRenderSetting(const Token& key, const Value& value);
  /// The setting's value, its descriptor's default, or `fallback`.
  Value GetRenderSetting(const Token& key, const Value& fallback = {}) const;
  std::uint64_t GetRenderSettingsVersion() const { return _settingsVersion; }

  /// Counters and facts for logs and tests ("programsCompiled", "texturesUploaded", ...).
  virtual std::map<std::string, Value> GetRenderStats() const { return {}; }

 private:
  std::map<Token, Value> _settings;
  std::uint64_t _settingsVersion = 1;
};

}  // namespace hdgltf

#pragma once
// PluginRegistry: finds plugins through plugInfo.json manifests in USD's layout and loads
// their libraries with dlopen only when one of their types is first asked for.
// Search order: each entry of $HDGLTF_PLUGINPATH (':'-separated), then the install location
// (<libdir>/hdgltf/plugins beside the core library). An entry is a manifest file (*.json) or
// a directory holding plugInfo.json or */plugInfo.json. For a type found twice the first
// wins. Manifest format:
//   {"Plugins":[{"Type":"library","Name":"hdGltf","LibraryPath":"libhdGltf.so",
//     "Info":{"Types":{"GltfSceneDelegate":{"bases":["SceneDelegatePlugin"],"priority":10,
//       "displayName":"glTF 2.0","fileExtensions":["gltf","glb"]}}}}]}
// LibraryPath is relative to the manifest's directory unless absolute.
// Thread safety: all methods lock (a plugin library loads outside the lock); created delegates
// are independent objects; the image codec is shared and thread-safe.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "hdgltf/schema/imageCodec.h"
#include "hdgltf/schema/pluginApi.h"
#include "hdgltf/schema/renderDelegate.h"
#include "hdgltf/schema/result.h"
#include "hdgltf/schema/sceneDelegate.h"

namespace hdgltf {

/// One type a manifest declares.
struct PluginTypeInfo {
  Token typeName;
  std::vector<Token> bases;         ///< "SceneDelegatePlugin", "RenderDelegatePlugin"
  int priority = 0;                 ///< higher wins
  std::string displayName;
  std::vector<std::string> fileExtensions;  ///< lower case, no dot
  std::string pluginName;
  std::string libraryPath;          ///< absolute
  std::string manifestPath;         ///< absolute
};

class HDGLTF_API PluginRegistry {
 public:
  static inline const Token kSceneDelegateBase{"SceneDelegatePlugin"};
  static inline const Token kRenderDelegateBase{"RenderDelegatePlugin"};
  static inline const Token kImageCodecBase{"ImageCodecPlugin"};

  /// A registry over explicit search entries (tests, embedding hosts).
  explicit PluginRegistry(std::vector<std::string> searchPaths);
  ~PluginRegistry();
  /// The process-wide registry over DefaultSearchPaths(), scanned on first use.
  static PluginRegistry& GetInstance();
  /// $HDGLTF_PLUGINPATH entries, then GetInstallPluginDirectory().
  static std::vector<std::string> DefaultSearchPaths();
  /// <directory of the core library>/hdgltf/plugins.
  static std::string GetInstallPluginDirectory();

  const std::vector<std::string>& GetSearchPaths() const { return _searchPaths; }
  /// Problems met while scanning manifests (malformed JSON, missing keys), each naming the file.
  std::vector<Error> GetManifestErrors() const;
  /// Every declared type, in search order.
  std::vector<PluginTypeInfo> GetAllTypes() const;
  /// Types with `base` among their bases, highest priority first.
  std::vector<PluginTypeInfo> GetTypesDerivedFrom(const Token& base) const;
  /// The highest-priority scene delegate declaring `extension` (case-insensitive, no dot).
  Expected<PluginTypeInfo> FindSceneDelegateForExtension(const std::string& extension) const;
  /// The highest-priority render delegate, or the named one.
  Expected<PluginTypeInfo> FindRenderDelegate(const std::string& typeName = {}) const;

  /// Loads the plugin's library if needed and creates the delegate. Errors name the file.
  Expected<std::unique_ptr<SceneDelegate>> CreateSceneDelegate(const Token& typeName);
  Expected<std::unique_ptr<RenderDelegate>> CreateRenderDelegate(const Token& typeName);
  /// The highest-priority image codec (imageCodec.h), its library loaded and the codec
  /// created on the first call; later calls return the same codec (or the same error).
  Expected<ImageCodec*> GetImageCodec();
  /// Whether GetImageCodec has created the codec (laziness tests).
  bool HasImageCodec() const;
  /// Whether the library providing `typeName` has been dlopened (laziness tests).
  bool IsLoaded(const Token& typeName) const;

 private:
  void Scan();
  void ScanManifest(const std::string& manifestPath);
  Expected<const PluginApi*> Load(const PluginTypeInfo& info);
  Expected<PluginTypeInfo> Find(const Token& typeName) const;
  const PluginTypeInfo* FindLocked(const Token& typeName) const;

  std::vector<std::string> _searchPaths;
  std::vector<PluginTypeInfo> _types;
  std::vector<Error> _manifestErrors;
  std::map<std::string, const PluginApi*> _loaded;  // by library path
  std::mutex _imageCodecMutex;  // held while the codec's library loads
  std::unique_ptr<ImageCodec> _imageCodec;
  std::atomic<ImageCodec*> _imageCodecReady{nullptr};
  std::optional<Error> _imageCodecError;
  mutable std::mutex _mutex;
};

}  // namespace hdgltf

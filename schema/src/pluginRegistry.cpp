#include "hdgltf/schema/pluginRegistry.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace hdgltf {
namespace fs = std::filesystem;
using json = nlohmann::json;

PluginRegistry::PluginRegistry(std::vector<std::string> searchPaths) : _searchPaths(std::move(searchPaths)) { Scan(); }

PluginRegistry::~PluginRegistry() = default;  // libraries stay loaded: objects may outlive us

PluginRegistry& PluginRegistry::GetInstance() {
  static PluginRegistry* instance = new PluginRegistry(DefaultSearchPaths());
  return *instance;
}

std::string PluginRegistry::GetInstallPluginDirectory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&PluginRegistry::GetInstallPluginDirectory), &info) && info.dli_fname) {
    return (fs::path(info.dli_fname).parent_path() / HDGLTF_PLUGIN_SUBDIR_FROM_LIB).string();
  }
  return {};
}

std::vector<std::string> PluginRegistry::DefaultSearchPaths() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("HDGLTF_PLUGINPATH")) {
    std::string s(env);
    std::size_t start = 0;
    while (start <= s.size()) {
      std::size_t end = s.find(':', start);
      if (end == std::string::npos) end = s.size();
      if (end > start) paths.push_back(s.substr(start, end - start));
      start = end + 1;
    }
  }
  const std::string install = GetInstallPluginDirectory();
  if (!install.empty()) paths.push_back(install);
  return paths;
}

void PluginRegistry::Scan() {
  for (const std::string& entry : _searchPaths) {
    std::error_code ec;
    const fs::path p(entry);
    if (fs::is_regular_file(p, ec)) {
      ScanManifest(entry);
      continue;
    }
    if (!fs::is_directory(p, ec)) continue;  // a missing search entry is not an error
    if (fs::is_regular_file(p / "plugInfo.json", ec)) ScanManifest((p / "plugInfo.json").string());
    std::vector<fs::path> subs;
    for (const auto& d : fs::directory_iterator(p, ec)) {
      if (d.is_directory(ec) && fs::is_regular_file(d.path() / "plugInfo.json", ec)) subs.push_back(d.path() / "plugInfo.json");
    }
    std::sort(subs.begin(), subs.end());
    for (const auto& m : subs) ScanManifest(m.string());
  }
}

void PluginRegistry::ScanManifest(const std::string& manifestPath) {
  std::error_code ec;
  const std::string abs = fs::absolute(manifestPath, ec).lexically_normal().string();
  auto fail = [&](const std::string& msg, const std::string& ptr) {
    _manifestErrors.push_back(MakeError(ErrorCode::InvalidManifest, msg, abs, ptr));
  };
  std::ifstream in(abs, std::ios::binary);
  if (!in) return fail("cannot read manifest", "");
  json doc = json::parse(in, nullptr, /*allow_exceptions=*/false, /*ignore_comments=*/true);
  if (doc.is_discarded()) return fail("manifest is not valid JSON", "");
  if (!doc.is_object() || !doc.contains("Plugins") || !doc["Plugins"].is_array()) {
    return fail("manifest needs a \"Plugins\" array", "/Plugins");
  }
  const fs::path dir = fs::path(abs).parent_path();
  const json& plugins = doc["Plugins"];
  for (std::size_t i = 0; i < plugins.size(); ++i) {
    const std::string ptr = "/Plugins/" + std::to_string(i);
    const json& pl = plugins[i];
    if (!pl.is_object()) { fail("plugin entry must be an object", ptr); continue; }
    if (pl.value("Type", std::string()) != "library") { fail("\"Type\" must be \"library\"", ptr + "/Type"); continue; }
    if (!pl.contains("Name") || !pl["Name"].is_string()) { fail("missing string \"Name\"", ptr + "/Name"); continue; }
    if (!pl.contains("LibraryPath") || !pl["LibraryPath"].is_string()) {
      fail("missing string \"LibraryPath\"", ptr + "/LibraryPath");
      continue;
    }
    const json* types = nullptr;
    if (pl.contains("Info") && pl["Info"].is_object() && pl["Info"].contains("Types") && pl["Info"]["Types"].is_object()) {
      types = &pl["Info"]["Types"];
    }
    if (!types) { fail("missing object \"Info\".\"Types\"", ptr + "/Info/Types"); continue; }
    fs::path lib(pl["LibraryPath"].get<std::string>());
    if (lib.is_relative()) lib = dir / lib;
    for (const auto& [typeName, t] : types->items()) {
      const std::string tptr = ptr + "/Info/Types/" + typeName;
      if (!t.is_object() || !t.contains("bases") || !t["bases"].is_array()) {
        fail("type needs a \"bases\" array", tptr + "/bases");
        continue;
      }
      PluginTypeInfo info;
      info.typeName = Token(typeName);
      for (const auto& b : t["bases"]) {
        if (b.is_string()) info.bases.push_back(Token(b.get<std::string>()));
      }
      if (t.contains("priority") && !t["priority"].is_number_integer()) {
        fail("\"priority\" must be an integer", tptr + "/priority");
        continue;
      }
      info.priority = t.value("priority", 0);
      info.displayName = t.value("displayName", typeName);
      if (t.contains("fileExtensions") && t["fileExtensions"].is_array()) {
        for (const auto& e : t["fileExtensions"]) {
          if (!e.is_string()) continue;
          std::string ext = e.get<std::string>();
          std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
          info.fileExtensions.push_back(ext);
        }
      }
      info.pluginName = pl["Name"].get<std::string>();
      info.libraryPath = lib.lexically_normal().string();
      info.manifestPath = abs;
      // First path wins for a type declared twice (USD's rule).
      if (FindLocked(info.typeName)) continue;
      _types.push_back(std::move(info));
    }
  }
}

const PluginTypeInfo* PluginRegistry::FindLocked(const Token& typeName) const {
  for (const auto& t : _types) {
    if (t.typeName == typeName) return &t;
  }
  return nullptr;
}

std::vector<Error> PluginRegistry::GetManifestErrors() const {
  std::lock_guard lock(_mutex);
  return _manifestErrors;
}

std::vector<PluginTypeInfo> PluginRegistry::GetAllTypes() const {
  std::lock_guard lock(_mutex);
  return _types;
}

std::vector<PluginTypeInfo> PluginRegistry::GetTypesDerivedFrom(const Token& base) const {
  std::lock_guard lock(_mutex);
  std::vector<PluginTypeInfo> out;
  for (const auto& t : _types) {
    if (std::find(t.bases.begin(), t.bases.end(), base) != t.bases.end()) out.push_back(t);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.priority > b.priority; });
  return out;
}

namespace {
std::string SearchedWhere(const std::vector<std::string>& paths, const std::vector<Error>& manifestErrors) {
  std::string s;
  for (const auto& p : paths) s += (s.empty() ? "" : ":") + p;
  if (s.empty()) s = "(no search paths; set HDGLTF_PLUGINPATH)";
  // A broken manifest is the usual reason a plugin is missing: say so.
  for (const auto& e : manifestErrors) s += "; skipped " + e.ToString();
  return s;
}
}  // namespace

Expected<PluginTypeInfo> PluginRegistry::FindSceneDelegateForExtension(const std::string& extension) const {
  std::string ext = extension;
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const auto& t : GetTypesDerivedFrom(kSceneDelegateBase)) {
    if (std::find(t.fileExtensions.begin(), t.fileExtensions.end(), ext) != t.fileExtensions.end()) return t;
  }
  return MakeError(ErrorCode::PluginNotFound, "no scene delegate plugin for '." + ext + "' files in " +
                                                  SearchedWhere(_searchPaths, _manifestErrors) + " (no plugInfo.json declares it)");
}

Expected<PluginTypeInfo> PluginRegistry::FindRenderDelegate(const std::string& typeName) const {
  for (const auto& t : GetTypesDerivedFrom(kRenderDelegateBase)) {
    if (typeName.empty() || t.typeName.GetString() == typeName) return t;
  }
  return MakeError(ErrorCode::PluginNotFound,
                   (typeName.empty() ? std::string("no render delegate plugin") : "no render delegate plugin '" + typeName + "'") +
                       " in " + SearchedWhere(_searchPaths, _manifestErrors) + " (no plugInfo.json declares it)");
}

Expected<const PluginApi*> PluginRegistry::Load(const PluginTypeInfo& info) {
  {
    std::lock_guard lock(_mutex);
    if (auto it = _loaded.find(info.libraryPath); it != _loaded.end()) return it->second;
  }
  // Opened without the registry's lock: one plugin's libraries loading (OpenImageIO's take
  // ~0.35 s) must not stall another thread's lookups. The dynamic loader serializes the
  // loads themselves, and a library opened by two threads is one handle.
  std::error_code ec;
  if (!fs::exists(info.libraryPath, ec)) {
    return MakeError(ErrorCode::LibraryLoad, "plugin library '" + info.libraryPath + "' does not exist", info.manifestPath);
  }
  void* handle = dlopen(info.libraryPath.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    return MakeError(ErrorCode::LibraryLoad, std::string("cannot load plugin library: ") + (why ? why : "?"), info.manifestPath);
  }
  auto entry = reinterpret_cast<PluginEntryPoint>(dlsym(handle, kPluginEntryPointName));
  if (!entry) {
    dlclose(handle);
    return MakeError(ErrorCode::MissingEntryPoint, "plugin library '" + info.libraryPath + "' has no entry point " +
                                                        kPluginEntryPointName, info.manifestPath);
  }
  const PluginApi* api = entry();
  const std::uint32_t version = api ? api->interfaceVersion : 0;  // read before any dlclose
  if (version != kPluginInterfaceVersion) {
    dlclose(handle);
    return MakeError(ErrorCode::InterfaceVersion,
                     "plugin library '" + info.libraryPath + "' implements interface version " + std::to_string(version) +
                         ", this host needs " + std::to_string(kPluginInterfaceVersion), info.manifestPath);
  }
  // The handle is kept open for the life of the process: delegates' vtables live there.
  std::lock_guard lock(_mutex);
  return _loaded.emplace(info.libraryPath, api).first->second;
}

Expected<PluginTypeInfo> PluginRegistry::Find(const Token& typeName) const {
  std::lock_guard lock(_mutex);
  const PluginTypeInfo* info = FindLocked(typeName);
  if (!info) return MakeError(ErrorCode::PluginNotFound, "no plugin declares type '" + typeName.GetString() + "'");
  return *info;
}

bool PluginRegistry::IsLoaded(const Token& typeName) const {
  std::lock_guard lock(_mutex);
  const PluginTypeInfo* info = FindLocked(typeName);
  return info && _loaded.count(info->libraryPath);
}

Expected<std::unique_ptr<SceneDelegate>> PluginRegistry::CreateSceneDelegate(const Token& typeName) {
  auto found = Find(typeName);
  if (!found) return found.error();
  const PluginTypeInfo* info = &*found;
  auto api = Load(*info);
  if (!api) return api.error();
  if (!(*api)->createSceneDelegate) {
    return MakeError(ErrorCode::MissingEntryPoint, "plugin '" + info->pluginName + "' provides no scene delegates", info->manifestPath);
  }
  std::unique_ptr<SceneDelegate> d = (*api)->createSceneDelegate(typeName.GetText());
  if (!d) return MakeError(ErrorCode::PluginNotFound, "plugin '" + info->pluginName + "' cannot create '" + typeName.GetString() + "'", info->manifestPath);
  return d;
}

Expected<std::unique_ptr<RenderDelegate>> PluginRegistry::CreateRenderDelegate(const Token& typeName) {
  auto found = Find(typeName);
  if (!found) return found.error();
  const PluginTypeInfo* info = &*found;
  auto api = Load(*info);
  if (!api) return api.error();
  if (!(*api)->createRenderDelegate) {
    return MakeError(ErrorCode::MissingEntryPoint, "plugin '" + info->pluginName + "' provides no render delegates", info->manifestPath);
  }
  std::unique_ptr<RenderDelegate> d = (*api)->createRenderDelegate(typeName.GetText());
  if (!d) return MakeError(ErrorCode::PluginNotFound, "plugin '" + info->pluginName + "' cannot create '" + typeName.GetString() + "'", info->manifestPath);
  return d;
}

Expected<ImageCodec*> PluginRegistry::GetImageCodec() {
  if (ImageCodec* made = _imageCodecReady.load(std::memory_order_acquire)) return made;
  std::lock_guard codecLock(_imageCodecMutex);  // one thread creates it; the others wait for it
  if (_imageCodec) return _imageCodec.get();
  if (_imageCodecError) return *_imageCodecError;  // asked once: no retry per image
  auto fail = [&](Error e) -> Expected<ImageCodec*> {
    _imageCodecError = e;
    return e;
  };
  auto types = GetTypesDerivedFrom(kImageCodecBase);
  if (types.empty()) {
    return fail(MakeError(ErrorCode::PluginNotFound, "no image codec plugin (reading or writing images needs one) in " +
                                                         SearchedWhere(_searchPaths, _manifestErrors) + " (no plugInfo.json declares it)"));
  }
  const PluginTypeInfo& best = types.front();
  auto api = Load(best);
  if (!api) return fail(api.error());
  if (!(*api)->createImageCodec) {
    return fail(MakeError(ErrorCode::MissingEntryPoint, "plugin '" + best.pluginName + "' provides no image codecs", best.manifestPath));
  }
  _imageCodec = (*api)->createImageCodec(best.typeName.GetText());
  if (!_imageCodec) {
    return fail(MakeError(ErrorCode::PluginNotFound, "plugin '" + best.pluginName + "' cannot create '" + best.typeName.GetString() + "'",
                          best.manifestPath));
  }
  _imageCodecReady.store(_imageCodec.get(), std::memory_order_release);
  return _imageCodec.get();
}

bool PluginRegistry::HasImageCodec() const { return _imageCodecReady.load(std::memory_order_acquire) != nullptr; }

}  // namespace hdgltf

#include "host.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <future>

#include <glm/gtc/matrix_transform.hpp>

#include "colorConfig.h"
#include "hdgltf/schema/camera.h"
#include "hdgltf/schema/tokens.h"

namespace hdgltf::cli {

Host::~Host() {
  // Prims (owned by the index) must go before the render delegate that made them.
  _task.reset();
  _index.reset();
  _renderer.reset();
  _scene.reset();
}

namespace {

void ApplyRenderSettings(RenderDelegate& renderer, const RenderOptions& options) {
  const auto& settings = RenderSettingsTokens();
  renderer.SetRenderSetting(settings.msaaSamples, std::max(1, options.msaa));
  renderer.SetRenderSetting(settings.sampleShading, options.sampleShading);
  renderer.SetRenderSetting(settings.ocioConfig, options.ocioConfig);
  renderer.SetRenderSetting(settings.ocioDisplay, options.display);
  renderer.SetRenderSetting(settings.ocioView, options.view);
  renderer.SetRenderSetting(settings.workingSpace, options.workingSpace);
  renderer.SetRenderSetting(settings.refineLevel, options.refineLevel);
  renderer.SetRenderSetting(settings.environmentMap, options.environmentMap);
  renderer.SetRenderSetting(settings.environmentIntensity, options.environmentIntensity);
  renderer.SetRenderSetting(settings.environmentRotation, options.environmentRotation);
  renderer.SetRenderSetting(settings.environmentCubeSize, options.environmentCubeSize);
  renderer.SetRenderSetting(settings.environmentSamples, options.environmentSamples);
  renderer.SetRenderSetting(Token("environmentSpecularSamples"), options.environmentSpecularSamples);
  renderer.SetRenderSetting(settings.brdfLutSize, options.brdfLutSize);
  renderer.SetRenderSetting(settings.referenceSamples, options.referenceSamples);
  renderer.SetRenderSetting(settings.referenceNoiseTarget, options.referenceNoiseTarget);
  renderer.SetRenderSetting(Token("referenceTracesVolumes"), options.referenceTracesVolumes);
  renderer.SetRenderSetting(Token("referencePixelJitter"), options.referencePixelJitter);
  renderer.SetRenderSetting(settings.iblMultiScatter, options.iblMultiScatter);
  renderer.SetRenderSetting(settings.skipUnsampledTextureLevels, !options.allTextureLevels);
  renderer.SetRenderSetting(Token("depthPrepass"), !options.noDepthPrepass);
  renderer.SetRenderSetting(settings.clearColor, options.background);
  renderer.SetRenderSetting(Token("environmentCacheMiB"), options.environmentCacheMiB);
}

}  // namespace

Expected<std::pair<std::unique_ptr<SceneDelegate>, std::string>> Host::LoadScene(const SceneSource& source,
                                                                                    const SceneLoadOptions& options) const {
  const std::string ext = std::filesystem::path(source.path).extension().string();
  auto type = _registry.FindSceneDelegateForExtension(ext);
  if (!type) {
    Error e = type.error();
    e.file = source.path;
    return e;
  }
  auto delegate = _registry.CreateSceneDelegate(type->typeName);
  if (!delegate) return delegate.error();
  std::unique_ptr<SceneDelegate> scene = std::move(*delegate);
  if (auto ok = scene->Load(source, options); !ok) return ok.error();
  return std::make_pair(std::move(scene), type->typeName.GetString());
}

Expected<void> Host::Open(const SceneSource& source, const SceneLoadOptions& options) {
  // The last scene's prims go first (the render delegate, if any, stays for the next).
  _task.reset();
  _index.reset();
  _scene.reset();
  _file = source.path;
  auto loaded = LoadScene(source, options);
  if (!loaded) return loaded.error();
  _scene = std::move(loaded->first);
  _sceneType = loaded->second;
  return {};
}

Expected<void> Host::OpenForRender(const SceneSource& source, const SceneLoadOptions& options, const RenderOptions& render,
                                   bool writesImages) {
  _task.reset();
  _index.reset();
  _scene.reset();
  _file = source.path;
  // A new delegate is made and prepared on another thread while the scene loads on this one
  // (whose heap the scene's many small allocations stay in); PrefetchResources leaves its GL
  // context current nowhere, so this thread takes it over. A delegate this host has already
  // is prepared here, before the load. The image codec, which the output needs, is loaded by
  // whichever thread is free first: the delegate's, if the scene is still loading when the
  // delegate is ready (a large scene), else this one once the scene is in (a small scene;
  // its allocations then go to the main heap's huge pages, not a thread arena). Its errors
  // are left for the write to report.
  PluginRegistry& images = PluginRegistry::GetInstance();  // the registry image I/O uses
  const bool loadCodec = writesImages && !images.HasImageCodec();
  std::atomic<bool> sceneIn{false};
  std::future<std::unique_ptr<RenderDelegate>> made;
  if (!_renderer) {
    made = std::async(std::launch::async, [this, &render, loadCodec, &images, &sceneIn] {
      std::unique_ptr<RenderDelegate> delegate;
      if (auto type = _registry.FindRenderDelegate(std::string())) {
        auto created = _registry.CreateRenderDelegate(type->typeName);
        if (created && (*created)->Initialize()) {
          delegate = std::move(*created);
          ApplyRenderSettings(*delegate, render);
          delegate->PrefetchResources();
        }
      }
      if (loadCodec && !sceneIn.load()) (void)images.GetImageCodec();
      return delegate;
    });
  } else {
    ApplyRenderSettings(*_renderer, render);
    _renderer->PrefetchResources();
  }
  auto loaded = LoadScene(source, options);
  sceneIn.store(true);
  if (loadCodec && loaded) (void)images.GetImageCodec();  // or wait for the delegate's thread loading it
  if (made.valid()) _renderer = made.get();
  if (!loaded) return loaded.error();
  _scene = std::move(loaded->first);
  _sceneType = loaded->second;
  return {};
}

Expected<void> Host::CreateRenderer(const std::string& renderDelegateType) {
  auto type = _registry.FindRenderDelegate(renderDelegateType);
  if (!type) return type.error();
  auto delegate = _registry.CreateRenderDelegate(type->typeName);
  if (!delegate) return delegate.error();
  // A second call starts over: prims go before the delegate that made them.
  _task.reset();
  _index.reset();
  _renderer = std::move(*delegate);
  if (auto ok = _renderer->Initialize(); !ok) return ok;
  _index = std::make_unique<RenderIndex>(*_renderer);
  _scene->Populate(*_index);
  return {};
}

Expected<void> Host::UseRenderer() {
  if (!_scene) return MakeError(ErrorCode::InvalidValue, "no scene is open");
  if (!_renderer) return CreateRenderer();
  _task.reset();
  _index = std::make_unique<RenderIndex>(*_renderer);
  _scene->Populate(*_index);
  return {};
}

Range3d Host::PrimWorldBounds(const PrimPath& id) const {
  Range3d bounds;
  if (!_scene->GetVisible(id)) return bounds;
  const Range3d local = _scene->GetExtent(id);
  if (local.IsEmpty()) return bounds;
  std::vector<glm::dmat4> placements = ComputeInstanceTransforms(*_scene, id);
  if (placements.empty()) placements.push_back(_scene->GetTransform(id));
  for (const glm::dmat4& m : placements) {
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 p((c & 1) ? local.max.x : local.min.x, (c & 2) ? local.max.y : local.min.y, (c & 4) ? local.max.z : local.min.z);
      bounds.Extend(glm::dvec3(m * glm::dvec4(p, 1.0)));
    }
  }
  return bounds;
}

Range3d Host::ComputeWorldBounds() const {
  const ChangeTracker& tracker = _index->GetChangeTracker();
  if (_boundsSerial == _index->GetSerial() && _boundsState == tracker.GetSceneStateVersion()) return _bounds;
  bool rebuilt = _boundsSerial != _index->GetSerial();
  if (!rebuilt) {
    // Since the last render only marked prims can have moved; a prim inserted or removed
    // changes the count, and then every box is recomputed.
    using B = RprimDirtyBits;
    const DirtyBits placement = B::DirtyTransform | B::DirtyVisibility | B::DirtyExtent | B::DirtyPoints | B::DirtyInstancer |
                                B::DirtyInstanceIndex | B::DirtyTopology;
    for (const PrimPath& id : tracker.GetDirtyPrims(PrimKind::Rprim)) {
      if (tracker.GetDirtyBits(PrimKind::Rprim, id) & placement) _primBounds[id] = PrimWorldBounds(id);
    }
    rebuilt = _primBounds.size() != _index->GetRprimCount();
  }
  if (rebuilt) {
    const std::vector<PrimPath> ids = _index->GetRprimIds();
    _primBounds.clear();
    _primBounds.reserve(ids.size());
    for (const PrimPath& id : ids) _primBounds.emplace(id, PrimWorldBounds(id));
  }
  _bounds = Range3d();
  for (const auto& [id, box] : _primBounds) {
    if (!box.IsEmpty()) {
      _bounds.Extend(box.min);
      _bounds.Extend(box.max);
    }
  }
  _boundsSerial = _index->GetSerial();
  _boundsState = tracker.GetSceneStateVersion();
  return _bounds;
}

Expected<PrimPath> Host::ResolveCamera(const std::string& spec) const {
  const auto& t = CameraTokens();
  std::vector<std::pair<int, PrimPath>> cams;
  for (const PrimPath& id : _index->GetSprimIds(PrimTypeTokens().camera)) {
    cams.push_back({ValueGetOr(_scene->GetCameraParamValue(id, t.sourceIndex), 0), id});
  }
  std::stable_sort(cams.begin(), cams.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (spec.empty()) return cams.empty() ? PrimPath() : cams.front().second;
  const bool numeric = !spec.empty() && std::all_of(spec.begin(), spec.end(), [](char c) { return c >= '0' && c <= '9'; });
  for (const auto& [index, id] : cams) {
    if (numeric && std::to_string(index) == spec) return id;
    if (!numeric && ValueGetOr(_scene->GetCameraParamValue(id, t.sourceName), std::string()) == spec) return id;
  }
  return MakeError(ErrorCode::InvalidValue, "no camera '" + spec + "' in the scene (" + std::to_string(cams.size()) + " cameras)",
                   _file, "/cameras");
}

Expected<Frame> Host::Render(const RenderOptions& options) {
  if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384) {
    return MakeError(ErrorCode::InvalidValue, "image size must be 1..16384 pixels");
  }
  const auto& aovTokens = AovTokens();
  const auto& types = PrimTypeTokens();
  // Color settings are checked here, before any work, so a bad config is a clear error.
  auto color = color::ResolveColorSettings(options.ocioConfig, options.workingSpace, options.display, options.view);
  if (!color) return color.error();
  ApplyRenderSettings(*_renderer, options);

  // Render buffers, one per requested AOV.
  struct AovSpec {
    Token name;
    AovFormat format;
    std::vector<std::string> channels;
  };
  std::vector<AovSpec> specs;
  for (const std::string& a : options.aovs) {
    if (a == "color") specs.push_back({aovTokens.color, AovFormat::Float32x4, {"R", "G", "B", "A"}});
    else if (a == "depth") specs.push_back({aovTokens.depth, AovFormat::Float32, {"Z"}});
    else if (a == "normal") specs.push_back({aovTokens.normal, AovFormat::Float32x3, {"N.X", "N.Y", "N.Z"}});
    else if (a == "primId") specs.push_back({aovTokens.primId, AovFormat::Int32, {"primId"}});
    else return MakeError(ErrorCode::InvalidValue, "unknown AOV '" + a + "' (color, depth, normal, primId)");
  }
  if (options.displayColor) {
    const bool hasColor = std::any_of(specs.begin(), specs.end(), [&](const AovSpec& s) { return s.name == aovTokens.color; });
    if (!hasColor) specs.push_back({aovTokens.color, AovFormat::Float32x4, {"R", "G", "B", "A"}});
    specs.push_back({aovTokens.displayColor, AovFormat::Float32x4, {"R", "G", "B", "A"}});
  }
  AovBindingVector bindings;
  const PrimPath renderRoot = PrimPath::AbsoluteRoot().AppendChild("Render");
  for (const AovSpec& s : specs) {
    const PrimPath id = renderRoot.AppendChild(s.name);
    if (!_index->GetBprim(types.renderBuffer, id)) _index->InsertBprim(types.renderBuffer, nullptr, id);
    auto* rb = dynamic_cast<RenderBuffer*>(_index->GetBprim(types.renderBuffer, id));
    if (!rb || !rb->Allocate(options.width, options.height, s.format, false)) {
      return MakeError(ErrorCode::Unsupported, "the render delegate cannot allocate AOV '" + s.name.GetString() + "'");
    }
    bindings.push_back({s.name, id, nullptr, {}});
  }

  // Camera: --orbit, else a named/indexed glTF camera, else the first glTF camera, else
  // one framing the scene bounds.
  RenderTask::Params params;
  params.viewport = {0, 0, options.width, options.height};
  params.aovBindings = bindings;
  Frame frame;
  const double aspect = double(options.width) / double(options.height);
  const Range3d bounds = ComputeWorldBounds();
  const glm::dvec3 center = bounds.IsEmpty() ? glm::dvec3(0.0) : (bounds.min + bounds.max) * 0.5;
  const double radius = bounds.IsEmpty() ? 1.0 : std::max(1e-6, glm::length(bounds.max - bounds.min) * 0.5);
  auto lookFrom = [&](const glm::dvec3& eye, const glm::dvec3& target, double yfovDeg) {
    params.viewMatrix = glm::lookAt(eye, target, glm::dvec3(0, 1, 0));
    const double dist = glm::length(eye - target);
    const double znear = std::max(dist - radius * 1.5, std::max(1e-4, dist * 1e-3));
    params.projectionMatrix = glm::perspective(glm::radians(yfovDeg), aspect, znear, dist + radius * 2.0);
  };
  if (options.orbit) {
    // model-viewer: theta = azimuth around +Y from +Z toward +X, phi = polar angle from +Y.
    const glm::dvec3 target = options.target ? *options.target : center;
    const double theta = glm::radians(options.orbit->x), phi = glm::radians(options.orbit->y), r = options.orbit->z;
    if (!(r > 0.0)) return MakeError(ErrorCode::InvalidValue, "--orbit radius must be > 0");
    const glm::dvec3 eye = target + r * glm::dvec3(std::sin(phi) * std::sin(theta), std::cos(phi), std::sin(phi) * std::cos(theta));
    lookFrom(eye, target, options.yfovDegrees);
    frame.cameraDescription = "orbit";
  } else {
    auto cam = ResolveCamera(options.camera);
    if (!cam) return cam.error();
    if (!cam->IsEmpty()) {
      params.cameraId = *cam;
      frame.cameraDescription = cam->GetString();
    } else {
      // Frame the bounding sphere from the front, slightly above (theta 0, phi 75 degrees).
      const double fov = glm::radians(options.yfovDegrees);
      const double dist = radius / std::sin(std::min(fov, fov * aspect) * 0.5) * 1.05;
      const double phi = glm::radians(75.0);
      lookFrom(center + dist * glm::dvec3(0.0, std::cos(phi), std::sin(phi)), center, options.yfovDegrees);
      frame.cameraDescription = "automatic";
    }
  }
  if (!_task) _task = std::make_unique<RenderTask>(params);
  else _task->SetParams(params);
  _engine.Execute(*_index, {_task.get()});
  // The sync consumed the dirty bits the bounds were brought up to date with.
  if (_boundsState != 0) _boundsState = _index->GetChangeTracker().GetSceneStateVersion();
  {
    // An environment that could not be read fails the render (the delegate reports it).
    const auto stats = _renderer->GetRenderStats();
    auto stat = [&](const char* k) { auto it = stats.find(k); return it == stats.end() ? Value() : it->second; };
    const std::string envError = ValueGetOr(stat("environmentError"), std::string());
    if (!envError.empty()) return MakeError(ErrorCode::ImageIO, envError);
    frame.referenceSamples = options.referenceSamples > 0 ? ValueGetOr(stat("referenceSamples"), 0) : 0;
    frame.referenceNoise = options.referenceSamples > 0 ? ValueGetOr(stat("referenceNoise"), 0.0) : 0.0;
    frame.referenceRelativeNoise = options.referenceSamples > 0 ? ValueGetOr(stat("referenceRelativeNoise"), 0.0) : 0.0;
  }
  frame.workingSpace = color->workingSpace;
  frame.display = color->display;
  frame.view = color->view;
  frame.width = options.width;
  frame.height = options.height;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    auto* rb = dynamic_cast<RenderBuffer*>(_index->GetBprim(types.renderBuffer, bindings[i].renderBufferId));
    const void* data = rb ? rb->Map() : nullptr;
    if (!data) return MakeError(ErrorCode::Unsupported, "AOV '" + specs[i].name.GetString() + "' was not rendered");
    Frame::Aov aov;
    aov.name = specs[i].name.GetString();
    aov.channels = AovFormatChannels(specs[i].format);
    aov.pixels.resize(std::size_t(options.width) * options.height * aov.channels);
    // Render buffers are bottom-up (GL); images are top-down.
    for (int y = 0; y < options.height; ++y) {
      const std::size_t rowValues = std::size_t(options.width) * aov.channels;
      const std::size_t src = std::size_t(options.height - 1 - y) * rowValues, dst = std::size_t(y) * rowValues;
      if (specs[i].format == AovFormat::Int32) {
        const auto* ints = static_cast<const std::int32_t*>(data);
        for (std::size_t k = 0; k < rowValues; ++k) aov.pixels[dst + k] = float(ints[src + k]);
      } else {
        const auto* floats = static_cast<const float*>(data);
        std::copy(floats + src, floats + src + rowValues, aov.pixels.begin() + std::ptrdiff_t(dst));
      }
    }
    rb->Unmap();
    frame.aovs.push_back(std::move(aov));
  }
  return frame;
}

}  // namespace hdgltf::cli

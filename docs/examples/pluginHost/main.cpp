// A minimal pipeline host: it links only the hdgltf core library (hdgltf::schema) and reaches
// the glTF scene delegate and the OpenGL render delegate through the plugin registry
// ($HDGLTF_PLUGINPATH, then the install location). Usage:
//   HDGLTF_PLUGINPATH=<prefix>/lib/hdgltf/plugins plugin_host scene.glb out.ppm
#include <cstdio>
#include <fstream>
#include <string>

#include "hdgltf/schema/engine.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/tokens.h"

using namespace hdgltf;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: plugin_host SCENE.(gltf|glb) OUT.ppm\n");
    return 2;
  }
  const std::string input = argv[1];
  PluginRegistry& registry = PluginRegistry::GetInstance();

  // 1. The scene delegate registered for the file's extension (plugInfo.json).
  auto sceneType = registry.FindSceneDelegateForExtension(input.substr(input.find_last_of('.') + 1));
  if (!sceneType) return std::fprintf(stderr, "%s\n", sceneType.error().ToString().c_str()), 1;
  auto scene = registry.CreateSceneDelegate(sceneType->typeName);
  if (!scene) return std::fprintf(stderr, "%s\n", scene.error().ToString().c_str()), 1;
  SceneSource source;
  source.path = input;
  if (auto ok = (*scene)->Load(source, {}); !ok) return std::fprintf(stderr, "%s\n", ok.error().ToString().c_str()), 1;

  // 2. The highest-priority render delegate.
  auto renderType = registry.FindRenderDelegate();
  if (!renderType) return std::fprintf(stderr, "%s\n", renderType.error().ToString().c_str()), 1;
  auto renderer = registry.CreateRenderDelegate(renderType->typeName);
  if (!renderer) return std::fprintf(stderr, "%s\n", renderer.error().ToString().c_str()), 1;
  if (auto ok = (*renderer)->Initialize(); !ok) return std::fprintf(stderr, "%s\n", ok.error().ToString().c_str()), 1;

  {
    // 3. Populate a render index, add render buffers, run the engine.
    RenderIndex index(**renderer);
    (*scene)->Populate(index);
    const int width = 256, height = 256;
    const auto& types = PrimTypeTokens();
    const auto& aovs = AovTokens();
    const PrimPath color = PrimPath::Parse("/Render/color").value();
    const PrimPath display = PrimPath::Parse("/Render/displayColor").value();
    for (const PrimPath& id : {color, display}) {
      index.InsertBprim(types.renderBuffer, nullptr, id);
      dynamic_cast<RenderBuffer*>(index.GetBprim(types.renderBuffer, id))->Allocate(width, height, AovFormat::Float32x4, false);
    }
    RenderTask::Params params;
    const auto cameras = index.GetSprimIds(types.camera);
    if (cameras.empty()) return std::fprintf(stderr, "%s: the scene has no camera\n", input.c_str()), 1;
    params.cameraId = cameras.front();
    params.viewport = {0, 0, width, height};
    params.aovBindings = {{aovs.color, color, nullptr, {}}, {aovs.displayColor, display, nullptr, {}}};
    RenderTask task(params);
    Engine engine;
    engine.Execute(index, {&task});

    // 4. The display-referred AOV (the render delegate ran the OCIO view) as a binary PPM.
    auto* buffer = dynamic_cast<RenderBuffer*>(index.GetBprim(types.renderBuffer, display));
    const float* px = static_cast<const float*>(buffer->Map());
    if (!px) return std::fprintf(stderr, "no pixels\n"), 1;
    std::ofstream out(argv[2], std::ios::binary);
    out << "P6\n" << width << " " << height << "\n255\n";
    for (int y = height - 1; y >= 0; --y) {  // render buffers are bottom-up
      for (int x = 0; x < width; ++x) {
        for (int c = 0; c < 3; ++c) {
          const float v = px[(std::size_t(y) * width + x) * 4 + c];
          out.put(char(v <= 0.0f ? 0 : v >= 1.0f ? 255 : int(v * 255.0f + 0.5f)));
        }
      }
    }
    buffer->Unmap();
    std::printf("plugin_host: %s -> %s (%s, %s, %zu prims synced)\n", input.c_str(), argv[2],
                sceneType->typeName.GetText(), renderType->typeName.GetText(), engine.GetLastSyncCount());
  }  // the index (and its prims) go before the render delegate
  return 0;
}

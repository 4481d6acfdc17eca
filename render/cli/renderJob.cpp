#include "renderJob.h"

#include <chrono>
#include <filesystem>

#include "imageOutput.h"

namespace hdgltf::cli {

Expected<void> CheckRenderOutput(const std::string& output) {
  const std::string ext = std::filesystem::path(output).extension().string();
  if (ext != ".png" && ext != ".exr") return MakeError(ErrorCode::InvalidValue, "output must end in .png or .exr", output);
  return {};
}

Expected<RenderJobResult> RunRenderJob(Host& host, RenderJob job) {
  if (auto ok = CheckRenderOutput(job.output); !ok) return ok.error();
  const bool png = std::filesystem::path(job.output).extension() == ".png";
  RenderOptions& options = job.options;
  // PNG needs only the color AOV and its display-referred version; EXR only what was asked.
  options.displayColor = png;
  if (png) options.aovs = {"color"};
  job.load.prefetchImages = true;  // a render follows: decode while the GL context is made
  RenderJobResult result;
  using Clock = std::chrono::steady_clock;
  auto mark = Clock::now();
  auto lap = [&mark] {
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - mark).count();
    mark = now;
    return s;
  };
  // The render delegate and what the settings alone decide (environment, color) are made
  // while the scene loads, and so is the image codec the output is written with: the open
  // phase includes them.
  if (auto ok = host.OpenForRender(job.source, job.load, options, /*writesImages=*/true); !ok) return ok.error();
  result.seconds.open = lap();
  if (auto ok = host.UseRenderer(); !ok) return ok.error();
  result.seconds.renderer = lap();
  auto frame = host.Render(options);
  if (!frame) return frame.error();
  result.seconds.render = lap();
  for (const Diagnostic& d : host.GetSceneDelegate()->GetDiagnostics()) result.diagnostics.push_back(d.ToString());
  result.stats = host.GetRenderDelegate()->GetRenderStats();
  if (auto it = result.stats.find("errors"); it != result.stats.end()) {
    const std::string text = ValueGetOr(it->second, std::string());
    std::size_t b = 0;
    while (b < text.size()) {
      std::size_t e = text.find('\n', b);
      if (e == std::string::npos) e = text.size();
      if (e > b) result.warnings.push_back(text.substr(b, e - b));
      b = e + 1;
    }
  }

  // PNG: the display-referred AOV (OCIO display/view on the GPU). EXR: scene-linear AOVs in
  // the working space, with the color space in the metadata.
  std::vector<io::ImageLayer> layers;
  for (const auto& a : frame->aovs) {
    const bool display = a.name == "displayColor";
    if (png != display) continue;
    io::ImageLayer l;
    l.name = a.name;
    l.channels = a.channels;
    l.pixels = a.pixels;
    if (a.name == "color" || display) l.channelNames = {"R", "G", "B", "A"};
    else if (a.name == "depth") l.channelNames = {"Z"};
    else if (a.name == "normal") l.channelNames = {"N.X", "N.Y", "N.Z"};
    else l.channelNames = {a.name};
    layers.push_back(std::move(l));
  }
  const std::map<std::string, std::string> metadata = {
      {"hdgltf:camera", frame->cameraDescription},
      {"hdgltf:input", job.inputLabel},
      {"hdgltf:msaa", std::to_string(options.referenceSamples > 0 ? 1 : options.msaa)},
      {"hdgltf:ocioConfig", options.ocioConfig},
      {"hdgltf:view", frame->view},
      {"hdgltf:display", frame->display},
      {"hdgltf:environment", options.environmentMap.empty() ? std::string("<default>") : options.environmentMap},
      {"hdgltf:environmentIntensity", std::to_string(options.environmentIntensity)},
      {"hdgltf:environmentRotation", std::to_string(options.environmentRotation)},
      {"hdgltf:quality", "cube " + std::to_string(options.environmentCubeSize) + ", samples " +
                             std::to_string(options.environmentSamples) + ", specular samples " +
                             std::to_string(options.environmentSpecularSamples) + ", lut " + std::to_string(options.brdfLutSize) +
                             (options.sampleShading ? ", per-sample shading" : ", per-pixel shading") +
                             (options.iblMultiScatter ? ", IBL multiple scattering" : "")},
      {"hdgltf:reference", options.referenceSamples > 0 ? std::to_string(frame->referenceSamples) + " samples, noise " +
                                                              std::to_string(frame->referenceNoise) + " (relative " +
                                                              std::to_string(frame->referenceRelativeNoise) + ")" +
                                                              (options.referenceNoiseTarget > 0.0f
                                                                   ? ", target " + std::to_string(options.referenceNoiseTarget)
                                                                   : std::string())
                                                        : std::string("off")}};
  if (auto ok = io::WriteImage(job.output, frame->width, frame->height, layers, metadata, frame->workingSpace); !ok) {
    return ok.error();
  }
  result.seconds.write = lap();
  result.frame = std::move(*frame);
  return result;
}

}  // namespace hdgltf::cli

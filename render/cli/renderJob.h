#pragma once
// One render as `hdgltf render` and `hdgltf batch` both run it: load the scene into a host
// (reusing its render delegate, with its programs, environments and color processors, when
// it has one), render, and write the image atomically (atomicFile.h). Both commands go
// through here, so a batch job's file is byte-identical to the same `hdgltf render`.
//   cli::RenderJob job;  job.source.path = "a.glb";  job.output = "a.png";
//   auto done = cli::RunRenderJob(host, job);   // host: a cli::Host, kept between jobs
#include <map>
#include <string>
#include <vector>

#include "hdgltf/schema/result.h"
#include "hdgltf/schema/sceneDelegate.h"
#include "host.h"

namespace hdgltf::cli {

struct RenderJob {
  SceneSource source;        ///< the scene (path; bytes for the embedded demo)
  std::string inputLabel;    ///< recorded as hdgltf:input in EXR metadata
  std::string output;        ///< .png (display-referred) or .exr (scene-linear AOVs)
  RenderOptions options;
  SceneLoadOptions load;     ///< scene, time, image cache; prefetchImages is set here
};

struct RenderJobResult {
  Frame frame;                          ///< the pixels written
  std::vector<std::string> diagnostics; ///< the scene delegate's, one line each
  std::vector<std::string> warnings;    ///< the render delegate's errors met so far (one line each)
  std::map<std::string, Value> stats;   ///< the render delegate's statistics after the render
  /// Wall time of each phase, in seconds: loading and translating the scene while the render
  /// delegate is made and prepared (Host::OpenForRender), populating its index
  /// (UseRenderer; making the delegate too if that failed before), the frame (sync, upload,
  /// draw, readback: Host::Render) and writing the file.
  struct Phases {
    double open = 0, renderer = 0, render = 0, write = 0;
  } seconds;
};

/// The output's kind from its extension: ".png" or ".exr", else an error naming the file.
Expected<void> CheckRenderOutput(const std::string& output);

/// Loads, renders and writes one job. Errors name the file (and the JSON pointer for scene
/// errors); the output is then left as it was.
Expected<RenderJobResult> RunRenderJob(Host& host, RenderJob job);

}  // namespace hdgltf::cli

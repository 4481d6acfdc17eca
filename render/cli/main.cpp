// hdgltf: command-line host. Exit codes: 0 success, 1 the input or the render failed,
// 2 usage error. Errors go to stderr, one line each, naming the file and JSON pointer.
#include <chrono>
#include <cstdio>
#include <memory>
#include <cstdlib>
#include <malloc.h>
#include <filesystem>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "hdgltf/schema/tokens.h"
#include "batchCommand.h"
#include "bench.h"
#include "convert.h"
#include "inspect.h"
#include "host.h"
#include "renderJob.h"

extern const std::uint8_t kHdgltfDemoScene[];
extern const std::size_t kHdgltfDemoSceneSize;

namespace {

using namespace hdgltf;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

int Fail(const Error& e) {
  std::cerr << "hdgltf: " << e.ToString() << "\n";
  return kExitFailed;
}

SceneSource SourceFor(const std::string& input) {
  SceneSource src;
  if (input.empty()) {
    // The embedded demo: bytes compiled into the binary, no file access at all.
    src.path = "<embedded>/demo.glb";
    src.bytes = std::make_shared<std::vector<std::uint8_t>>(kHdgltfDemoScene, kHdgltfDemoScene + kHdgltfDemoSceneSize);
  } else {
    src.path = input;
  }
  return src;
}

int RunRender(const std::string& input, const std::string& output, cli::RenderOptions options, const std::string& scene,
              const std::string& variant, double time, int refineLevel, const std::string& orbit, const std::string& target,
              bool quiet) {
  const auto start = std::chrono::steady_clock::now();
  auto parse3 = [](const std::string& s, glm::dvec3& out) {
    return std::sscanf(s.c_str(), "%lf,%lf,%lf", &out.x, &out.y, &out.z) == 3;
  };
  if (!orbit.empty()) {
    glm::dvec3 o;
    if (!parse3(orbit, o)) {
      std::cerr << "hdgltf: --orbit expects THETA,PHI,RADIUS\n";
      return kExitUsage;
    }
    options.orbit = o;
  }
  if (!target.empty()) {
    glm::dvec3 t;
    if (!parse3(target, t)) {
      std::cerr << "hdgltf: --target expects X,Y,Z\n";
      return kExitUsage;
    }
    options.target = t;
  }
  if (auto ok = cli::CheckRenderOutput(output); !ok) {
    std::cerr << "hdgltf: " << output << ": output must end in .png or .exr\n";
    return kExitUsage;
  }
  // The command ends the process: a large scene's teardown (about 2 µs per prim) is left to
  // the OS, as the image is already written (HostTeardown below).
  auto hostOwner = std::make_unique<cli::Host>(PluginRegistry::GetInstance());
  cli::Host& host = *hostOwner;
  struct HostTeardown {
    std::unique_ptr<cli::Host>& host;
    ~HostTeardown() {
      if (host && host->GetRenderIndex() && host->GetRenderIndex()->GetRprimIds().size() > 10000) (void)host.release();
    }
  } teardown{hostOwner};
  cli::RenderJob job;
  job.source = SourceFor(input);
  job.inputLabel = input.empty() ? std::string("<embedded demo>") : input;
  job.output = output;
  // --scene: an index when it is a number, else a scene name.
  if (!scene.empty()) {
    char* end = nullptr;
    const long index = std::strtol(scene.c_str(), &end, 10);
    if (end && *end == '\0' && index >= 0) job.load.sceneIndex = int(index);
    else job.load.sceneName = scene;
  }
  job.load.time = time;
  job.load.materialVariant = variant;
  options.refineLevel = refineLevel;  // the render setting, as Hydra applies refineLevel
  job.options = options;
  auto done = cli::RunRenderJob(host, job);
  if (!done) return Fail(done.error());
  for (const std::string& d : done->diagnostics) std::cerr << "hdgltf: " << d << "\n";
  for (const std::string& w : done->warnings) std::cerr << "hdgltf: warning: " << w << "\n";
  const cli::Frame* frame = &done->frame;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!quiet) {
    const auto stats = host.GetRenderDelegate()->GetRenderStats();
    auto stat = [&](const char* k) { auto it = stats.find(k); return it == stats.end() ? 0 : ValueGetOr(it->second, 0); };
    auto statD = [&](const char* k) { auto it = stats.find(k); return it == stats.end() ? 0.0 : ValueGetOr(it->second, 0.0); };
    const cli::RenderJobResult::Phases& p = done->seconds;
    std::printf("hdgltf: wrote %s (%dx%d, camera %s, %s -> %s / %s) in %.3f s (load %.3f, renderer %.3f, frame %.3f, "
                "write %.3f); %d programs compiled, %d textures "
                "(%.1f MiB, %d in one or two channels, %d finer mip levels not needed), %d draws\n",
                output.c_str(), frame->width, frame->height, frame->cameraDescription.c_str(), frame->workingSpace.c_str(),
                frame->display.c_str(), frame->view.c_str(), seconds, p.open, p.renderer, p.render, p.write,
                stat("programsCompiled"), stat("texturesUploaded"),
                statD("textureBytesUploaded") / 1048576.0, stat("texturesPacked"), stat("textureLevelsSkipped"), stat("drawCalls"));
    if (options.referenceSamples > 0) {
      std::printf("hdgltf: reference: %d samples per pixel, estimated noise %.3g (RMS standard error of the linear luminance, "
                  "%.3g of its mean)%s\n",
                  frame->referenceSamples, frame->referenceNoise, frame->referenceRelativeNoise,
                  options.referenceNoiseTarget <= 0.0f                                      ? ""
                  : frame->referenceRelativeNoise <= double(options.referenceNoiseTarget) ? "; noise target met"
                                                                                           : "; noise target not met within --reference samples");
    }
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // Scene buffers and decoded images are large and short-lived: serve every allocation of
  // 1 MiB or more with its own mapping, returned to the system when freed (glibc's dynamic
  // threshold would otherwise keep freed image-sized blocks resident in the heap).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  CLI::App app{"hdgltf: a Hydra-style glTF 2.0 pipeline (scene delegate -> render index -> OpenGL)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hdgltf 0.1.0");

  // render
  auto* render = app.add_subcommand("render", "Render a glTF file (or the embedded demo scene) to PNG or EXR");
  std::string input, output;
  cli::RenderOptions options;
  std::string sceneArg;
  double animationTime = -1.0;
  std::string orbit, target, aovList = "color";
  bool quiet = false;
  render->add_option("input", input, "scene file (.gltf/.glb); omit for the embedded demo scene");
  render->add_option("-o,--output", output, "output image (.png display-referred, .exr scene-linear)")->required();
  render->add_option("--width", options.width, "image width in pixels")->capture_default_str()->check(CLI::Range(1, 16384));
  render->add_option("--height", options.height, "image height in pixels")->capture_default_str()->check(CLI::Range(1, 16384));
  render->add_option("--camera", options.camera, "glTF camera by name or index (default: the first, else automatic)");
  auto* orbitOpt = render->add_option("--orbit", orbit, "THETA,PHI,RADIUS: model-viewer orbit (degrees, scene units)");
  render->add_option("--target", target, "X,Y,Z orbit target (default: scene bounds center)")->needs(orbitOpt);
  render->add_option("--yfov", options.yfovDegrees, "vertical field of view in degrees for orbit/automatic cameras")
      ->capture_default_str()->check(CLI::Range(1.0, 179.0));
  render->add_option("--aov", aovList, "comma-separated AOVs: color,depth,normal,primId (EXR holds all)")->capture_default_str();
  render->add_option("--msaa", options.msaa, "antialiasing samples per pixel (1 = off), each shaded: as many frames at the "
                     "sample positions")->capture_default_str()->check(CLI::Range(1, 16));
  bool pixelShading = false;
  render->add_flag("--msaa-pixel-shading", pixelShading, "shade once per pixel into the driver's multisampled targets instead "
                   "(faster; up to its limit, 4 on llvmpipe; less accurate at silhouettes and grazing rims)");
  render->add_option("--scene", sceneArg, "glTF scene by index or name (default: the asset's default scene)");
  std::string variant;
  render->add_option("--variant", variant, "material variant by name (KHR_materials_variants; `hdgltf info` lists them; "
                     "default: the default bindings)");
  render->add_option("--time", animationTime, "pose at this animation time in seconds: every animation is sampled, "
                     "skins and morph targets follow (default: the pose the nodes author)")->check(CLI::Range(0.0, 1e9));
  int refineLevel = -1;
  render->add_option("--refine-level", refineLevel, "subdivision level 0..8 for every mesh with a subdivision scheme")
      ->check(CLI::Range(0, 8));
  render->add_option("--display", options.display, "OCIO display for PNG output (default: the config's)");
  render->add_option("--view", options.view, "OCIO view, e.g. Standard, \"Khronos PBR Neutral\", \"ACES 1.0 - SDR Video\", \"Khronos SR Compat\"");
  render->add_option("--ocio-config", options.ocioConfig, "OCIO config file (default: $OCIO, else the shipped config)");
  render->add_option("--working-space", options.workingSpace, "rendering color space, e.g. lin_rec709 or acescg (default: the config's scene_linear)");
  render->add_option("--env", options.environmentMap, "equirectangular environment image (.hdr/.exr) for image-based lighting "
                     "(default: a soft sky over a warm ground)")->check(CLI::ExistingFile);
  render->add_option("--env-intensity", options.environmentIntensity, "environment radiance multiplier")
      ->capture_default_str()->check(CLI::Range(0.0f, 1e6f));
  render->add_option("--env-rotation", options.environmentRotation, "environment rotation about +Y in degrees "
                     "(0 matches the Khronos Sample Renderer's default orientation)")->capture_default_str()->check(CLI::Range(-3600.0f, 3600.0f));
  render->add_option("--env-cube-size", options.environmentCubeSize, "specular cubemap size (quality knob, power of two)")
      ->capture_default_str()->check(CLI::IsMember({16, 32, 64, 128, 256, 512, 1024, 2048}));
  render->add_option("--env-samples", options.environmentSamples, "importance samples per prefiltered texel (quality knob)")
      ->capture_default_str()->check(CLI::Range(1, 65536));
  render->add_option("--env-specular-samples", options.environmentSpecularSamples, "specular environment samples per "
                     "shaded point for the true view (quality knob; 0: the split sum)")
      ->capture_default_str()->check(CLI::Range(0, 1024));
  render->add_option("--lut-size", options.brdfLutSize, "split-sum BRDF table size (quality knob)")
      ->capture_default_str()->check(CLI::Range(8, 1024));
  render->add_option("--reference", options.referenceSamples, "brute-force reference: Monte Carlo samples per pixel "
                     "over the environment and lights (no prefiltering, no tables); prints the estimated noise")
      ->check(CLI::Range(1, 1 << 20));
  render->add_option("--reference-noise", options.referenceNoiseTarget, "with --reference: stop sampling once the "
                     "estimated noise relative to the mean luminance is at most this (e.g. 0.01); --reference is then the maximum")
      ->needs("--reference")->check(CLI::Range(1e-6f, 1.0f));
  render->add_flag("--ibl-multiscatter", options.iblMultiScatter, "environment light as the Khronos Sample Renderer "
                   "computes it: roughness-dependent Fresnel plus multiple-scattering energy (the reference mode "
                   "integrates the single-scattering glTF BRDF)");
  render->add_flag("--all-texture-levels", options.allTextureLevels, "upload every texture mip level, also those finer "
                   "than the view can sample (by default they stay on the CPU; the image is the same)");
  render->add_flag("--no-depth-prepass", options.noDepthPrepass, "shade every fragment the opaque prims rasterize, also "
                   "those a nearer one hides (by default their depth is drawn first; the image is the same)");
  render->add_flag("-q,--quiet", quiet, "print nothing on success");

  // convert
  auto* convert = app.add_subcommand("convert", "Write a scene as USD ASCII (.usda), MaterialX (.mtlx) or a JSON dump (.json); textures go to <OUT stem>_textures/");
  std::vector<std::string> convertArgs;
  std::string convertOutDir, convertFormat = "usda";
  int convertJobs = 1;
  convert->add_option("args", convertArgs, "INPUT OUT.(usda|mtlx|json), or with --out-dir: INPUTS... (files, directories, globs)")
      ->required();
  std::string convertVariant;
  convert->add_option("--variant", convertVariant, "material variant whose bindings are written (KHR_materials_variants)");
  convert->add_option("--out-dir", convertOutDir, "batch mode: write <stem>.<format> for every input into this directory");
  convert->add_option("--format", convertFormat, "batch mode output format")->check(CLI::IsMember({"usda", "mtlx", "json"}))->capture_default_str();
  convert->add_option("-j,--jobs", convertJobs, "parallel jobs (batch mode)")->capture_default_str()->check(CLI::Range(1, 64));
  // info, validate
  auto* info = app.add_subcommand("info", "What a scene holds and what rendering it needs (no rendering)");
  std::string infoInput;
  bool infoJson = false;
  info->add_option("input", infoInput, "scene file (.gltf/.glb)")->required();
  info->add_flag("--json", infoJson, "JSON on stdout");
  auto* validate = app.add_subcommand("validate", "Check scenes; exit 0 when all are valid, 1 otherwise");
  std::vector<std::string> validateInputs;
  cli::ValidateOptions validateOptions;
  validate->add_option("inputs", validateInputs, "files and directories (searched for .gltf/.glb)")->required();
  validate->add_flag("--json", validateOptions.json, "reports shaped like the official glTF-Validator's on stdout (one file: the report)");
  validate->add_option("-j,--jobs", validateOptions.jobs, "parallel jobs")->capture_default_str()->check(CLI::Range(1, 64));
  validate->add_option("--max-severity", validateOptions.maxSeverity, "the most severe level a valid file may have: "
                       "error, warning (default: only errors fail), info, hint")->capture_default_str();
  validate->add_option("--ignore", validateOptions.ignore, "drop messages with this code (repeatable)");

  // batch
  auto* batch = app.add_subcommand("batch", "Run a manifest of render and convert jobs (JSON Lines; docs/batch.md) in one process");
  cli::BatchCommandOptions batchOptions;
  batch->add_option("manifest", batchOptions.manifest, "JSON Lines: {\"input\": ..., \"output\": ..., render options...} per line")
      ->required()->check(CLI::ExistingFile);
  batch->add_option("--shard", batchOptions.shard, "K/N: only the jobs whose index is K modulo N; slurm: K and N from "
                    "SLURM_ARRAY_TASK_ID/_COUNT (an sbatch --array task)");
  batch->add_flag("--skip-existing", batchOptions.skipExisting, "skip jobs whose output exists and whose sidecar "
                  "(OUTPUT.hdgltf.json) records the same options and the file's SHA-256");
  batch->add_option("--report", batchOptions.report, "write a JSON report: per job status, error, time, SHA-256");
  batch->add_option("--image-cache-mib", batchOptions.imageCacheMiB, "decoded images kept between jobs (MiB)")
      ->capture_default_str()->check(CLI::Range(0, 1 << 20));
  batch->add_option("--env-cache-mib", batchOptions.environmentCacheMiB, "prepared environments kept besides the current one (MiB)")
      ->capture_default_str()->check(CLI::Range(0, 1 << 20));
  batch->add_flag("--list", batchOptions.list, "print the shard's jobs (index, line, input, output) and exit");
  batch->add_flag("-q,--quiet", batchOptions.quiet, "no progress lines");

  // bench
  auto* bench = app.add_subcommand("bench", "Benchmarks: subdivision (time vs error over levels, uniform vs adaptive); load (load/translate phases and peak memory); render (quality knobs: time vs error against the reference mode); scale (generated scenes of 10^3..10^6 nodes: time and memory per node, one edit)");
  cli::BenchOptions benchOptions;
  bench->add_option("what", benchOptions.what, "the sweep to run: subdivision, load, render, scale or batch")->capture_default_str();
  bench->add_option("--count", benchOptions.batchJobs, "batch: renders to run")->capture_default_str()->check(CLI::Range(1, 100000));
  bench->add_option("--slurm-array", benchOptions.slurmArray, "batch: also as a Slurm job array of N tasks (a running cluster; testenv/slurm/bench.sh)")->check(CLI::Range(1, 1000));
  bench->add_option("--slurm-script", benchOptions.slurmScript, "batch: the sbatch script for --slurm-array (testenv/slurm/render-array.sbatch)");
  bench->add_option("--scale-max", benchOptions.scaleMax, "scale: largest generated scene in nodes (10^3 steps of 10x)")->capture_default_str()->check(CLI::Range(1000LL, 10000000LL));
  bench->add_flag("--scale-edit-only", benchOptions.scaleEditOnly, "scale: only the transform edits in the 10^5-node scene (no sweep)");
  bench->add_option("--max-level", benchOptions.maxLevel, "highest refinement level")->capture_default_str()->check(CLI::Range(1, 8));
  bench->add_option("--repeats", benchOptions.repeats, "runs per measurement (the median is reported)")->capture_default_str()->check(CLI::Range(1, 1000));
  bench->add_option("--input", benchOptions.input, "subdivision: also sweep this asset's largest mesh (Loop); load: measure this asset and 1..64 copies of it");
  bench->add_option("--plot", benchOptions.plot, "write the time/error plot to this PNG");
  bench->add_option("--table", benchOptions.table, "write the markdown table to this file");
  bench->add_option("--env", benchOptions.env, "render: environment image for every scene (default: the default environment)");
  bench->add_option("--width", benchOptions.width, "render: image width")->capture_default_str()->check(CLI::Range(8, 4096));
  bench->add_option("--height", benchOptions.height, "render: image height")->capture_default_str()->check(CLI::Range(8, 4096));
  bench->add_option("--reference", benchOptions.referenceSamples, "render: reference-mode samples per pixel")
      ->capture_default_str()->check(CLI::Range(4, 1 << 20));
  bench->add_flag("--quick", benchOptions.quick, "render: only the default, low and high settings");
  bench->add_flag("--with-generated", benchOptions.withGenerated, "render: with --input, also the generated scenes");
  bench->add_flag("--exact", benchOptions.exact, "render: the fast path against the exact integral on spheres (docs/rendering.md#exact-integral)");
  bench->add_option("--exact-env", benchOptions.exactEnvs, "render --exact: captured HDRIs to add to the synthetic environments (repeatable)");
  bench->add_option("--exact-material", benchOptions.exactMaterials, "render --exact: only these materials (e.g. \"metal r0.30\"; repeatable)");
  bench->add_flag("--exact-real-only", benchOptions.exactRealOnly, "render --exact: skip the synthetic environments");
  bench->add_option("--exact-size", benchOptions.exactSize, "render --exact: image size")->capture_default_str()->check(CLI::Range(16, 1024));
  bench->add_option("--exact-stride", benchOptions.exactStride, "render --exact: compare every Nth pixel in x and y")->capture_default_str()->check(CLI::Range(1, 64));
  bench->add_option("--exact-reference", benchOptions.exactReference, "render --exact: also the reference mode at N samples per pixel (0: no)")->capture_default_str()->check(CLI::Range(0, 65536));
  bench->add_option("--exact-cube-size", benchOptions.exactCubeSize, "render --exact: the fast path's --env-cube-size")->capture_default_str()->check(CLI::Range(16, 2048));
  bench->add_option("--exact-samples", benchOptions.exactSamples, "render --exact: the fast path's --env-samples")->capture_default_str()->check(CLI::Range(1, 65536));
  bench->add_option("--exact-export", benchOptions.exactExport, "render --exact: also write each case's sphere scene to DIR/MATERIAL.glb");
  bench->add_option("--exact-dump", benchOptions.exactDump,
                    "render --exact: also write each case's compared pixels to DIR/ENV/MATERIAL.tsv (x, y, N.V, exact and fast linear RGB, display difference x 255)");
  bench->add_option("--exact-external", benchOptions.exactExternal, "render --exact: compare another renderer's images DIR/ENV/MATERIAL.png "
                    "(display-referred, Khronos SR Compat encoding) with the exact answer too");
  bench->add_option("--exact-msaa", benchOptions.exactMsaa, "render --exact: the fast path's --msaa (shaded per sample)")->capture_default_str()->check(CLI::Range(1, 16));
  bench->add_flag("--exact-msaa-pixel-shading", benchOptions.exactPixelShading, "render --exact: with --exact-msaa, shade once per pixel (--msaa-pixel-shading)");
  bench->add_option("--exact-specular-samples", benchOptions.exactSpecularSamples, "render --exact: the fast path's --env-specular-samples")->capture_default_str()->check(CLI::Range(0, 1024));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  if (*render) {
    options.aovs.clear();
    std::size_t start = 0;
    while (start <= aovList.size()) {
      std::size_t end = aovList.find(',', start);
      if (end == std::string::npos) end = aovList.size();
      if (end > start) options.aovs.push_back(aovList.substr(start, end - start));
      start = end + 1;
    }
    options.sampleShading = !pixelShading;
    if (!orbit.empty() && !options.camera.empty()) {
      std::cerr << "hdgltf: --camera and --orbit exclude each other\n";
      return kExitUsage;
    }
    return RunRender(input, output, options, sceneArg, variant, animationTime, refineLevel, orbit, target, quiet);
  }
  if (*batch) return cli::RunBatchCommand(batchOptions);
  if (*bench) {
    if (benchOptions.slurmArray > 0 && benchOptions.slurmScript.empty()) {
      std::cerr << "hdgltf: --slurm-array needs --slurm-script\n";
      return kExitUsage;
    }
    return cli::RunBench(benchOptions);
  }
  if (*info) return cli::RunInfo(infoInput, infoJson);
  if (*convert) {
    if (!convertOutDir.empty()) return cli::RunConvertBatch(convertArgs, convertOutDir, convertFormat, convertJobs);
    if (convertArgs.size() != 2) {
      std::cerr << "hdgltf: convert takes INPUT OUTPUT (or INPUTS... --out-dir DIR)\n";
      return 2;
    }
    return cli::RunConvert(convertArgs[0], convertArgs[1], convertVariant);
  }
  if (*validate) return cli::RunValidate(validateInputs, validateOptions);
  return kExitUsage;
}

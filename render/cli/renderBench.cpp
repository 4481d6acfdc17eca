// `hdgltf bench render`: the fast path's quality knobs (environment cubemap size, prefilter
// samples, per-pixel specular samples, BRDF table size, MSAA) against wall time and error, where the error is measured
// against the reference mode (brute-force Monte Carlo) of the same scene, camera and
// environment: RMSE of the linear color and the YIQ-RMS dB score of glTF render-fidelity
// tooling, both over the pixels the asset covers. Prints a markdown table and plots the
// Pareto front (time vs dB).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>


#include "bench.h"
#include "plotCanvas.h"
#include "gltfWriter.h"
#include "host.h"
#include "renderMetrics.h"

extern const std::uint8_t kHdgltfDemoScene[];
extern const std::size_t kHdgltfDemoSceneSize;

namespace hdgltf::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Knobs {
  std::string name;
  int cube, samples, lut, msaa;
  int specular = RenderOptions().environmentSpecularSamples;  ///< --env-specular-samples
  bool sampleShading = true;
};

struct Result {
  std::string scene;
  Knobs knobs;
  double ms = 0, environmentMs = 0;
  FrameError error;
};

struct Scene {
  std::string name;
  SceneSource source;
};

Knobs DefaultKnobs() {
  RenderOptions d;
  return {"default", d.environmentCubeSize, d.environmentSamples, d.brdfLutSize, d.msaa, d.environmentSpecularSamples};
}

std::vector<Knobs> Sweep(bool quick) {
  const Knobs d = DefaultKnobs();
  std::vector<Knobs> out = {d, {"low", 32, 8, 16, 1, 0}, {"high", 512, 1024, 256, 4, 256}};
  if (quick) return out;
  auto vary = [&](const char* what, std::initializer_list<int> values, int Knobs::*field) {
    for (int v : values) {
      Knobs k = d;
      k.*field = v;
      if (k.*field == d.*field) continue;
      k.name = std::string(what) + " " + std::to_string(v);
      out.push_back(k);
    }
  };
  vary("cube", {32, 64, 128, 256, 512}, &Knobs::cube);
  vary("samples", {8, 16, 32, 64, 128, 256, 1024}, &Knobs::samples);
  vary("lut", {16, 32, 64, 128, 256}, &Knobs::lut);
  vary("msaa", {1, 2, 4}, &Knobs::msaa);
  vary("specular", {0, 8, 16, 32, 64, 128}, &Knobs::specular);
  Knobs pixel = d;
  pixel.name = "msaa per-pixel shading";
  pixel.sampleShading = false;
  out.push_back(pixel);
  return out;
}

const Frame::Aov* FindAov(const Frame& f, const std::string& name) {
  for (const auto& a : f.aovs) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

Expected<Frame> RenderOnce(Host& host, const RenderOptions& options) {
  if (auto ok = host.CreateRenderer(); !ok) return ok.error();  // fresh delegate: nothing cached
  return host.Render(options);
}

void Plot(const std::vector<Result>& rows, const std::string& path) {
  const int W = 960, H = 560, L = 80, R = 250, T = 34, B = 64;
  PlotCanvas canvas(W, H);
  auto& [font, img, gray, black] = canvas;
  double tmin = 1e30, tmax = -1e30, emin = 1e30, emax = -1e30;
  for (const Result& r : rows) {
    tmin = std::min(tmin, std::log10(r.ms));
    tmax = std::max(tmax, std::log10(r.ms));
    emin = std::min(emin, r.error.yiqDb);
    emax = std::max(emax, r.error.yiqDb);
  }
  tmin = std::floor(tmin * 4) / 4;
  tmax = std::ceil(tmax * 4) / 4;
  emin = std::floor(emin / 5) * 5;
  emax = std::ceil(emax / 5) * 5;
  if (emax <= emin) emax = emin + 5;
  if (tmax <= tmin) tmax = tmin + 0.25;
  auto X = [&](double ms) { return int(L + (std::log10(ms) - tmin) / (tmax - tmin) * (W - L - R)); };
  auto Y = [&](double db) { return int(H - B - (db - emin) / (emax - emin) * (H - T - B)); };
  for (double d = tmin; d <= tmax + 1e-9; d += 0.25) {
    const int x = X(std::pow(10.0, d));
    img.Line(x, T, x, H - B, gray);
    char label[32];
    std::snprintf(label, sizeof label, "%.0f ms", std::pow(10.0, d));
    img.Text(x - 20, H - B + 20, label, 13, black);
  }
  for (double e = emin; e <= emax + 1e-9; e += 5) {
    const int y = Y(e);
    img.Line(L, y, W - R, y, gray);
    img.Text(18, y + 5, std::to_string(int(e)) + " dB", 13, black);
  }
  img.Line(L, H - B, W - R, H - B, black);
  img.Line(L, T, L, H - B, black);
  img.Text(L + 140, H - 16, "render time (median, log scale)", 15, black);
  img.Text(8, T - 12, "YIQ-RMS error vs reference (dB, lower is better)", 15, black);
  const float colors[][3] = {{0.85f, 0.2f, 0.15f}, {0.15f, 0.45f, 0.85f}, {0.2f, 0.6f, 0.25f}, {0.6f, 0.3f, 0.7f}};
  std::vector<std::string> scenes;
  for (const Result& r : rows) {
    if (std::find(scenes.begin(), scenes.end(), r.scene) == scenes.end()) scenes.push_back(r.scene);
  }
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const float* c = colors[s % 4];
    std::vector<const Result*> pts;
    for (const Result& r : rows) {
      if (r.scene == scenes[s]) pts.push_back(&r);
    }
    for (const Result* r : pts) {
      const int x = X(r->ms), y = Y(r->error.yiqDb);
      const bool isDefault = r->knobs.name == "default";
      img.Box(x - 3, y - 3, x + 3, y + 3, c, isDefault);
      if (isDefault) img.Text(x + 6, y - 4, "default", 12, c);
    }
    // The Pareto front: sorted by time, each point better than every faster one.
    std::sort(pts.begin(), pts.end(), [](const Result* a, const Result* b) { return a->ms < b->ms; });
    double best = 1e30;
    int px = -1, py = -1;
    for (const Result* r : pts) {
      if (r->error.yiqDb >= best) continue;
      best = r->error.yiqDb;
      const int x = X(r->ms), y = Y(r->error.yiqDb);
      if (px >= 0) img.Line(px, py, x, y, c);
      px = x;
      py = y;
    }
    img.Box(W - R + 20, T + 10 + int(s) * 24, W - R + 32, T + 22 + int(s) * 24, c, true);
    img.Text(W - R + 40, T + 22 + int(s) * 24, scenes[s], 14, black);
  }
  img.Text(W - R + 20, T + 30 + int(scenes.size()) * 24, "lines: Pareto fronts", 13, black);
  if (auto ok = img.Write(path); !ok) std::fprintf(stderr, "hdgltf: %s\n", ok.error().ToString().c_str());
}

}  // namespace

int RunRenderBench(const BenchOptions& o) {
  std::vector<Scene> scenes;
  const fs::path tmp = fs::temp_directory_path() / ("hdgltf-bench-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  auto generated = [&](const std::string& name, const scenegen::GltfWriter& w) {
    const fs::path p = tmp / (name + ".glb");
    w.Write(p.string());
    scenes.push_back({name, SceneSource{p.string(), nullptr, {}}});
  };
  if (!o.input.empty()) scenes.push_back({fs::path(o.input).stem().string(), SceneSource{o.input, nullptr, {}}});
  if (o.input.empty() || o.withGenerated) {
    generated("sphere grid", scenegen::BuildSphereGridScene());
    generated("alpha modes", scenegen::BuildAlphaModesScene());
  }
  const std::vector<Knobs> sweep = Sweep(o.quick);
  std::vector<Result> rows;
  std::ostringstream notes;
  for (const Scene& scene : scenes) {
    Host host(PluginRegistry::GetInstance());
    if (auto ok = host.Open(scene.source, {}); !ok) {
      std::fprintf(stderr, "hdgltf: bench: %s\n", ok.error().ToString().c_str());
      return 1;
    }
    RenderOptions base;
    base.width = o.width;
    base.height = o.height;
    base.environmentMap = o.env;
    base.aovs = {"color", "primId"};
    base.displayColor = true;
    // The reference: brute force, no MSAA (it jitters inside each pixel instead).
    RenderOptions ref = base;
    ref.referenceSamples = o.referenceSamples;
    const auto r0 = Clock::now();
    auto reference = RenderOnce(host, ref);
    if (!reference) {
      std::fprintf(stderr, "hdgltf: bench: %s: %s\n", scene.name.c_str(), reference.error().ToString().c_str());
      return 1;
    }
    const double refSeconds = std::chrono::duration<double>(Clock::now() - r0).count();
    const Frame::Aov* refColor = FindAov(*reference, "color");
    const Frame::Aov* refDisplay = FindAov(*reference, "displayColor");
    const Frame::Aov* refId = FindAov(*reference, "primId");
    if (!refColor || !refDisplay || !refId) return 1;
    char line[256];
    std::snprintf(line, sizeof line, "- %s: reference %d samples/pixel in %.1f s, estimated noise %.2e (RMS standard error of linear luminance)\n",
                  scene.name.c_str(), reference->referenceSamples, refSeconds, reference->referenceNoise);
    notes << line;
    // One untimed warm-up at the default knobs: the first render after the reference would
    // otherwise carry one-time costs (shader caches, page faults) into the first row.
    if (auto ok = host.CreateRenderer(); !ok || !host.Render(base)) return 1;
    for (const Knobs& k : sweep) {
      RenderOptions fast = base;
      fast.environmentCubeSize = k.cube;
      fast.environmentSamples = k.samples;
      fast.brdfLutSize = k.lut;
      fast.msaa = k.msaa;
      fast.environmentSpecularSamples = k.specular;
      fast.sampleShading = k.sampleShading;
      std::vector<double> times, envTimes;
      Expected<Frame> frame = MakeError(ErrorCode::None, "");
      for (int i = 0; i < std::max(1, o.repeats); ++i) {
        if (auto ok = host.CreateRenderer(); !ok) return 1;
        const auto t0 = Clock::now();
        frame = host.Render(fast);
        times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        const auto stats = host.GetRenderDelegate()->GetRenderStats();
        auto it = stats.find("environmentMs");
        envTimes.push_back(it == stats.end() ? 0.0 : ValueGetOr(it->second, 0.0));
        if (!frame) break;
      }
      if (!frame) {
        std::fprintf(stderr, "hdgltf: bench: %s: %s\n", scene.name.c_str(), frame.error().ToString().c_str());
        return 1;
      }
      std::sort(times.begin(), times.end());
      std::sort(envTimes.begin(), envTimes.end());
      Result r;
      r.scene = scene.name;
      r.knobs = k;
      r.ms = times[times.size() / 2];
      r.environmentMs = envTimes[envTimes.size() / 2];
      r.error = CompareFrames(FindAov(*frame, "color")->pixels, FindAov(*frame, "displayColor")->pixels, refColor->pixels,
                              refDisplay->pixels, refId->pixels, o.width);
      rows.push_back(r);
      std::fprintf(stderr, "hdgltf: bench: %s %s: %.1f ms, %.2f dB\n", scene.name.c_str(), k.name.c_str(), r.ms, r.error.yiqDb);
    }
  }
  fs::remove_all(tmp);
  std::ostringstream t;
  t << "| scene | knobs | cube | samples | specular | LUT | MSAA | render ms (median) | of which IBL build ms | RMSE (linear) | YIQ dB | YIQ dB interior | Pareto |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|\n";
  for (const Result& r : rows) {
    bool dominated = false;
    for (const Result& q : rows) {
      if (q.scene == r.scene && &q != &r && q.ms <= r.ms && q.error.yiqDb <= r.error.yiqDb &&
          (q.ms < r.ms || q.error.yiqDb < r.error.yiqDb)) {
        dominated = true;
      }
    }
    char buf[512];
    std::snprintf(buf, sizeof buf, "| %s | %s | %d | %d | %d | %d | %d | %.1f | %.1f | %.4f | %.2f | %.2f | %s |\n", r.scene.c_str(),
                  r.knobs.name.c_str(), r.knobs.cube, r.knobs.samples, r.knobs.specular, r.knobs.lut, r.knobs.msaa, r.ms, r.environmentMs,
                  r.error.rmseLinear, r.error.yiqDb, r.error.yiqDbInterior, dominated ? "" : "✓");
    t << buf;
  }
  t << "\n" << notes.str();
  std::fputs(t.str().c_str(), stdout);
  if (!o.table.empty()) std::ofstream(o.table) << t.str();
  if (!o.plot.empty()) Plot(rows, o.plot);
  return 0;
}

}  // namespace hdgltf::cli

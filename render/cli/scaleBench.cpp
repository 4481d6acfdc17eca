// hdgltf bench scale: cost against scene size on generated scenes (scaleScene.h): flat,
// chain and balanced-tree hierarchies of 10^3..10^6 nodes placing one shared triangle mesh,
// 100 distinct meshes, or 10^4 materials. Each measurement is a fresh process
// (`hdgltf info`, `hdgltf render` at 512x512): wall time and peak resident memory
// (getrusage of the child). The log-log slope of time against nodes is fitted per series.
// Then, in this process, the cost of one transform edit in a 10^5-node scene: the re-render
// against the first render, with the prims synced, geometry uploaded and instances rewritten.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "bench.h"
#include "host.h"
#include "plotCanvas.h"
#include "scaleScene.h"
#include "hdgltf/schema/pluginRegistry.h"

namespace hdgltf::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RunResult {
  bool ok = false;
  double seconds = 0.0;
  double peakMiB = 0.0;
};

// Runs argv as a child process (stdout/stderr discarded); wall time and the child's peak RSS.
RunResult RunChild(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* null = std::fopen("/dev/null", "w");
    if (null) {
      ::dup2(::fileno(null), 1);
      ::dup2(::fileno(null), 2);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  RunResult r;
  if (pid < 0) return r;
  int status = 0;
  struct rusage usage {};
  if (::wait4(pid, &status, 0, &usage) < 0) return r;
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.peakMiB = double(usage.ru_maxrss) / 1024.0;
  r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return r;
}

struct Row {
  std::string series;  // e.g. "flat, 1 mesh"
  std::int64_t nodes = 0;
  RunResult info, render;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

RunResult Measure(const std::vector<std::string>& args, int repeats) {
  std::vector<double> t, m;
  RunResult last;
  for (int i = 0; i < repeats; ++i) {
    last = RunChild(args);
    if (!last.ok) return last;
    t.push_back(last.seconds);
    m.push_back(last.peakMiB);
  }
  last.seconds = Median(t);
  last.peakMiB = Median(m);
  return last;
}

// Least-squares slope of log(time) against log(nodes).
double Slope(const std::vector<const Row*>& rows, bool render) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const Row* r : rows) {
    const RunResult& m = render ? r->render : r->info;
    if (!m.ok || r->nodes <= 0) continue;
    const double x = std::log10(double(r->nodes)), y = std::log10(m.seconds);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  if (n < 2) return 0.0;
  return (n * sxy - sx * sy) / std::max(1e-12, n * sxx - sx * sx);
}

void Plot(const std::vector<Row>& rows, const std::vector<std::string>& series, const std::string& path) {
  const int W = 960, H = 600, L = 80, R = 270, T = 34, B = 64;
  PlotCanvas canvas(W, H);
  auto& [font, img, gray, black] = canvas;
  double tmin = 1e30, tmax = -1e30;
  for (const Row& r : rows) {
    for (const RunResult* m : {&r.info, &r.render}) {
      if (!m->ok) continue;
      tmin = std::min(tmin, std::floor(std::log10(m->seconds)));
      tmax = std::max(tmax, std::ceil(std::log10(m->seconds)));
    }
  }
  if (tmax <= tmin) tmax = tmin + 1;
  const double nmin = 3, nmax = 6;
  auto X = [&](double nodes) { return int(L + (std::log10(nodes) - nmin) / (nmax - nmin) * (W - L - R)); };
  auto Y = [&](double s) { return int(H - B - (std::log10(s) - tmin) / (tmax - tmin) * (H - T - B)); };
  for (int e = 3; e <= 6; ++e) {
    const int x = X(std::pow(10.0, e));
    img.Line(x, T, x, H - B, gray);
    img.Text(x - 14, H - B + 20, "1e" + std::to_string(e), 13, black);
  }
  for (double e = tmin; e <= tmax + 1e-9; e += 1) {
    const int y = Y(std::pow(10.0, e));
    img.Line(L, y, W - R, y, gray);
    char label[32];
    std::snprintf(label, sizeof label, "%g s", std::pow(10.0, e));
    img.Text(14, y + 5, label, 13, black);
  }
  // The frame.
  img.Line(L, T, W - R, T, black);
  img.Line(L, H - B, W - R, H - B, black);
  img.Line(L, T, L, H - B, black);
  img.Text(L + 170, H - 16, "nodes (log scale)", 15, black);
  img.Text(8, T - 12, "wall time per process (log scale): solid render 512x512, dashed info", 15, black);
  const float colors[][3] = {{0.85f, 0.2f, 0.15f}, {0.15f, 0.45f, 0.85f}, {0.2f, 0.6f, 0.25f}, {0.6f, 0.3f, 0.7f}, {0.9f, 0.6f, 0.1f}, {0.3f, 0.3f, 0.3f}};
  for (std::size_t s = 0; s < series.size(); ++s) {
    const float* c = colors[s % 6];
    for (int which = 0; which < 2; ++which) {
      int px = -1, py = -1;
      for (const Row& r : rows) {
        if (r.series != series[s]) continue;
        const RunResult& m = which ? r.render : r.info;
        if (!m.ok) continue;
        const int x = X(double(r.nodes)), y = Y(m.seconds);
        img.Box(x - 3, y - 3, x + 3, y + 3, c, which == 1);
        if (px >= 0) {
          if (which) {
            img.Line(px, py, x, y, c);
          } else {
            for (int k = 0; k < 10; k += 2) {
              img.Line(px + (x - px) * k / 10, py + (y - py) * k / 10, px + (x - px) * (k + 1) / 10,
                                              py + (y - py) * (k + 1) / 10, c);
            }
          }
        }
        px = x;
        py = y;
      }
    }
    img.Box(W - R + 20, T + 10 + int(s) * 24, W - R + 32, T + 22 + int(s) * 24, c, true);
    img.Text(W - R + 40, T + 22 + int(s) * 24, series[s], 14, black);
  }
  if (auto ok = img.Write(path); !ok) std::fprintf(stderr, "hdgltf: %s\n", ok.error().ToString().c_str());
}

struct EditResult {
  bool ok = false;
  std::string error;
  double firstMs = 0, againMs = 0, editMs = 0;  // medians over the edits
  std::size_t synced = 0;
  int meshesUploaded = 0, batchBuilds = 0;
  double instancesUpdated = 0, redrawnPixels = 0;
};

double StatOf(RenderDelegate& d, const char* key) {
  const auto stats = d.GetRenderStats();
  auto it = stats.find(key);
  if (it == stats.end()) return 0.0;
  if (auto* i = ValueGet<int>(it->second)) return *i;
  return ValueGetOr(it->second, 0.0);
}

// Transform edits in a flat scene of `nodes` (`kEdits` of them, each moving a node near the
// middle of the grid within its instance cell and inside the scene's bounds, so the
// automatic camera stays): the re-render's cost and what it touched, with the render
// delegate's incremental redraw on or off.
EditResult MeasureEdit(const fs::path& scene, std::int64_t nodes, int width, int height, bool incremental) {
  constexpr int kEdits = 7;
  EditResult r;
  Host host(PluginRegistry::GetInstance());
  SceneSource src;
  src.path = scene.string();
  RenderOptions opts;
  opts.width = width;
  opts.height = height;
  const auto t0 = Clock::now();
  if (auto ok = host.Open(src, {}); !ok) return r.error = ok.error().ToString(), r;
  if (auto ok = host.CreateRenderer(); !ok) return r.error = ok.error().ToString(), r;
  host.GetRenderDelegate()->SetRenderSetting(Token("incrementalRedraw"), incremental);
  if (auto f = host.Render(opts); !f) return r.error = f.error().ToString(), r;
  r.firstMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  RenderDelegate& d = *host.GetRenderDelegate();
  const double uploads = StatOf(d, "meshesUploaded"), builds = StatOf(d, "batchBuilds"), updated = StatOf(d, "instancesUpdated");
  const std::int64_t side = std::int64_t(std::ceil(std::sqrt(double(nodes))));
  std::vector<double> again, edit;
  for (int e = 0; e < kEdits; ++e) {
    // The same frame again, nothing changed: the floor a re-render cannot go below here.
    const auto ta = Clock::now();
    if (auto f = host.Render(opts); !f) return r.error = f.error().ToString(), r;
    again.push_back(std::chrono::duration<double, std::milli>(Clock::now() - ta).count());
    std::int64_t col = side / 2 + 3 * e, row = std::min(side / 2 + e, (nodes - 1) / side - 1);
    while (col % 32 == 0 || col % 32 == 31) --col;
    while (row % 32 == 0 || row % 32 == 31) --row;
    const std::string node = "n" + std::to_string(row * side + col);
    const auto t1 = Clock::now();
    if (auto ok = host.GetSceneDelegate()->SetNodeLocalTransform(
            node, glm::translate(glm::dmat4(1.0), glm::dvec3(double(col) + 0.25, -double(row) + 0.1, 0.0)));
        !ok) {
      return r.error = ok.error().ToString(), r;
    }
    r.synced = host.GetRenderIndex()->GetChangeTracker().GetDirtyPrims(PrimKind::Rprim).size();
    if (auto f = host.Render(opts); !f) return r.error = f.error().ToString(), r;
    edit.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t1).count());
    r.redrawnPixels = StatOf(d, "redrawnPixels");
  }
  r.againMs = Median(again);
  r.editMs = Median(edit);
  r.meshesUploaded = int(StatOf(d, "meshesUploaded") - uploads);
  r.batchBuilds = int(StatOf(d, "batchBuilds") - builds);
  r.instancesUpdated = (StatOf(d, "instancesUpdated") - updated) / kEdits;
  r.ok = true;
  return r;
}

}  // namespace

int RunScaleBench(const BenchOptions& o) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path tmp = fs::temp_directory_path() / ("hdgltf_scalebench_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  struct Series {
    std::string name;
    scenegen::ScaleSceneSpec spec;
  };
  std::vector<Series> series;
  using H = scenegen::Hierarchy;
  for (H h : {H::Flat, H::Chain, H::Tree}) series.push_back({std::string(scenegen::HierarchyName(h)) + ", 1 mesh", {h, 0, 1, 1, 8}});
  series.push_back({"flat, 100 meshes", {H::Flat, 0, 100, 1, 8}});
  series.push_back({"flat, 10^4 materials", {H::Flat, 0, 1, 10000, 8}});
  std::vector<Row> rows;
  std::vector<std::string> names;
  for (const Series& s : series) names.push_back(s.name);
  for (const Series& s : o.scaleEditOnly ? std::vector<Series>() : series) {
    for (std::int64_t n = 1000; n <= o.scaleMax; n *= 10) {
      scenegen::ScaleSceneSpec spec = s.spec;
      spec.nodes = n;
      const fs::path file = tmp / "scene.gltf";
      if (!scenegen::WriteScaleScene(spec, file.string())) {
        std::fprintf(stderr, "hdgltf: bench scale: cannot write %s\n", file.c_str());
        return 1;
      }
      Row row;
      row.series = s.name;
      row.nodes = n;
      const int repeats = n >= 100000 ? 1 : o.repeats;
      row.info = Measure({self.string(), "info", file.string()}, repeats);
      row.render = Measure({self.string(), "render", file.string(), "-o", (tmp / "out.png").string(), "--width",
                            std::to_string(o.width), "--height", std::to_string(o.height)}, repeats);
      std::fprintf(stderr, "%s %lld: info %.2f s %.0f MiB, render %.2f s %.0f MiB%s\n", s.name.c_str(), (long long)n, row.info.seconds,
                   row.info.peakMiB, row.render.seconds, row.render.peakMiB, row.info.ok && row.render.ok ? "" : " (FAILED)");
      rows.push_back(row);
    }
  }
  std::ostringstream t;
  if (!rows.empty()) t << "| series | nodes | info s | info µs/node | info peak MiB | render " << o.width << "² s | render µs/node | render peak MiB | render KiB/node |\n"
    << "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  int status = 0;
  for (const Row& r : rows) {
    char buf[512];
    if (!r.info.ok || !r.render.ok) status = 1;
    auto cell = [](const RunResult& m, const char* fmt, double v) {
      char b[64];
      if (!m.ok) return std::string("FAILED");
      std::snprintf(b, sizeof b, fmt, v);
      return std::string(b);
    };
    std::snprintf(buf, sizeof buf, "| %s | %lld | %s | %s | %s | %s | %s | %s | %s |\n", r.series.c_str(), (long long)r.nodes,
                  cell(r.info, "%.2f", r.info.seconds).c_str(), cell(r.info, "%.1f", 1e6 * r.info.seconds / double(r.nodes)).c_str(),
                  cell(r.info, "%.0f", r.info.peakMiB).c_str(), cell(r.render, "%.2f", r.render.seconds).c_str(),
                  cell(r.render, "%.1f", 1e6 * r.render.seconds / double(r.nodes)).c_str(), cell(r.render, "%.0f", r.render.peakMiB).c_str(),
                  cell(r.render, "%.2f", 1024.0 * r.render.peakMiB / double(r.nodes)).c_str());
    t << buf;
  }
  if (!rows.empty()) t << "\nLog-log slope of wall time against nodes (1 = constant time per node; fitted over 10^4..10^" << int(std::log10(double(o.scaleMax)) + 0.5)
    << ", where the fixed start-up cost no longer dominates):\n\n| series | info slope | render slope |\n|---|---:|---:|\n";
  for (const std::string& name : rows.empty() ? std::vector<std::string>() : names) {
    std::vector<const Row*> sel;
    for (const Row& r : rows) {
      if (r.series == name && r.nodes >= 10000) sel.push_back(&r);
    }
    char buf[256];
    std::snprintf(buf, sizeof buf, "| %s | %.2f | %.2f |\n", name.c_str(), Slope(sel, false), Slope(sel, true));
    t << buf;
  }
  // One transform edit in a 10^5-node flat scene.
  {
    scenegen::ScaleSceneSpec spec{H::Flat, std::min<std::int64_t>(100000, o.scaleMax), 1, 1, 8};
    const fs::path file = tmp / "edit.gltf";
    scenegen::WriteScaleScene(spec, file.string());
    t << "\nTransform edits in the " << spec.nodes << "-node flat scene (in one process, " << o.width << "x" << o.height
      << ", 4x MSAA; medians of 7 edits, each of a node near the grid's middle, and of the frames before them):\n\n"
      << "| redraw | first render (load included) | unchanged frame | re-render after an edit | edit / first | pixels redrawn | "
         "rprims synced | geometry uploads | batch rebuilds | instance records per edit |\n"
      << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (bool incremental : {true, false}) {
      const EditResult e = MeasureEdit(file, spec.nodes, o.width, o.height, incremental);
      if (!e.ok) {
        std::fprintf(stderr, "hdgltf: bench scale: edit: %s\n", e.error.c_str());
        status = 1;
        continue;
      }
      char buf[512];
      std::snprintf(buf, sizeof buf, "| %s | %.0f ms | %.1f ms | %.1f ms | **%.2f %%** | %.0f | %zu | %d | %d | %.0f |\n",
                    incremental ? "incremental (default)" : "full (`incrementalRedraw` off)", e.firstMs, e.againMs, e.editMs,
                    100.0 * e.editMs / std::max(1e-9, e.firstMs), e.redrawnPixels, e.synced, e.meshesUploaded, e.batchBuilds,
                    e.instancesUpdated);
      t << buf;
    }
  }
  fs::remove_all(tmp, ec);
  std::printf("%s", t.str().c_str());
  if (!o.table.empty()) std::ofstream(o.table) << t.str();
  if (!o.plot.empty() && !rows.empty()) Plot(rows, names, o.plot);
  return status;
}

}  // namespace hdgltf::cli

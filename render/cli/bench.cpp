#include "bench.h"
#include "plotCanvas.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <tuple>
#include <sstream>


#include "gltfWriter.h"
#include "recordingDelegate.h"
#include "hdgltf/schema/pluginRegistry.h"
#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/tokens.h"
#include "subdivision.h"

namespace hdgltf::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Medians of two functions timed alternately (A B A B ...), so both see the same machine state.
std::pair<double, double> MedianMsInterleaved(int repeats, const std::function<void()>& a, const std::function<void()>& b) {
  std::vector<double> ta, tb;
  for (int i = 0; i < repeats; ++i) {
    auto t0 = Clock::now();
    a();
    auto t1 = Clock::now();
    b();
    auto t2 = Clock::now();
    ta.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    tb.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::sort(ta.begin(), ta.end());
  std::sort(tb.begin(), tb.end());
  return {ta[ta.size() / 2], tb[tb.size() / 2]};
}

double MedianMs(int repeats, const std::function<void()>& fn) {
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    const auto a = Clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

struct Case {
  std::string name;
  osd::SubdivInput input;
};

osd::SubdivInput FromPoly(const scenegen::PolyMesh& m) {
  osd::SubdivInput in;
  in.topology.scheme = SubdivisionScheme::CatmullClark;
  in.topology.faceVertexCounts = m.faceVertexCounts;
  in.topology.faceVertexIndices = m.faceVertexIndices;
  in.topology.subdivTags.creaseIndices = m.creaseIndices;
  in.topology.subdivTags.creaseLengths = m.creaseLengths;
  in.topology.subdivTags.creaseWeights = m.creaseWeights;
  in.topology.subdivTags.cornerIndices = m.cornerIndices;
  in.topology.subdivTags.cornerWeights = m.cornerWeights;
  in.points = ValueArray<glm::vec3>(m.positions);
  in.st = {ValueArray<glm::vec2>(m.uvs)};
  return in;
}

Expected<Case> CaseFromAsset(const std::string& path) {
  PluginRegistry& reg = PluginRegistry::GetInstance();
  std::string ext = path.substr(path.find_last_of('.') + 1);
  auto type = reg.FindSceneDelegateForExtension(ext);
  if (!type) return type.error();
  auto scene = reg.CreateSceneDelegate(type->typeName);
  if (!scene) return scene.error();
  SceneSource src;
  src.path = path;
  if (auto ok = (*scene)->Load(src, {}); !ok) return ok.error();
  RecordingRenderDelegate rd;
  RenderIndex index(rd);
  (*scene)->Populate(index);
  Case best;
  for (const PrimPath& id : index.GetRprimIds()) {
    if (index.GetRprimType(id) != PrimTypeTokens().mesh) continue;
    osd::SubdivInput in;
    in.topology = (*scene)->GetMeshTopology(id);
    in.points = ValueGetOr((*scene)->Get(id, PrimvarTokens().points), ValueArray<glm::vec3>());
    auto st = ValueGetOr((*scene)->Get(id, PrimvarTokens().st0), ValueArray<glm::vec2>());
    if (st.size() == in.points.size()) in.st = {st};
    if (in.points.size() > best.input.points.size()) best = {path.substr(path.find_last_of('/') + 1) + " (Loop)", in};
  }
  if (best.input.points.empty()) return MakeError(ErrorCode::InvalidValue, "no mesh to refine", path);
  best.input.topology.scheme = SubdivisionScheme::Loop;  // glTF meshes are triangles
  return best;
}

struct Row {
  std::string mesh, mode;
  int level;
  std::size_t vertices, triangles, bytes;
  double ms, floorMs, updateMs;
  osd::LimitError error;
};

void Plot(const std::vector<Row>& allRows, const std::string& path) {
  // Flat-faced results (error ~0, e.g. a fully creased cube) have nothing to plot.
  std::vector<Row> rows;
  for (const Row& r : allRows) {
    if (r.error.meanDistance > 1e-7) rows.push_back(r);
  }
  const int W = 960, H = 560, L = 90, R = 310, T = 30, B = 70;
  PlotCanvas canvas(W, H);
  auto& [font, img, gray, black] = canvas;
  double tmin = 1e30, tmax = -1e30, emin = 1e30, emax = -1e30;
  for (const Row& r : rows) {
    if (r.error.meanDistance <= 0 || r.ms <= 0) continue;
    tmin = std::min(tmin, std::log10(r.ms));
    tmax = std::max(tmax, std::log10(r.ms));
    emin = std::min(emin, std::log10(r.error.meanDistance));
    emax = std::max(emax, std::log10(r.error.meanDistance));
  }
  tmin = std::floor(tmin);
  tmax = std::ceil(tmax);
  emin = std::floor(emin);
  emax = std::ceil(emax);
  auto X = [&](double t) { return int(L + (std::log10(t) - tmin) / std::max(1e-9, tmax - tmin) * (W - L - R)); };
  auto Y = [&](double e) { return int(H - B - (std::log10(e) - emin) / std::max(1e-9, emax - emin) * (H - T - B)); };
  for (double d = tmin; d <= tmax; d += 1) {
    const int x = X(std::pow(10.0, d));
    img.Line(x, T, x, H - B, gray);
    img.Text(x - 18, H - B + 22, std::to_string(std::pow(10.0, d)).substr(0, d < 0 ? 5 : int(d) + 1) + " ms", 14, black);
  }
  for (double d = emin; d <= emax; d += 1) {
    const int y = Y(std::pow(10.0, d));
    img.Line(L, y, W - R, y, gray);
    img.Text(8, y + 5, "1e" + std::to_string(int(d)), 14, black);
  }
  img.Line(L, H - B, W - R, H - B, black);
  img.Line(L, T, L, H - B, black);
  img.Text(L + 120, H - 18, "refinement time (median, log)", 16, black);
  img.Text(8, T - 8, "mean error / bbox diagonal (log)", 16, black);
  const float colors[][3] = {{0.85f, 0.2f, 0.15f}, {0.15f, 0.45f, 0.85f}, {0.2f, 0.65f, 0.25f}, {0.6f, 0.3f, 0.7f}, {0.9f, 0.6f, 0.1f}};
  std::vector<std::string> meshes;
  for (const Row& r : rows) {
    if (std::find(meshes.begin(), meshes.end(), r.mesh) == meshes.end()) meshes.push_back(r.mesh);
  }
  int legend = 0;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    for (const char* mode : {"uniform", "adaptive"}) {
      const float* c = colors[m % 5];
      int px = -1, py = -1;
      for (const Row& r : rows) {
        if (r.mesh != meshes[m] || r.mode != mode || r.error.meanDistance <= 0) continue;
        const int x = X(r.ms), y = Y(r.error.meanDistance);
        if (px >= 0) {
          if (std::string(mode) == "uniform") img.Line(px, py, x, y, c);
          else {  // dashed
            for (int s = 0; s < 10; s += 2) {
              img.Line(px + (x - px) * s / 10, py + (y - py) * s / 10, px + (x - px) * (s + 1) / 10,
                                              py + (y - py) * (s + 1) / 10, c);
            }
          }
        }
        img.Box(x - 3, y - 3, x + 3, y + 3, c, std::string(mode) == "uniform");
        img.Text(x + 5, y - 4, std::to_string(r.level), 12, c);
        px = x;
        py = y;
      }
      const int ly = T + 20 + 22 * legend++;
      img.Box(W - R + 15, ly - 8, W - R + 25, ly + 2, c, std::string(mode) == "uniform");
      img.Text(W - R + 32, ly + 2, meshes[m].substr(0, 26) + " " + mode, 13, black);
    }
  }
  if (auto ok = img.Write(path); !ok) std::fprintf(stderr, "hdgltf: %s\n", ok.error().ToString().c_str());
}

}  // namespace

int RunBench(const BenchOptions& o) {
  if (o.what == "load" || o.what == "load-one") return RunLoadBench(o);
  if (o.what == "scale") return RunScaleBench(o);
  if (o.what == "batch") return RunBatchBench(o);
  if (o.what == "render" && o.exact) return RunExactBench(o);
  if (o.what == "render") return RunRenderBench(o);
  if (o.what != "subdivision") {
    std::fprintf(stderr, "hdgltf: bench: unknown sweep '%s' (subdivision, load)\n", o.what.c_str());
    return 2;
  }
  std::vector<Case> cases = {{"smooth cube (CC)", FromPoly(scenegen::MakeQuadCube(8, 1.0f))},
                             {"creased cube (CC)", FromPoly(scenegen::MakeCreasedQuadCube(8, 1.0f))},
                             {"valence-40 dome (CC)", FromPoly(scenegen::MakeHighValenceDome(40, 6))}};
  if (!o.input.empty()) {
    auto c = CaseFromAsset(o.input);
    if (!c) {
      std::fprintf(stderr, "hdgltf: %s\n", c.error().ToString().c_str());
      return 1;
    }
    cases.push_back(std::move(*c));
  }
  std::vector<Row> rows;
  for (Case& c : cases) {
    const int maxLevel = c.input.topology.scheme == SubdivisionScheme::Loop ? std::min(o.maxLevel, 3) : o.maxLevel;
    for (int level = 1; level <= maxLevel; ++level) {
      c.input.level = level;
      for (const char* mode : {"uniform", "adaptive"}) {
        const bool adaptive = std::string(mode) == "adaptive";
        Row row{c.name, mode, level, 0, 0, 0, 0, 0, 0, {}};
        Expected<osd::SubdivResult> result = MakeError(ErrorCode::None, "");
        // Cold: a fresh cache each time (refiner and stencils built), as a first frame pays;
        // uniform runs alternate with OpenSubdiv's own refine + stencils (the floor).
        auto ours = [&] {
          osd::SubdivisionCache cache;
          result = adaptive ? osd::RefineAdaptive(c.input, cache) : osd::Refine(c.input, cache);
        };
        if (adaptive) {
          row.ms = MedianMs(o.repeats, ours);
        } else {
          std::tie(row.ms, row.floorMs) = MedianMsInterleaved(o.repeats, ours, [&] { (void)osd::RefineFloor(c.input); });
        }
        if (!result) {
          std::fprintf(stderr, "hdgltf: bench: %s level %d %s: %s\n", c.name.c_str(), level, mode, result.error().message.c_str());
          continue;
        }
        if (!adaptive) {
          osd::SubdivisionCache warm;
          (void)osd::Refine(c.input, warm);
          row.updateMs = MedianMs(o.repeats, [&] { (void)osd::Refine(c.input, warm); });  // points moved: stencils reused
        }
        row.vertices = result->points.size();
        row.triangles = result->triangles.size() / 3;
        row.bytes = result->points.size() * (12 * 3) + result->triangles.size() * 4 + result->cornerParams.size() * 12;
        for (const auto& st : result->st) row.bytes += st.size() * 8;
        // Errors from a separate, untimed run that records surface parameters.
        osd::SubdivInput withParams = c.input;
        withParams.computeParams = true;
        osd::SubdivisionCache errCache;
        auto measured = adaptive ? osd::RefineAdaptive(withParams, errCache) : osd::Refine(withParams, errCache);
        if (measured) result = std::move(measured);
        auto err = osd::MeasureSurfaceError(c.input, *result, errCache);
        row.error = err ? *err : osd::MeasureLimitError(*result);
        rows.push_back(row);
      }
    }
  }
  std::ostringstream t;
  t << "| mesh | mode | level | vertices | triangles | output MiB | refine ms (median) | OpenSubdiv floor ms | ratio | points-only update ms | mean error | max error | mean normal ° | max normal ° |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  char buf[512];
  for (const Row& r : rows) {
    const bool u = r.mode == "uniform";
    std::snprintf(buf, sizeof buf, "| %s | %s | %d | %zu | %zu | %.2f | %.3f | %s | %s | %s | %.2e | %.2e | %.2f | %.2f |\n",
                  r.mesh.c_str(), r.mode.c_str(), r.level, r.vertices, r.triangles, double(r.bytes) / 1048576.0, r.ms,
                  u ? std::to_string(r.floorMs).substr(0, 6).c_str() : "–",
                  u ? std::to_string(r.ms / std::max(1e-9, r.floorMs)).substr(0, 4).c_str() : "–",
                  u ? std::to_string(r.updateMs).substr(0, 6).c_str() : "–", r.error.meanDistance, r.error.maxDistance,
                  r.error.meanNormalDegrees, r.error.maxNormalDegrees);
    t << buf;
  }
  std::fputs(t.str().c_str(), stdout);
  if (!o.table.empty()) std::ofstream(o.table) << t.str();
  if (!o.plot.empty()) Plot(rows, o.plot);
  return 0;
}

}  // namespace hdgltf::cli

// Google Benchmark: the load's parse and path-ordering steps on generated flat scenes
// (testenv/sceneGen), each measured against what it replaced. Numbers: docs/benchmarks.md.
//   build/default/bin/hdgltf_microbench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "hdgltf/schema/primPath.h"
#include "scaleScene.h"
#include "splitLoad.h"

namespace {

bool NoImages(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }

const std::string& FlatScene(std::int64_t nodes) {
  static std::vector<std::pair<std::int64_t, std::string>> made;
  for (const auto& [n, text] : made) {
    if (n == nodes) return text;
  }
  hdgltf::scenegen::ScaleSceneSpec spec;
  spec.nodes = nodes;
  made.emplace_back(nodes, hdgltf::scenegen::BuildScaleSceneText(spec));
  return made.back().second;
}

// tinygltf on the whole document, on one thread (what the loader did before splitLoad.h).
void BM_TinygltfWhole(benchmark::State& state) {
  const std::string& text = FlatScene(state.range(0));
  for (auto _ : state) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&NoImages, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    benchmark::DoNotOptimize(loader.LoadASCIIFromString(&model, &err, &warn, text.data(), unsigned(text.size()), ""));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// The same through LoadAsciiSplit: `nodes` in chunks on every core.
void BM_TinygltfSplit(benchmark::State& state) {
  const std::string& text = FlatScene(state.range(0));
  for (auto _ : state) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&NoImages, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    benchmark::DoNotOptimize(hdgltf::gltf::LoadAsciiSplit(loader, &model, &err, &warn, text, ""));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Ordering the rprim paths of a flat scene (/Scene/n<k>/prim0): PrimPath::Sort against
// std::sort with operator< (pairwise, the ancestor walk per comparison).
std::vector<hdgltf::PrimPath> RprimPaths(std::int64_t n) {
  const hdgltf::PrimPath scene = hdgltf::PrimPath::Parse("/Scene").value();
  std::vector<hdgltf::PrimPath> paths;
  for (std::int64_t k = n; k-- > 0;) paths.push_back(scene.AppendChild("n" + std::to_string(k)).AppendChild("prim0"));
  return paths;
}
void BM_PathSort(benchmark::State& state) {
  const std::vector<hdgltf::PrimPath> paths = RprimPaths(state.range(0));
  for (auto _ : state) {
    std::vector<hdgltf::PrimPath> p = paths;
    hdgltf::PrimPath::Sort(p);
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
void BM_PathStdSort(benchmark::State& state) {
  const std::vector<hdgltf::PrimPath> paths = RprimPaths(state.range(0));
  for (auto _ : state) {
    std::vector<hdgltf::PrimPath> p = paths;
    std::sort(p.begin(), p.end());
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_TinygltfWhole)->Arg(10000)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TinygltfSplit)->Arg(10000)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PathSort)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PathStdSort)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();

// How the cost grows (docs/performance.md, "Scaling"): one energy + gradient evaluation
// against the number of image Gaussians and of model Gaussians, one thread (the whole
// frame against the input resolution is bench_stages' width argument). `tools/plot_scaling.py` draws the
// JSON output (--benchmark_format=json) as docs/images/scaling.svg.
//   build/tests/benchmarks/bench_scaling [--benchmark_filter=...]
// Image Gaussians: the first frame of the ray-cast benchmark scene (bench_scene.h)
// decomposed with finer and finer quadtrees (QuadtreeOptions::max_depth_spread_m and
// min_cell_px). Model Gaussians: the shipped SoG model with each Gaussian replaced by k
// copies spread along its bone and shrunk so that the model keeps its volume.
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_check.h"
#include "bench_scene.h"
#include "gausshand/energy/energy.h"

namespace gausshand {
namespace {

const bench::BenchSequence& Scene() {
  static const bench::BenchSequence s = bench::MakeBenchSequence("hand_sog.json", 2);
  return s;
}

// Quadtree settings from coarse to fine; level 2 is the default.
QuadtreeOptions QuadtreeLevel(int level) {
  QuadtreeOptions q;
  const double spreads[] = {0.06, 0.03, 0.015, 0.006, 0.003, 0.001};
  q.max_depth_spread_m = spreads[level];
  if (level >= 4) q.min_cell_px = 1;
  return q;
}

void BM_EnergyVsImageGaussians(benchmark::State& state) {
  const bench::BenchSequence& s = Scene();
  HandSegmentation seg;
  ImageGaussians img;
  bench::FirstFrameData(s, &seg, &img, QuadtreeLevel(static_cast<int>(state.range(0))));
  Energy energy(s.model, EnergyOptions());
  energy.SetFrame(s.frames[0].depth_camera, img, seg);
  Dofs g;
  EnergyTerms t;
  for (auto _ : state) benchmark::DoNotOptimize(energy.Evaluate(s.truth[0], &s.truth[0], &g, &t));
  state.counters["image_gaussians"] = static_cast<double>(img.gaussians.size());
  state.counters["model_gaussians"] = static_cast<double>(s.model.gaussians.size());
  state.counters["pairs"] = t.pairs;
}
BENCHMARK(BM_EnergyVsImageGaussians)->ArgName("level")->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

// Each Gaussian as k copies along the bone's x axis (the bone's direction in the model's
// bone frames), spaced by its own sigma, each with sigma / k^(1/3).
HandModel SplitModel(const HandModel& model, int k) {
  HandModel out = model;
  out.gaussians.clear();
  for (const ModelGaussian& g : model.gaussians) {
    for (int c = 0; c < k; ++c) {
      ModelGaussian copy = g;
      copy.sigma = g.sigma / std::cbrt(static_cast<double>(k));
      copy.offset.x() += (c - 0.5 * (k - 1)) * g.sigma * 0.8;
      out.gaussians.push_back(copy);
    }
  }
  return out;
}

void BM_EnergyVsModelGaussians(benchmark::State& state) {
  const bench::BenchSequence& s = Scene();
  const HandModel model = SplitModel(s.model, static_cast<int>(state.range(0)));
  HandSegmentation seg;
  ImageGaussians img;
  bench::FirstFrameData(s, &seg, &img);
  Energy energy(model, EnergyOptions());
  energy.SetFrame(s.frames[0].depth_camera, img, seg);
  Dofs g;
  EnergyTerms t;
  for (auto _ : state) benchmark::DoNotOptimize(energy.Evaluate(s.truth[0], &s.truth[0], &g, &t));
  state.counters["image_gaussians"] = static_cast<double>(img.gaussians.size());
  state.counters["model_gaussians"] = static_cast<double>(model.gaussians.size());
  state.counters["pairs"] = t.pairs;
}
BENCHMARK(BM_EnergyVsModelGaussians)->ArgName("copies")->DenseRange(1, 4)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

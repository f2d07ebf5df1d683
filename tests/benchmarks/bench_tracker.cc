// Tracker speed: per-stage and end-to-end time per frame at 320x240 on one core.
//   build/tests/benchmarks/bench_tracker [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "bench_scene.h"

namespace gausshand {
namespace {

const bench::BenchSequence& Sequence(const std::string& model) {
  static const bench::BenchSequence sog = bench::MakeBenchSequence("hand_sog.json", 60);
  static const bench::BenchSequence sag = bench::MakeBenchSequence("hand_sag.json", 60);
  return model == "sog" ? sog : sag;
}

void BM_Segmentation(benchmark::State& state) {
  const auto& s = Sequence("sog");
  HandSegmenter segmenter;
  HandSegmentation seg;
  size_t i = 0;
  for (auto _ : state) {
    const Frame& f = s.frames[i++ % s.frames.size()];
    benchmark::DoNotOptimize(segmenter.Segment(f.depth, f.depth_camera, SegmentationOptions(), nullptr, &seg));
  }
}
BENCHMARK(BM_Segmentation)->Unit(benchmark::kMicrosecond);

void BM_Quadtree(benchmark::State& state) {
  const auto& s = Sequence("sog");
  HandSegmentation seg;
  SegmentHand(s.frames[0].depth, s.frames[0].depth_camera, testing::NearestBlobOptions(), nullptr, &seg);
  ImageGaussians img;
  for (auto _ : state) DecomposeDepth(s.frames[0].depth, seg, QuadtreeOptions(), &img);
  state.counters["gaussians"] = static_cast<double>(img.gaussians.size());
}
BENCHMARK(BM_Quadtree)->Unit(benchmark::kMicrosecond);

void BM_EnergyAndGradient(benchmark::State& state) {
  const auto& s = Sequence(state.range(0) == 0 ? "sog" : "sag");
  HandSegmentation seg;
  SegmentHand(s.frames[0].depth, s.frames[0].depth_camera, testing::NearestBlobOptions(), nullptr, &seg);
  ImageGaussians img;
  DecomposeDepth(s.frames[0].depth, seg, QuadtreeOptions(), &img);
  Energy energy(s.model, EnergyOptions());
  energy.SetFrame(s.frames[0].depth_camera, img, seg, &s.truth[0]);
  Dofs g;
  EnergyTerms t;
  for (auto _ : state) benchmark::DoNotOptimize(energy.Evaluate(s.truth[0], &g, &t));
  state.counters["pairs"] = t.pairs;
  state.SetLabel(state.range(0) == 0 ? "sog" : "sag");
}
BENCHMARK(BM_EnergyAndGradient)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// End to end: Tracker::Track per frame, tracking the whole sequence from the first pose.
void BM_TrackFrame(benchmark::State& state) {
  const auto& s = Sequence(state.range(0) == 0 ? "sog" : "sag");
  std::unique_ptr<Tracker> tracker;
  Tracker::Create(s.model, TrackerOptions(), &tracker);
  tracker->Initialize(s.truth[0]);
  size_t i = 0;
  double err = 0;
  int n = 0;
  for (auto _ : state) {
    if (i % s.frames.size() == 0) {
      state.PauseTiming();
      tracker->Initialize(s.truth[0]);
      state.ResumeTiming();
    }
    const size_t k = i++ % s.frames.size();
    const TrackResult r = tracker->Track(s.frames[k]);
    state.PauseTiming();
    const HandJoints gt = ComputeJoints(Skeleton(s.model.skeleton), s.truth[k]);
    for (int f = 0; f < kNumFingers; ++f) err += (r.fingertips[f] - gt.positions[FingertipJoints()[f]]).norm();
    n += kNumFingers;
    state.ResumeTiming();
  }
  state.counters["tip_error_mm"] = 1000.0 * err / std::max(1, n);
  state.SetLabel(state.range(0) == 0 ? "sog" : "sag");
}
BENCHMARK(BM_TrackFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(120);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

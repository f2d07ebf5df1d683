// Tracker speed: per-stage and end-to-end time per frame at 320x240 on one core.
//   build/tests/benchmarks/bench_tracker [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "bench_check.h"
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
  bench::RequireOk(SegmentHand(s.frames[0].depth, s.frames[0].depth_camera,
                               testing::NearestBlobOptions(), nullptr, &seg));
  ImageGaussians img;
  for (auto _ : state) DecomposeDepth(s.frames[0].depth, seg, QuadtreeOptions(), &img);
  state.counters["gaussians"] = static_cast<double>(img.gaussians.size());
}
BENCHMARK(BM_Quadtree)->Unit(benchmark::kMicrosecond);

void BM_EnergyAndGradient(benchmark::State& state) {
  const auto& s = Sequence(state.range(0) == 0 ? "sog" : "sag");
  HandSegmentation seg;
  ImageGaussians img;
  bench::FirstFrameData(s, &seg, &img);
  Energy energy(s.model, EnergyOptions());
  energy.SetFrame(s.frames[0].depth_camera, img, seg);
  Dofs g;
  EnergyTerms t;
  for (auto _ : state) benchmark::DoNotOptimize(energy.Evaluate(s.truth[0], &s.truth[0], &g, &t));
  state.counters["pairs"] = t.pairs;
  state.SetLabel(state.range(0) == 0 ? "sog" : "sag");
}
BENCHMARK(BM_EnergyAndGradient)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The confidence of a frame (tracker/confidence.h) as Track computes it: the fit cues
// (far data, unsupported model), the motion cue's joints and the logistic map.
void BM_Confidence(benchmark::State& state) {
  const auto& s = Sequence(state.range(0) == 0 ? "sog" : "sag");
  HandSegmentation seg;
  ImageGaussians img;
  bench::FirstFrameData(s, &seg, &img);
  const Skeleton skeleton(s.model.skeleton);
  PoseKinematics kin;
  skeleton.Compute(s.truth[0], &kin);
  const HandJoints now = ComputeJoints(skeleton, kin, s.model.joint_radii);
  const ConfidenceOptions options;
  std::vector<WorldGaussian> work;
  ConfidenceCues cues;
  for (auto _ : state) {
    const HandJoints before = ComputeJoints(skeleton, s.truth[1]);
    double sum = 0.0;
    for (int k = 0; k < kNumJoints; ++k) sum += (now.positions[k] - before.positions[k]).norm();
    cues.motion_mm = 1e3 * sum / kNumJoints;
    cues.has_previous = true;
    MeasureFitCues(s.model, kin, s.frames[0].depth_camera, s.frames[0].depth, img, seg, options, &work, &cues);
    benchmark::DoNotOptimize(ConfidenceFromCues(cues, options));
  }
  state.counters["image_gaussians"] = static_cast<double>(img.gaussians.size());
  state.counters["model_gaussians"] = static_cast<double>(s.model.gaussians.size());
  state.SetLabel(state.range(0) == 0 ? "sog" : "sag");
}
BENCHMARK(BM_Confidence)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// End to end: Tracker::Track per frame, tracking the whole sequence from the first pose.
void BM_TrackFrame(benchmark::State& state) {
  const auto& s = Sequence(state.range(0) == 0 ? "sog" : "sag");
  std::unique_ptr<Tracker> tracker;
  bench::RequireOk(Tracker::Create(s.model, testing::TrackingAlone(), &tracker));
  bench::RequireOk(tracker->Initialize(s.truth[0]));
  size_t i = 0;
  double err = 0;
  int n = 0;
  for (auto _ : state) {
    if (i % s.frames.size() == 0) {
      state.PauseTiming();
      bench::RequireOk(tracker->Initialize(s.truth[0]));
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

// Tracking with colour views (docs/multiview.md, "Measured"): time per frame on one core
// with the depth camera alone, depth + 1/3/5 colour views, and 1/3/5 colour views alone,
// the shipped SAG model, on a rendered sequence (synth `random` motion, 5 ring cameras,
// changing light, colour noise and blur, the cluttered backdrop), each run started from the
// ground-truth pose of its first frame; on one thread, and with the views on two
// (TrackerOptions::num_threads = 2: the "Time" column is wall time, "CPU" the process's).
//   build/tests/benchmarks/bench_multiview [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <filesystem>

#include "bench_check.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/synth/synthesizer.h"
#include "gausshand/tracker/tracker.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

struct MultiviewSequence {
  HandModel model;
  std::vector<Frame> frames;
  std::vector<Dofs> truth;  // depth camera frame
};

const MultiviewSequence& Sequence() {
  static const MultiviewSequence s = [] {
    MultiviewSequence out;
    bench::RequireOk(LoadHandModel(testing_support::ModelsDir() + "/hand_sag.json", &out.model));
    SynthOptions o;
    o.out_folder = (std::filesystem::temp_directory_path() / "gausshand_bench_multiview").string();
    o.mesh_path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
    o.motion = "random";
    o.frames = 40;
    o.seed = 7;
    o.color_cameras = 5;
    o.lighting.changing = true;
    o.color_noise.sigma = 3.0;
    o.color_noise.blur_sigma_px = 0.8;
    o.scene.color_backdrop = true;
    o.scene.skin_tone = 0.4;
    SynthSummary summary;
    bench::RequireOk(SynthesizeSequence(
        o,
        [&](const SynthFrame& f) {
          out.frames.push_back(FrameFromSynth(f, o.fps));
          out.truth.push_back(f.sample->dofs);
        },
        &summary));
    std::filesystem::remove_all(o.out_folder);
    return out;
  }();
  return s;
}

// Arguments: views (0 depth, 1 colour alone, 2 both), the number of colour views, threads.
void BM_TrackMultiview(benchmark::State& state) {
  const MultiviewSequence& s = Sequence();
  const TrackingViews views = state.range(0) == 0   ? TrackingViews::kDepth
                              : state.range(0) == 1 ? TrackingViews::kColor
                                                    : TrackingViews::kAll;
  const int count = static_cast<int>(state.range(1));
  std::vector<Frame> frames = s.frames;
  for (Frame& f : frames) f.color_views.resize(count);
  TrackerOptions options;
  options.guidance.enabled = false;
  options.views = views;
  options.num_threads = static_cast<int>(state.range(2));
  std::unique_ptr<Tracker> tracker;
  bench::RequireOk(Tracker::Create(s.model, options, &tracker));
  size_t i = 0;
  double color_ms = 0.0, cpu_ms = 0.0;
  int frames_done = 0, tracked = 0;
  for (auto _ : state) {
    if (i % frames.size() == 0) {
      state.PauseTiming();
      tracker->Reset();
      bench::RequireOk(tracker->Initialize(s.truth[0]));
      state.ResumeTiming();
    }
    const TrackResult r = tracker->Track(frames[i++ % frames.size()]);
    benchmark::DoNotOptimize(r.dofs);
    color_ms += r.timing_ms.color;
    cpu_ms += r.timing_ms.cpu_total;
    tracked += r.tracked;
    ++frames_done;
  }
  state.counters["color_ms"] = color_ms / frames_done;
  state.counters["cpu_ms"] = cpu_ms / frames_done;
  state.counters["tracked"] = static_cast<double>(tracked) / frames_done;
  state.SetLabel(std::string(TrackingViewsName(views)) + " " + std::to_string(views == TrackingViews::kDepth ? 0 : count) +
                 " colour views, " + std::to_string(options.num_threads) + " thread(s)");
}
// One thread: depth, depth + 1 / 3 / 5 views, 1 / 3 / 5 views alone; two threads: depth,
// depth + 3 / 5 views, 5 views alone.
void MultiviewArgs(benchmark::internal::Benchmark* b) {
  const int64_t one[][2] = {{0, 0}, {2, 1}, {2, 3}, {2, 5}, {1, 1}, {1, 3}, {1, 5}};
  const int64_t two[][2] = {{0, 0}, {2, 3}, {2, 5}, {1, 5}};
  for (const auto& a : one) b->Args({a[0], a[1], 1});
  for (const auto& a : two) b->Args({a[0], a[1], 2});
}
BENCHMARK(BM_TrackMultiview)
    ->Apply(MultiviewArgs)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->Iterations(40);

// One evaluation of the energy and its gradient at the first frame's true pose with the
// tracker's colour Gaussians of 0, 1, 3 or 5 views (colour with depth), the views on 1 or 2
// threads (ColorEnergyOptions::num_threads).
void BM_EnergyWithColorViews(benchmark::State& state) {
  const MultiviewSequence& s = Sequence();
  const int count = static_cast<int>(state.range(0));
  Frame frame = s.frames[0];
  frame.color_views.resize(count);
  TrackerOptions options;
  options.guidance.enabled = false;
  options.views = count == 0 ? TrackingViews::kDepth : TrackingViews::kAll;
  std::unique_ptr<Tracker> tracker;
  bench::RequireOk(Tracker::Create(s.model, options, &tracker));
  bench::RequireOk(tracker->Initialize(s.truth[0]));
  const TrackResult r = tracker->Track(frame);
  EnergyOptions eo = options.energy;
  eo.color.weight = count == 0 ? 0.0 : options.color.weight;
  eo.color.num_threads = static_cast<int>(state.range(1));
  Energy energy(tracker->model(), eo);
  energy.SetFrame(tracker->last_working_frame() ? tracker->last_working_frame()->depth_camera : frame.depth_camera,
                  tracker->last_image_gaussians(), tracker->last_segmentation(), tracker->last_color_views());
  Dofs g;
  EnergyTerms t;
  for (auto _ : state) benchmark::DoNotOptimize(energy.Evaluate(r.dofs, &r.dofs, &g, &t));
  state.counters["color_pairs"] = t.color_pairs;
  state.counters["color_gaussians"] = r.num_color_gaussians;
}
BENCHMARK(BM_EnergyWithColorViews)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({3, 1})
    ->Args({5, 1})
    ->Args({5, 2})
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

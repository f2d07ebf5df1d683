// Where a frame's time goes (docs/performance.md): the default tracker, created with
// Tracker::Create (detection guidance on, the shipped forest), started by itself on
// synthetic sequences, at 320x240 and at 640x480 input (the same scene seen by a camera of
// twice the resolution, reduced by the tracker to its working resolution), one thread;
// BM_Stages/width:320/guided:0 is the tracker alone (no guidance), threads:2 the default with
// TrackerOptions::num_threads = 2 (results identical); widths 160 and 1280 complete the
// cost against the input resolution (docs/performance.md, "Scaling"). Each benchmark
// iteration tracks the whole set of frames with a fresh tracker and the rule gestures above
// it; the counters are the per-frame medians and p99 of the whole frame and the mean of each
// stage (TrackResult::timing_ms; means, so that they add up).
//   build/tests/benchmarks/bench_stages [--benchmark_filter=width:320/guided:1/threads:1]
// The frames: the WebXR hand with a forearm and Kinect v1 noise, 90 frames each of
// `fingerwave` and `random` (seed 11), rendered once by the synthesizer into a temporary
// folder.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_check.h"
#include "gausshand/core/statistics.h"
#include "gausshand/gestures/engine.h"
#include "gausshand/gestures/rules.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/synth/synthesizer.h"
#include "gausshand/tracker/tracker.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

// The frames of both motions at one input resolution (`factor` times 320x240, the same
// field of view).
std::vector<Frame> RenderFrames(double factor) {
  char pattern[] = "/tmp/gausshand_bench_stages_XXXXXX";
  const char* dir = mkdtemp(pattern);
  if (dir == nullptr) std::abort();
  std::vector<Frame> frames;
  for (const char* motion : {"fingerwave", "random"}) {
    SynthOptions o;
    o.out_folder = std::string(dir) + "/" + motion;
    o.mesh_path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
    o.motion = motion;
    o.frames = 90;
    o.seed = 11;
    o.write_labels = false;
    o.noise.model = NoiseModel::kKinect1;
    Camera& c = o.depth_camera;
    c.width = static_cast<int>(std::lround(c.width * factor));
    c.height = static_cast<int>(std::lround(c.height * factor));
    c.fx *= factor;
    c.fy *= factor;
    c.cx *= factor;
    c.cy *= factor;
    SynthSummary summary;
    bench::RequireOk(SynthesizeSequence(
        o,
        [&](const SynthFrame& s) {
          Frame f;
          f.index = static_cast<int>(frames.size());
          f.time_s = f.index / 30.0;
          f.depth_camera = *s.depth_camera;
          f.depth = *s.depth;
          frames.push_back(f);
        },
        &summary));
  }
  std::filesystem::remove_all(dir);
  return frames;
}

const std::vector<Frame>& Frames(double factor) {
  static std::map<double, std::vector<Frame>> cache;
  auto it = cache.find(factor);
  if (it == cache.end()) it = cache.emplace(factor, RenderFrames(factor)).first;
  return it->second;
}

// The stages of StageTimingMs, by counter name.
const std::vector<std::pair<const char*, double StageTimingMs::*>>& Stages() {
  static const std::vector<std::pair<const char*, double StageTimingMs::*>> stages = {
      {"reduction", &StageTimingMs::reduction},   {"segmentation", &StageTimingMs::segmentation},
      {"guidance", &StageTimingMs::guidance},     {"quadtree", &StageTimingMs::quadtree},
      {"energy_setup", &StageTimingMs::energy_setup}, {"optimization", &StageTimingMs::optimization},
      {"contact", &StageTimingMs::contact},       {"fingers", &StageTimingMs::fingers},
      {"confidence", &StageTimingMs::confidence}, {"shape", &StageTimingMs::shape},
      {"reset", &StageTimingMs::reset}};
  return stages;
}

void BM_Stages(benchmark::State& state) {
  const double factor = static_cast<double>(state.range(0)) / 320.0;
  const bool guidance_on = state.range(1) != 0;
  const int threads = static_cast<int>(state.range(2));
  const std::vector<Frame>& frames = Frames(factor);
  HandModel model;
  bench::RequireOk(LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &model));
  RuleSet rules;
  bench::RequireOk(LoadRules(testing_support::ModelsDir() + "/gestures/rules.json", &rules));
  std::vector<double> total, cpu, gestures;
  std::map<std::string, double> stage_sum, guide_sum;
  int guided = 0, tracked = 0, n = 0;
  double evaluations = 0, image_gaussians = 0;
  int finger_wins = 0, contact_wins = 0;
  for (auto _ : state) {
    std::unique_ptr<Tracker> tracker;
    TrackerOptions options;
    options.guidance.enabled = guidance_on;  // 0: tracking alone (`gausshand track --guidance off`)
    options.num_threads = threads;
    bench::RequireOk(Tracker::Create(model, options, &tracker));
    GestureEngine engine(rules, GestureEngineOptions());
    for (const Frame& frame : frames) {
      const TrackResult r = tracker->Track(frame);
      const auto g0 = std::chrono::steady_clock::now();
      HandFrameInput hand;
      hand.tracked = r.tracked;
      hand.joints = r.joints;
      benchmark::DoNotOptimize(engine.ProcessFrame(frame.index, frame.time_s, {hand}));
      gestures.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - g0).count());
      total.push_back(r.timing_ms.total);
      cpu.push_back(r.timing_ms.cpu_total);
      for (const auto& [name, member] : Stages()) stage_sum[name] += r.timing_ms.*member;
      guide_sum["classify"] += r.guidance.classify_ms;
      guide_sum["detect"] += r.guidance.detect_ms;
      guide_sum["fit"] += r.guidance.fit_ms;
      guided += r.guidance.ran;
      tracked += r.tracked;
      evaluations += r.evaluations;
      finger_wins += r.best_hypothesis_source.find("+finger_reset") != std::string::npos;
      contact_wins += r.best_hypothesis_source.find("+contact") != std::string::npos;
      image_gaussians += r.num_image_gaussians;
      ++n;
    }
  }
  state.counters["frame_median_ms"] = Median(total);
  state.counters["frame_p99_ms"] = Quantile(total, 0.99);
  state.counters["cpu_median_ms"] = Median(cpu);
  for (const auto& [name, sum] : stage_sum) state.counters[name + "_ms"] = sum / n;
  for (const auto& [name, sum] : guide_sum) state.counters["guidance." + name + "_ms"] = sum / n;
  double gesture_sum = 0.0;
  for (double g : gestures) gesture_sum += g;
  state.counters["gestures_ms"] = gesture_sum / n;
  state.counters["guided_share"] = static_cast<double>(guided) / n;
  state.counters["tracked_share"] = static_cast<double>(tracked) / n;
  state.counters["evaluations"] = evaluations / n;
  // How often the refinement stages replaced the fused pose.
  state.counters["fingers_won_share"] = static_cast<double>(finger_wins) / n;
  state.counters["contact_won_share"] = static_cast<double>(contact_wins) / n;
  state.counters["image_gaussians"] = image_gaussians / n;
}
BENCHMARK(BM_Stages)
    ->ArgNames({"width", "guided", "threads"})
    ->Args({320, 1, 1})
    ->Args({640, 1, 1})
    ->Args({320, 0, 1})
    ->Args({320, 1, 2})
    ->Args({160, 1, 1})
    ->Args({1280, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

// Detection-guided tracking speed (docs/tracking.md, docs/forest.md): per frame, the
// detection guidance alone (hand region, forest at stride 2, fingertips, IK; the tracker's
// internal DetectionGuide) and the whole frame Tracker::track (hand finding, guidance,
// tracking, loss detection), on 320x240 frames
// rendered from the shipped WebXR hand mesh (synth, no noise, with a forearm) along the
// `fingerwave` and `random` motions, single core, starting with no pose. Arguments:
// confident_interval (1 = the guide on every frame) and TrackerOptions::finger_resets.
// Needs models/forest.bin.
//   build/tests/benchmarks/bench_guided [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bench_check.h"
#include "gausshand/core/statistics.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/tracker/tracker.h"
#include "support/test_paths.h"
#include "tracker/detection_guide.h"
#include "tracker/mesh_scene.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

struct GuidedData {
  bool ok = false;
  std::string error;
  std::shared_ptr<RandomForest> forest;
  HandModel model;
  std::vector<std::vector<Frame>> sequences;
  std::vector<std::vector<HandJoints>> truth;
};

const GuidedData& Data() {
  static const GuidedData data = [] {
    GuidedData d;
    d.forest = std::make_shared<RandomForest>();
    const Status st =
        RandomForest::Load(testing_support::ModelsDir() + "/forest.bin", d.forest.get());
    if (!st.ok()) {
      d.error = st.message();
      return d;
    }
    for (const char* name : {"fingerwave", "random"}) {
      testing::MeshScene scene =
          testing::MakeMeshScene(name, /*seed=*/11, /*first=*/0, /*count=*/60);
      if (!scene.ok) {
        d.error = scene.error;
        return d;
      }
      d.model = scene.model;
      d.sequences.push_back(scene.frames);
      d.truth.push_back(scene.truth);
    }
    d.ok = true;
    return d;
  }();
  return data;
}

// The data, or null after marking the benchmark skipped with the reason.
const GuidedData* DataOrSkip(benchmark::State& state) {
  const GuidedData& d = Data();
  if (d.ok) return &d;
  state.SkipWithError(d.error.c_str());
  return nullptr;
}

// Walks the sequences frame by frame for the tracking benchmarks, each sequence in order
// from its first frame, where a new tracker of `options` (with the forest when `guided`) is
// made, untimed.
struct FrameWalk {
  FrameWalk(const GuidedData& data, const TrackerOptions& tracker_options, bool with_forest)
      : d(data), options(tracker_options), guided(with_forest) {}

  const GuidedData& d;
  TrackerOptions options;
  bool guided;
  std::unique_ptr<Tracker> tracker;
  size_t i = 0;  // frames walked

  // The next (sequence, frame).
  std::pair<size_t, size_t> Next(benchmark::State& state) {
    const size_t seq = (i / 60) % d.sequences.size(), k = i % 60;
    if (k == 0) {
      state.PauseTiming();
      bench::RequireOk(guided ? Tracker::Create(d.model, options, d.forest, &tracker)
                              : Tracker::Create(d.model, options, &tracker));
      state.ResumeTiming();
    }
    ++i;
    return {seq, k};
  }
};

void BM_GuideCompute(benchmark::State& state) {
  const GuidedData* data = DataOrSkip(state);
  if (data == nullptr) return;
  const GuidedData& d = *data;
  std::unique_ptr<DetectionGuide> guide;
  bench::RequireOk(
      DetectionGuide::Create(d.forest, Skeleton(d.model.skeleton), GuidanceOptions(), &guide));
  // The hands the tracker finds in the frames (found outside the timed loop).
  std::unique_ptr<Tracker> finder;
  bench::RequireOk(Tracker::Create(d.model, testing::TrackingAlone(), &finder));
  std::vector<std::vector<HandSegmentation>> hands(d.sequences.size());
  for (size_t q = 0; q < d.sequences.size(); ++q)
    for (const Frame& frame : d.sequences[q]) {
      hands[q].emplace_back();
      bench::RequireOk(finder->FindHand(frame, &hands[q].back()));
    }
  size_t i = 0;
  double classify = 0, detect = 0, fit = 0;
  int n = 0;
  for (auto _ : state) {
    const size_t q = (i / 60) % d.sequences.size(), k = i++ % 60;
    TrackingGuidance guidance;
    GuidanceSummary s;
    bench::RequireOk(guide->Compute(d.sequences[q][k], hands[q][k], true, &guidance, &s));
    classify += s.classify_ms;
    detect += s.detect_ms;
    fit += s.fit_ms;
    ++n;
  }
  state.counters["region_forest_ms"] = classify / std::max(1, n);
  state.counters["detect_ms"] = detect / std::max(1, n);
  state.counters["ik_ms"] = fit / std::max(1, n);
}
BENCHMARK(BM_GuideCompute)->Unit(benchmark::kMillisecond)->Iterations(120);

// The whole guided step per frame; each sequence is tracked from its first frame with no
// pose (the first frames start the tracker from the detections).
void BM_GuidedTrackFrame(benchmark::State& state) {
  const GuidedData* data = DataOrSkip(state);
  if (data == nullptr) return;
  const GuidedData& d = *data;
  FrameWalk walk(d, TrackerOptions(), /*with_forest=*/true);
  walk.options.guidance.confident_interval = static_cast<int>(state.range(0));
  walk.options.finger_resets = state.range(1) != 0;
  walk.options.contact_hypothesis_interval = static_cast<int>(state.range(2));
  double err = 0;
  int n = 0, guided = 0;
  std::vector<double> cpu_ms;
  for (auto _ : state) {
    const auto [seq, k] = walk.Next(state);
    const TrackResult r = walk.tracker->track(d.sequences[seq][k]);
    state.PauseTiming();
    guided += r.guidance.ran ? 1 : 0;
    cpu_ms.push_back(r.timing_ms.cpu_total);
    for (int f = 0; f < kNumFingers; ++f)
      err += (r.fingertips[f] - d.truth[seq][k].positions[FingertipJoints()[f]]).norm();
    n += kNumFingers;
    state.ResumeTiming();
  }
  state.counters["tip_error_mm"] = 1000.0 * err / std::max(1, n);
  state.counters["guided_frames"] = static_cast<double>(guided) / std::max<size_t>(1, walk.i);
  // Median of the tracking thread's CPU time per frame (TrackResult::timing_ms.cpu_total).
  state.counters["cpu_median_ms"] = cpu_ms.empty() ? 0.0 : Median(cpu_ms);
}
// Arguments: confident_interval, TrackerOptions::finger_resets (1 = on, the default),
// TrackerOptions::contact_hypothesis_interval (4, the default; 0 = off).
BENCHMARK(BM_GuidedTrackFrame)
    ->ArgNames({"interval", "finger_resets", "contact"})
    ->Args({1, 1, 4})
    ->Args({1, 1, 0})
    ->Args({1, 0, 0})
    ->Args({2, 1, 4})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(120);

// The same frames without guidance (the tracker alone, started from the blob).
void BM_UnguidedTrackFrame(benchmark::State& state) {
  const GuidedData* data = DataOrSkip(state);
  if (data == nullptr) return;
  FrameWalk walk(*data, testing::TrackingAlone(), /*with_forest=*/false);
  for (auto _ : state) {
    const auto [seq, k] = walk.Next(state);
    benchmark::DoNotOptimize(walk.tracker->Track(data->sequences[seq][k]));
  }
}
BENCHMARK(BM_UnguidedTrackFrame)->Unit(benchmark::kMillisecond)->Iterations(120);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

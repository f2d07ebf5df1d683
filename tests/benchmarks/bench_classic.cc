// Cost of the classical contour mode (classic/classic_tracker.h, docs/two_hands.md
// "Classical mode") per frame at 320x240 on one core: ClassicTracker::Track (binarization,
// dilation, contour, distance transform, curvature, clustering, naming, 3D and the gesture
// filters) on 60 rendered frames of each scene, and the same given the hand-finding mask
// (HandSegmenter::Segment, then Track with the mask as its region), as the two-hand path
// would call it. Scenes: `random` motion with kinect1 noise, `gestures` motion without
// noise (the skinned hand mesh with its forearm, gausshand synth). The budget is 1 ms.
// BM_ClassicHands: ClassicHandsTracker::Track (hand finding, the contour per hand,
// identities, gestures) on 60 frames of two hands (synth --hands 2, `random` with kinect1
// noise: side by side, then approaching).
//   build/tests/benchmarks/bench_classic
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench_check.h"
#include "gausshand/classic/classic_hands.h"
#include "gausshand/classic/classic_tracker.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/synth/synthesizer.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

// Scene 0: random + kinect1 noise; 1: gestures, no noise; 2: two hands, random + kinect1.
const std::vector<Frame>& Frames(int scene) {
  static const std::vector<std::vector<Frame>> all = [] {
    std::vector<std::vector<Frame>> out(3);
    for (int k = 0; k < 3; ++k) {
      SynthOptions o;
      o.out_folder = (std::filesystem::temp_directory_path() /
                      ("gausshand_bench_classic_" + std::to_string(k)))
                         .string();
      o.mesh_path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
      o.motion = k == 1 ? "gestures" : "random";
      o.hands = k == 2 ? 2 : 1;
      o.frames = 60;
      o.seed = 7;
      o.write_labels = false;
      if (k != 1) o.noise.model = NoiseModel::kKinect1;
      SynthSummary summary;
      bench::RequireOk(SynthesizeSequence(
          o,
          [&](const SynthFrame& f) { out[k].push_back(FrameFromSynth(f, o.fps)); },
          &summary));
      std::filesystem::remove_all(o.out_folder);
    }
    return out;
  }();
  return all[scene];
}

void BM_ClassicTrack(benchmark::State& state) {
  const std::vector<Frame>& frames = Frames(static_cast<int>(state.range(0)));
  const bool with_segmentation = state.range(1) != 0;
  std::unique_ptr<ClassicTracker> tracker;
  bench::RequireOk(ClassicTracker::Create(ClassicTrackerOptions(), &tracker));
  HandSegmenter segmenter;
  HandSegmentation seg;
  ClassicResult result;
  size_t i = 0;
  int found = 0, fingers = 0;
  for (auto _ : state) {
    const Frame& frame = frames[i++ % frames.size()];
    const Image<uint8_t>* region = nullptr;
    if (with_segmentation) {
      bench::RequireOk(
          segmenter.Segment(frame.depth, frame.depth_camera, SegmentationOptions(), nullptr, &seg));
      region = seg.found ? &seg.mask : nullptr;
    }
    bench::RequireOk(tracker->Track(frame, &result, region));
    found += result.hand.found ? 1 : 0;
    fingers += result.finger_count;
    benchmark::DoNotOptimize(result);
  }
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
  state.counters["fingers"] =
      static_cast<double>(fingers) / static_cast<double>(state.iterations());
  state.SetLabel(std::string(state.range(0) == 0 ? "random+kinect1" : "gestures") +
                 (with_segmentation ? ", hand-finding mask" : ", depth slab"));
}
BENCHMARK(BM_ClassicTrack)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"scene", "segmentation"})
    ->Unit(benchmark::kMillisecond);

void BM_ClassicHands(benchmark::State& state) {
  const std::vector<Frame>& frames = Frames(2);
  std::unique_ptr<ClassicHandsTracker> tracker;
  bench::RequireOk(ClassicHandsTracker::Create(ClassicHandsOptions(), &tracker));
  ClassicHandsResult result;
  size_t i = 0;
  int hands = 0, fingers = 0;
  for (auto _ : state) {
    const Frame& frame = frames[i++ % frames.size()];
    if (i % frames.size() == 1) tracker->Reset();  // the sequence again from its start
    bench::RequireOk(tracker->Track(frame, &result));
    for (const ClassicHandResult& h : result.hands) {
      hands += h.result.hand.found ? 1 : 0;
      fingers += h.result.finger_count;
    }
    benchmark::DoNotOptimize(result);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["hands"] = hands / n;
  state.counters["fingers"] = fingers / n;
  state.SetLabel("two hands, random+kinect1");
}
BENCHMARK(BM_ClassicHands)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

// Cost of two hands (docs/two_hands.md, "Measured"): on 60 rendered frames of the two-hand
// choreography (`synth --hands 2`, seed 5, kinect1 noise, 320x240; the side-by-side and
// touching phases), per frame on one core:
// - BM_HandFinder: HandFinder::Find (two-step density clustering, segmentation and scores
//   per cluster, touching hands split) on the working frame;
// - BM_TrackPair: MultiHandTracker::track, the frames in order (hand finding, identities,
//   both hands tracked);
// - BM_TrackOneHand: Tracker::track on the same frames with the left hand not drawn (the
//   right hand alone, as one-hand tracking sees it).
//   build/tests/benchmarks/bench_two_hands
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gausshand/hands/hand_finder.h"
#include "gausshand/io/sequence.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/synth/synthesizer.h"
#include "gausshand/tracker/multi_hand.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

constexpr int kFrames = 60;

// The frames of the pair (draw "both") or of the right hand alone ("right").
const std::vector<Frame>& Frames(const std::string& draw) {
  static std::map<std::string, std::vector<Frame>> cache;
  auto it = cache.find(draw);
  if (it != cache.end()) return it->second;
  std::vector<Frame>& frames = cache[draw];
  SynthOptions o;
  o.out_folder = (std::filesystem::temp_directory_path() /
                  ("gausshand_bench_two_hands_" + draw + "_" + std::to_string(::getpid())))
                     .string();
  o.mesh_path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
  o.motion = "random";
  o.frames = kFrames;
  o.seed = 5;
  o.noise.model = NoiseModel::kKinect1;
  o.hands = 2;
  o.draw_hands = draw;
  o.write_labels = false;
  SynthSummary summary;
  SequenceReader reader;
  Status s = SynthesizeSequence(o, nullptr, &summary);
  if (s.ok()) s = reader.Open(o.out_folder);
  for (int i = 0; s.ok() && i < kFrames; ++i) {
    Frame f;
    s = reader.ReadFrame(i, &f);
    frames.push_back(f);
  }
  if (!s.ok()) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    frames.clear();
  }
  std::filesystem::remove_all(o.out_folder);
  return frames;
}

HandModel Model() {
  HandModel m;
  if (!LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &m).ok()) m = HandModel();
  return m;
}

void BM_HandFinder(benchmark::State& state) {
  const std::vector<Frame>& frames = Frames("both");
  if (frames.empty()) return state.SkipWithError("cannot render the frames (hand mesh missing?)");
  const TrackerOptions tracker_options;
  std::vector<Frame> working(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    bool reduced = false;
    if (!ReduceToWorkingResolution(frames[i], tracker_options, &working[i], &reduced).ok())
      return state.SkipWithError("reduction failed");
    if (!reduced) working[i] = frames[i];
  }
  HandFinder finder;
  HandFinderOptions o;
  HandFinding f;
  size_t i = 0;
  double hands = 0;
  for (auto _ : state) {
    const Frame& w = working[i++ % working.size()];
    if (!finder.Find(w.depth, w.depth_camera, o, {}, &f, &w.removed_by_planes).ok()) return state.SkipWithError("find");
    hands += f.hands.size();
  }
  state.counters["hands"] = benchmark::Counter(hands, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_HandFinder)->Unit(benchmark::kMicrosecond);

void BM_TrackPair(benchmark::State& state) {
  const std::vector<Frame>& frames = Frames("both");
  if (frames.empty()) return state.SkipWithError("cannot render the frames (hand mesh missing?)");
  std::unique_ptr<MultiHandTracker> tracker;
  if (!MultiHandTracker::Create(Model(), MultiHandOptions(), nullptr, &tracker).ok())
    return state.SkipWithError("cannot create the tracker (shipped model or forest missing?)");
  size_t i = 0;
  double hands = 0;
  for (auto _ : state) {
    if (i % frames.size() == 0) tracker->Reset();
    const MultiTrackResult r = tracker->track(frames[i++ % frames.size()]);
    for (const HandTrackResult& h : r.hands) hands += h.result.tracked;
  }
  state.counters["tracked_hands"] = benchmark::Counter(hands, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TrackPair)->Unit(benchmark::kMillisecond)->Iterations(3 * kFrames);

void BM_TrackOneHand(benchmark::State& state) {
  const std::vector<Frame>& frames = Frames("right");
  if (frames.empty()) return state.SkipWithError("cannot render the frames (hand mesh missing?)");
  std::unique_ptr<Tracker> tracker;
  if (!Tracker::Create(Model(), TrackerOptions(), &tracker).ok())
    return state.SkipWithError("cannot create the tracker (shipped model or forest missing?)");
  size_t i = 0;
  double hands = 0;
  for (auto _ : state) {
    if (i % frames.size() == 0) tracker->Reset(), tracker->ResetShape();
    hands += tracker->track(frames[i++ % frames.size()]).tracked;
  }
  state.counters["tracked_hands"] = benchmark::Counter(hands, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TrackOneHand)->Unit(benchmark::kMillisecond)->Iterations(3 * kFrames);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

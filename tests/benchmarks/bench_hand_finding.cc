// Cost of hand finding (docs/hand_finding.md): HandSegmenter::Segment at 320x240 on one
// core, scoring every candidate (the default) against taking the nearest blob
// (score_candidates = false, the segmentation before hand finding); the difference is what
// hand finding adds per frame. Scenes: 30 rendered frames of `random` motion with kinect1
// noise and clutter: none; a wall; the near box, the cup and a head and torso; the three
// with no hand.
//   build/tests/benchmarks/bench_hand_finding
#include <benchmark/benchmark.h>

#include <cstdio>
#include <vector>

#include "gausshand/image/segmentation.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "gausshand/synth/sensor_noise.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

struct Scene {
  Camera camera;  // 320 x 240, Dexter 1 intrinsics
  std::vector<DepthImage> frames;
};

// kind 0: no clutter, 1: wall, 2: near box + cup + head, 3: the same without the hand.
const Scene& Frames(int kind) {
  static std::vector<Scene> scenes = [] {
    std::vector<Scene> all(4);
    HandMesh mesh;
    const Status s =
        LoadHandMesh(DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight), &mesh);
    if (!s.ok()) {
      std::fprintf(stderr, "%s\n", s.message().c_str());
      return all;
    }
    for (int k = 0; k < 4; ++k) {
      HandSceneOptions o;
      o.clutter.wall = k == 1;
      o.clutter.near_box = o.clutter.cup = o.clutter.head = k >= 2;
      o.draw_hand = o.forearm = k != 3;
      o.seed = 5;
      HandScene scene;
      MotionOptions mo;
      mo.motion = "random";
      mo.seed = 5;
      MotionGenerator motion;
      if (!HandScene::Create(mesh, o, &scene).ok() ||
          !MotionGenerator::Create(scene.skeleton(), mo, &motion).ok())
        continue;
      SensorNoiseOptions noise;
      noise.model = NoiseModel::kKinect1;
      PosedScene posed;
      RenderBuffers buffers;
      for (int i = 0; i < 30; ++i) {
        scene.Pose(motion.Sample(2 * i).dofs, false, &posed);
        scene.Render(all[k].camera, posed, nullptr, &buffers);
        ApplySensorNoise(noise, all[k].camera, 5, i, &buffers.raster.depth);
        all[k].frames.push_back(buffers.raster.depth);
      }
    }
    return all;
  }();
  return scenes[kind];
}

void BM_Segment(benchmark::State& state) {
  const Scene& scene = Frames(static_cast<int>(state.range(0)));
  if (scene.frames.empty()) {
    state.SkipWithError("cannot render the scene (hand mesh missing?)");
    return;
  }
  SegmentationOptions o;
  o.score_candidates = state.range(1) != 0;
  HandSegmenter segmenter;
  HandSegmentation seg;
  size_t i = 0;
  int found = 0, candidates = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        segmenter.Segment(scene.frames[i++ % scene.frames.size()], scene.camera, o, nullptr, &seg));
    found += seg.found;
    candidates += static_cast<int>(seg.candidates.size());
  }
  static const char* kScenes[] = {"hand", "hand+wall", "hand+box+cup+head",
                                  "box+cup+head, no hand"};
  state.SetLabel(std::string(kScenes[state.range(0)]) +
                 (o.score_candidates ? ", scored" : ", nearest"));
  state.counters["found"] = benchmark::Counter(found, benchmark::Counter::kAvgIterations);
  state.counters["candidates"] = benchmark::Counter(candidates, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Segment)->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

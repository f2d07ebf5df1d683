// Benchmarks of the hand-part forest and the detection stages on 320x240 frames rendered
// from the shipped WebXR hand mesh (synth) in random poses with a forearm, single core:
// hand region, forest classification (the DESIGN budget: <= 1.5-2 ms), fingertip
// detection, and the detection hypothesis (IK). Needs models/forest.bin.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "gausshand/detection/fingertips.h"
#include "gausshand/detection/pose_fit.h"
#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

struct BenchData {
  bool ok = false;
  std::string error;
  RandomForest forest;
  Camera camera;
  std::vector<DepthImage> frames;
  std::vector<HandRegion> regions;
  std::vector<PartMap> maps;
  std::vector<HandDetections> detections;
  Skeleton skeleton{DefaultRightHandDefinition()};
};

const BenchData& Data() {
  static const BenchData data = [] {
    BenchData d;
    const std::string models = testing_support::ModelsDir();
    Status st = RandomForest::Load(models + "/forest.bin", &d.forest);
    if (!st.ok()) {
      d.error = st.message();
      return d;
    }
    HandMesh mesh;
    st = LoadHandMesh(DefaultHandMeshPath(models, Handedness::kRight), &mesh);
    HandScene scene;
    if (st.ok()) st = HandScene::Create(mesh, HandSceneOptions(), &scene);
    MotionGenerator motion;
    MotionOptions mo;
    mo.motion = "random";
    mo.seed = 77;
    if (st.ok()) st = MotionGenerator::Create(scene.skeleton(), mo, &motion);
    if (!st.ok()) {
      d.error = st.message();
      return d;
    }
    d.skeleton = scene.skeleton();
    for (int f = 0; f < 20; ++f) {
      PosedScene posed;
      scene.Pose(motion.Sample(f * 9).dofs, false, &posed);
      RenderBuffers buffers;
      scene.Render(d.camera, posed, nullptr, &buffers);
      const DepthImage& depth = buffers.raster.depth;
      HandRegion region;
      if (!FindHandRegion(depth, d.camera, HandRegionOptions(), &region).ok()) continue;
      PartMap map;
      if (!d.forest.Classify(depth, d.camera, region, ClassifyOptions(), &map).ok()) continue;
      HandDetections det;
      if (!DetectHandParts(depth, d.camera, map, FingertipDetectionOptions(), &det).ok()) continue;
      d.frames.push_back(depth);
      d.regions.push_back(region);
      d.maps.push_back(map);
      d.detections.push_back(det);
    }
    d.ok = !d.frames.empty();
    if (!d.ok) d.error = "no frame with a hand region";
    return d;
  }();
  return data;
}

void BM_HandRegion(benchmark::State& state) {
  const BenchData& d = Data();
  if (!d.ok) return state.SkipWithError(d.error.c_str());
  HandRegion region;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(FindHandRegion(d.frames[i % d.frames.size()], d.camera, HandRegionOptions(), &region));
    ++i;
  }
}
BENCHMARK(BM_HandRegion)->Unit(benchmark::kMillisecond);

void BM_ForestClassify(benchmark::State& state) {
  const BenchData& d = Data();
  if (!d.ok) return state.SkipWithError(d.error.c_str());
  ClassifyOptions o;
  o.stride = static_cast<int>(state.range(0));
  o.max_trees = static_cast<int>(state.range(1));
  PartMap map;
  size_t i = 0;
  double pixels = 0;
  for (auto _ : state) {
    const size_t k = i % d.frames.size();
    benchmark::DoNotOptimize(d.forest.Classify(d.frames[k], d.camera, d.regions[k], o, &map));
    pixels += d.regions[k].num_pixels;
    ++i;
  }
  state.counters["region_pixels"] = pixels / std::max<size_t>(1, i);
  state.counters["trees"] = o.max_trees > 0 ? o.max_trees : d.forest.num_trees();
}
BENCHMARK(BM_ForestClassify)
    ->ArgNames({"stride", "trees"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 2})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

void BM_DetectHandParts(benchmark::State& state) {
  const BenchData& d = Data();
  if (!d.ok) return state.SkipWithError(d.error.c_str());
  FingertipDetectionOptions o;
  o.pixel_stride = static_cast<int>(state.range(0));
  HandDetections det;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i % d.frames.size();
    benchmark::DoNotOptimize(DetectHandParts(d.frames[k], d.camera, d.maps[k], o, &det));
    ++i;
  }
}
BENCHMARK(BM_DetectHandParts)->ArgName("pixel_stride")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_FitPoseToDetections(benchmark::State& state) {
  const BenchData& d = Data();
  if (!d.ok) return state.SkipWithError(d.error.c_str());
  size_t i = 0;
  Dofs pose;
  for (auto _ : state) {
    const size_t k = i % d.frames.size();
    benchmark::DoNotOptimize(FitPoseToDetections(d.skeleton, d.detections[k], DetectionFitOptions(), &pose, nullptr));
    ++i;
  }
}
BENCHMARK(BM_FitPoseToDetections)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

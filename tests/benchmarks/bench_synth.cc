// Speed of synthetic rendering (docs/synth.md): posing the skinned WebXR hand (LBS) and
// rasterizing depth + part labels at 320x240 on one core, with and without forearm and
// clutter; sensor noise; a shaded colour view; large-plane removal on rendered frames.
// items_per_second = frames per second.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "gausshand/image/plane_removal.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "gausshand/synth/sensor_noise.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

struct Fixture {
  HandScene scene;
  MotionGenerator motion;
  bool ok = false;
  int frame = 0;  // the next frame of PoseNext

  Fixture(bool forearm, bool clutter, const std::string& motion_name) {
    HandMesh mesh;
    const Status s =
        LoadHandMesh(DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight), &mesh);
    if (!s.ok()) {
      std::fprintf(stderr, "%s\n", s.message().c_str());
      return;
    }
    HandSceneOptions o;
    o.forearm = forearm;
    o.clutter.wall = o.clutter.table = o.clutter.object = clutter;
    MotionOptions mo;
    mo.motion = motion_name;
    ok = HandScene::Create(mesh, o, &scene).ok() && MotionGenerator::Create(scene.skeleton(), mo, &motion).ok();
  }

  // ok, else the benchmark marked skipped.
  bool Ready(benchmark::State& state) const {
    if (!ok) state.SkipWithError("cannot load the hand mesh");
    return ok;
  }

  // The next of 300 frames of the motion posed into *posed (with colours when `colors`).
  void PoseNext(bool colors, PosedScene* posed) {
    scene.Pose(motion.Sample(frame++ % 300).dofs, colors, posed);
  }
};

void RenderDepthLabels(benchmark::State& state, bool forearm, bool clutter) {
  Fixture f(forearm, clutter, "random");
  if (!f.Ready(state)) return;
  const Camera camera;  // 320 x 240, Dexter 1 intrinsics
  PosedScene posed;
  RenderBuffers buffers;
  for (auto _ : state) {
    f.PoseNext(false, &posed);
    f.scene.Render(camera, posed, nullptr, &buffers);
    benchmark::DoNotOptimize(buffers.raster.depth.data.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_DepthLabels_Hand(benchmark::State& state) { RenderDepthLabels(state, false, false); }
void BM_DepthLabels_HandForearm(benchmark::State& state) { RenderDepthLabels(state, true, false); }
void BM_DepthLabels_HandForearmClutter(benchmark::State& state) { RenderDepthLabels(state, true, true); }
BENCHMARK(BM_DepthLabels_Hand);
BENCHMARK(BM_DepthLabels_HandForearm);
BENCHMARK(BM_DepthLabels_HandForearmClutter);

void BM_PoseOnly(benchmark::State& state) {
  Fixture f(true, false, "random");
  if (!f.Ready(state)) return;
  PosedScene posed;
  for (auto _ : state) {
    f.PoseNext(false, &posed);
    benchmark::DoNotOptimize(posed.vertices.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseOnly);

// Renders frame `t` of the `random` motion (with or without clutter) into *buffers, for
// benchmarks of what follows rendering; false (the benchmark skipped) without the mesh.
bool RenderOneFrame(bool clutter, int t, RenderBuffers* buffers, benchmark::State& state) {
  Fixture f(true, clutter, "random");
  if (!f.Ready(state)) return false;
  PosedScene posed;
  f.scene.Pose(f.motion.Sample(t).dofs, false, &posed);
  f.scene.Render(Camera(), posed, nullptr, buffers);
  return true;
}

void Noise(benchmark::State& state, NoiseModel model) {
  RenderBuffers buffers;
  if (!RenderOneFrame(true, 0, &buffers, state)) return;
  const Camera camera;
  SensorNoiseOptions o;
  o.model = model;
  int frame = 0;
  for (auto _ : state) {
    DepthImage d = buffers.raster.depth;
    ApplySensorNoise(o, camera, 1, frame++, &d);
    benchmark::DoNotOptimize(d.data.data());
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_NoiseKinect1(benchmark::State& state) { Noise(state, NoiseModel::kKinect1); }
void BM_NoiseTof(benchmark::State& state) { Noise(state, NoiseModel::kTof); }
BENCHMARK(BM_NoiseKinect1);
BENCHMARK(BM_NoiseTof);

void BM_ColorView(benchmark::State& state) {
  Fixture f(true, true, "random");
  if (!f.Ready(state)) return;
  const Camera camera;
  PosedScene posed;
  ColorImage image;
  for (auto _ : state) {
    f.PoseNext(true, &posed);
    f.scene.RenderColor(camera, posed, &image);
    benchmark::DoNotOptimize(image.data.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ColorView);

// Large-plane removal (image/plane_removal.h, the tracker's first step) on rendered 320x240
// frames: the hand and forearm alone (no plane to remove) and with the wall, table and
// objects (two planes removed). Each iteration copies the depth (about 0.02 ms) and removes.
void PlaneRemoval(benchmark::State& state, bool clutter) {
  RenderBuffers buffers;
  if (!RenderOneFrame(clutter, 30, &buffers, state)) return;
  const Camera camera;
  const PlaneRemovalOptions options;
  size_t planes = 0;
  for (auto _ : state) {
    DepthImage depth = buffers.raster.depth;
    planes = RemoveLargePlanes(camera, options, &depth).size();
    benchmark::DoNotOptimize(depth.data.data());
  }
  state.counters["planes"] = static_cast<double>(planes);
  state.SetItemsProcessed(state.iterations());
}
void BM_PlaneRemoval_HandForearm(benchmark::State& state) { PlaneRemoval(state, false); }
void BM_PlaneRemoval_WallTableObjects(benchmark::State& state) { PlaneRemoval(state, true); }
BENCHMARK(BM_PlaneRemoval_HandForearm);
BENCHMARK(BM_PlaneRemoval_WallTableObjects);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

// Cost of the colour Gaussian images (docs/multiview.md, "Colour Gaussian images"): the
// colour quadtree (ColorDecomposer::Decompose) of one 320x240 view over the hand's region
// (the depth hand region carried into the view with a 3 px margin) and over the whole view;
// the region projection; the skin region of a view, and of the window about the hand that
// colour-only tracking looks in; the per-pixel skin probabilities; one
// adaptation of the skin model (histograms and table). One core.
// Scenes: 20 frames of `pinch` seen by the 3-camera ring (`synth --cameras 3`):
//   0 "plain": light skin, fixed light, smooth background;
//   1 "hard": dark skin (0.9), changing light, colour noise 3, blur 0.7, cluttered backdrop.
//   build/tests/benchmarks/bench_color
#include <benchmark/benchmark.h>

#include <cstdio>
#include <vector>

#include "gausshand/core/parts.h"
#include "gausshand/image/color_gaussians.h"
#include "gausshand/image/skin_model.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "gausshand/synth/sensor_noise.h"
#include "gausshand/synth/synthesizer.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

struct ViewFrame {
  Camera camera;
  ColorImage image;
  ColorRegion region;  // the depth hand region in the view, 3 px margin
};

struct DepthFrame {
  DepthImage depth;
  Image<uint8_t> hand;
};

struct Scene {
  Camera depth_camera;
  std::vector<DepthFrame> depth_frames;
  std::vector<ViewFrame> views;  // frame-major, 3 per frame
  SkinModel skin;                // learned from frame 0's views
  bool ok = false;
};

const Scene& GetScene(int kind) {
  static std::vector<Scene> scenes = [] {
    std::vector<Scene> all(2);
    HandMesh mesh;
    const Status s = LoadHandMesh(DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight), &mesh);
    if (!s.ok()) {
      std::fprintf(stderr, "%s\n", s.message().c_str());
      return all;
    }
    for (int k = 0; k < 2; ++k) {
      Scene& scene = all[k];
      MotionOptions mo;
      mo.motion = "pinch";
      mo.seed = 11;
      HandSceneOptions so;
      so.anchor_m = mo.centre_m + Eigen::Vector3d(0, -0.03, 0);
      so.seed = 11;
      so.skin_tone = k == 0 ? 0.1 : 0.9;
      so.color_backdrop = k == 1;
      LightingOptions lighting;
      lighting.changing = k == 1;
      ColorNoiseOptions noise;
      if (k == 1) {
        noise.sigma = 3.0;
        noise.blur_sigma_px = 0.7;
      }
      HandScene hand_scene;
      MotionGenerator motion;
      if (!HandScene::Create(mesh, so, &hand_scene).ok() ||
          !MotionGenerator::Create(hand_scene.skeleton(), mo, &motion).ok())
        continue;
      const std::vector<Camera> ring = ColorCameraRing(scene.depth_camera, 3, so.anchor_m, 0.5);
      PosedScene posed;
      RenderBuffers buffers;
      RegionProjectionOptions region_options;
      region_options.margin_px = 3;
      std::vector<SkinSamples> samples;
      for (int i = 0; i < 20; ++i) {
        hand_scene.Pose(motion.Sample(2 * i).dofs, true, &posed);
        hand_scene.Render(scene.depth_camera, posed, nullptr, &buffers);
        DepthFrame d;
        d.depth = buffers.raster.depth;
        d.hand = Image<uint8_t>(d.depth.width, d.depth.height, 0);
        for (size_t p = 0; p < d.hand.data.size(); ++p) d.hand.data[p] = buffers.raster.labels.data[p] >= kPartForearm;
        const ColorLighting light = lighting.changing ? LightingAt(lighting, 11, 2 * i / 30.0) : ColorLighting();
        for (int v = 0; v < 3; ++v) {
          ViewFrame f;
          f.camera = ring[v];
          hand_scene.RenderColor(f.camera, posed, light, &f.image);
          if (noise.any()) ApplyColorNoise(noise, 11, i, v, &f.image);
          if (!ProjectDepthRegionToView(d.depth, d.hand, scene.depth_camera, f.camera, region_options, &f.region).ok())
            return all;
          scene.views.push_back(std::move(f));
        }
        scene.depth_frames.push_back(std::move(d));
      }
      for (int v = 0; v < 3; ++v) samples.push_back({&scene.views[v].image, &scene.views[v].region.mask, nullptr});
      scene.ok = SkinModel::Learn(samples, SkinModelOptions(), &scene.skin).ok();
    }
    return all;
  }();
  return scenes[kind];
}

const char* const kSceneNames[] = {"plain", "hard"};

bool Ready(benchmark::State& state, const Scene& scene) {
  if (!scene.ok) state.SkipWithError("cannot render the scene (hand mesh missing?)");
  return scene.ok;
}

// range(0): scene; range(1): 0 = the hand's region, 1 = the whole view.
void BM_DecomposeColor(benchmark::State& state) {
  const Scene& scene = GetScene(static_cast<int>(state.range(0)));
  if (!Ready(state, scene)) return;
  std::vector<ColorRegion> whole;
  if (state.range(1) == 1)
    for (const ViewFrame& f : scene.views) {
      ColorRegion r;
      r.mask = Image<uint8_t>(f.image.width, f.image.height, 1);
      r.x_end = f.image.width;
      r.y_end = f.image.height;
      r.pixel_count = f.image.width * f.image.height;
      whole.push_back(r);
    }
  ColorDecomposer decomposer;
  ColorImageGaussians out;
  size_t i = 0;
  double gaussians = 0, pixels = 0;
  for (auto _ : state) {
    const size_t k = i++ % scene.views.size();
    const ColorRegion& region = whole.empty() ? scene.views[k].region : whole[k];
    benchmark::DoNotOptimize(decomposer.Decompose(scene.views[k].image, region, scene.skin, ColorQuadtreeOptions(), &out));
    gaussians += static_cast<double>(out.gaussians.size());
    pixels += region.pixel_count;
  }
  state.SetLabel(std::string(kSceneNames[state.range(0)]) + (state.range(1) ? ", whole view" : ", hand region"));
  state.counters["gaussians"] = benchmark::Counter(gaussians, benchmark::Counter::kAvgIterations);
  state.counters["region_px"] = benchmark::Counter(pixels, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_DecomposeColor)->Args({0, 0})->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMicrosecond);

void BM_ProjectDepthRegionToView(benchmark::State& state) {
  const Scene& scene = GetScene(1);
  if (!Ready(state, scene)) return;
  RegionProjectionOptions o;
  o.margin_px = 3;
  RegionProjector projector;
  ColorRegion region;
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ % scene.views.size();
    const DepthFrame& d = scene.depth_frames[k / 3];
    benchmark::DoNotOptimize(projector.Project(d.depth, d.hand, scene.depth_camera, scene.views[k].camera, o, &region));
  }
}
BENCHMARK(BM_ProjectDepthRegionToView)->Unit(benchmark::kMicrosecond);

void BM_FindSkinRegion(benchmark::State& state) {
  const Scene& scene = GetScene(1);
  if (!Ready(state, scene)) return;
  SkinRegionFinder finder;
  ColorRegion region;
  size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(finder.Find(scene.views[i++ % scene.views.size()].image, scene.skin, SkinRegionOptions(), &region));
}
BENCHMARK(BM_FindSkinRegion)->Unit(benchmark::kMicrosecond);

// Colour alone while tracking: every skin pixel of the hand's box in the view (here the depth
// hand region's box) widened by 20 px, as the tracker asks for it.
void BM_FindSkinRegionInWindow(benchmark::State& state) {
  const Scene& scene = GetScene(1);
  if (!Ready(state, scene)) return;
  SkinRegionOptions all;
  all.max_components = 1 << 20;
  all.min_component_pixels = 1;
  SkinRegionFinder finder;
  ColorRegion region;
  size_t i = 0;
  double pixels = 0;
  for (auto _ : state) {
    const ViewFrame& f = scene.views[i++ % scene.views.size()];
    const PixelWindow window{f.region.x_begin - 20, f.region.y_begin - 20, f.region.x_end + 20, f.region.y_end + 20};
    benchmark::DoNotOptimize(finder.Find(f.image, scene.skin, all, &region, nullptr, &window));
    pixels += region.pixel_count;
  }
  state.counters["region_px"] = benchmark::Counter(pixels, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_FindSkinRegionInWindow)->Unit(benchmark::kMicrosecond);

void BM_SkinProbabilityImage(benchmark::State& state) {
  const Scene& scene = GetScene(1);
  if (!Ready(state, scene)) return;
  Image<float> p;
  size_t i = 0;
  for (auto _ : state) {
    scene.skin.ProbabilityImage(scene.views[i++ % scene.views.size()].image, &p);
    benchmark::DoNotOptimize(p.data.data());
  }
}
BENCHMARK(BM_SkinProbabilityImage)->Unit(benchmark::kMicrosecond);

// One adaptation from the three views of a frame (histograms, blur, 64^3 table).
void BM_SkinModelAdapt(benchmark::State& state) {
  const Scene& scene = GetScene(1);
  if (!Ready(state, scene)) return;
  SkinModel model = scene.skin;
  size_t frame = 0;
  for (auto _ : state) {
    const size_t k = 3 * (frame++ % scene.depth_frames.size());
    std::vector<SkinSamples> samples;
    for (size_t v = k; v < k + 3; ++v) samples.push_back({&scene.views[v].image, &scene.views[v].region.mask, nullptr});
    benchmark::DoNotOptimize(model.Adapt(samples, 0.1));
  }
}
BENCHMARK(BM_SkinModelAdapt)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();

// The depth camera's hand region carried into synthetic colour views (ProjectDepthRegionToView,
// image/color_gaussians.h) against the hand the colour views' own render shows.
#include <gtest/gtest.h>

#include "gausshand/core/parts.h"
#include "gausshand/image/color_gaussians.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "gausshand/synth/synthesizer.h"
#include "synth/hand_mesh_fixture.h"

namespace gausshand {
namespace {

Image<uint8_t> HandMask(const LabelImage& labels) {
  Image<uint8_t> mask(labels.width, labels.height, 0);
  for (size_t i = 0; i < labels.data.size(); ++i) mask.data[i] = labels.data[i] >= kPartPalm;
  return mask;
}

using ColorRegionSynth = HandMeshTest;

TEST_F(ColorRegionSynth, DepthHandRegionLandsOnTheHandInEachColourView) {
  MotionOptions mo;
  mo.motion = "fingercount";
  HandSceneOptions so;
  so.anchor_m = mo.centre_m + Eigen::Vector3d(0, -0.03, 0);  // as SynthesizeSequence places it
  so.clutter.object = true;
  HandScene scene;
  ASSERT_TRUE(HandScene::Create(mesh_, so, &scene).ok());
  MotionGenerator motion;
  ASSERT_TRUE(MotionGenerator::Create(scene.skeleton(), mo, &motion).ok());
  const Camera depth_camera;
  const std::vector<Camera> views = ColorCameraRing(depth_camera, 3, so.anchor_m, 0.5);
  ASSERT_EQ(views.size(), 3u);
  PosedScene posed;
  RenderBuffers depth_render, view_render;
  for (int frame : {0, 40}) {
    scene.Pose(motion.Sample(frame).dofs, false, &posed);
    scene.Render(depth_camera, posed, nullptr, &depth_render);
    const Image<uint8_t> depth_hand = HandMask(depth_render.raster.labels);
    for (const Camera& view : views) {
      ColorRegion region;
      ASSERT_TRUE(ProjectDepthRegionToView(depth_render.raster.depth, depth_hand, depth_camera, view,
                                           RegionProjectionOptions(), &region)
                      .ok());
      scene.Render(view, posed, nullptr, &view_render);
      const Image<uint8_t> truth = HandMask(view_render.raster.labels);
      int both = 0, either = 0, projected = 0;
      for (size_t i = 0; i < truth.data.size(); ++i) {
        both += region.mask.data[i] && truth.data[i];
        either += region.mask.data[i] || truth.data[i];
        projected += region.mask.data[i];
      }
      ASSERT_GT(projected, 500) << view.name;
      const double precision = static_cast<double>(both) / projected, iou = static_cast<double>(both) / either;
      // What is projected lies on the hand. The views at +-75 degrees (cam1, cam3) also see
      // a side of the hand the depth camera does not (measured IoU 0.47-0.61); the middle
      // view, near the depth camera, sees what it sees (0.97).
      EXPECT_GT(precision, 0.9) << view.name << " frame " << frame;
      EXPECT_GT(iou, view.name == "cam2" ? 0.9 : 0.4) << view.name << " frame " << frame;
      RecordProperty(view.name + "_frame" + std::to_string(frame) + "_iou", std::to_string(iou));
      std::printf("%s frame %d: precision %.3f IoU %.3f\n", view.name.c_str(), frame, precision, iou);
    }
  }
}

}  // namespace
}  // namespace gausshand

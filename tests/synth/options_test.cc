// IsValid of the synth module's options (SynthOptions and SensorNoiseOptions; motion and
// scene options have their own tests): each invalid field is rejected by name, nested
// options with their prefix ("noise: ...").
#include <cmath>

#include <gtest/gtest.h>

#include "gausshand/synth/sensor_noise.h"
#include "gausshand/synth/synthesizer.h"
#include "support/options_test_util.h"

namespace gausshand {
namespace {

TEST(SynthOptionsTest, SynthOptionsNameTheInvalidField) {
  SynthOptions valid;
  valid.out_folder = "/tmp/unused";
  valid.mesh_path = "/tmp/unused.glb";  // IsValid does not open files
  ExpectInvalidField(valid, [](SynthOptions& o) { o.out_folder.clear(); }, "out_folder");
  ExpectInvalidField(valid, [](SynthOptions& o) { o.mesh_path.clear(); }, "mesh_path");
  ExpectInvalidField(valid, [](SynthOptions& o) { o.frames = 0; }, "frames");
  ExpectInvalidField(valid, [](SynthOptions& o) { o.fps = 0; }, "fps");
  ExpectInvalidField(valid, [](SynthOptions& o) { o.color_cameras = 17; }, "color_cameras");
  ExpectInvalidField(valid, [](SynthOptions& o) { o.noise.edge_jump_m = 0; }, "noise: edge_jump_m");
  ExpectInvalidField(valid, [](SynthOptions& o) { o.motion = "dance"; }, "dance");
}

TEST(SynthOptionsTest, SensorNoiseOptionsNameTheInvalidField) {
  const SensorNoiseOptions valid;
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.kinect_baseline_m = 0; }, "kinect_baseline_m");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.kinect_focal_px_at_640 = NAN; }, "kinect_focal_px_at_640");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.kinect_sigma_z_coefficient = -1; },
                     "kinect_sigma_z_coefficient");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.kinect_disparity_step_px = 0; },
                     "kinect_disparity_step_px");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.kinect_edge_dropout = 1.5; }, "kinect_edge_dropout");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.kinect_max_depth_m = 0; }, "kinect_max_depth_m");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.tof_sigma_at_half_metre_m = -1; },
                     "tof_sigma_at_half_metre_m");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.tof_flying_probability = -0.1; },
                     "tof_flying_probability");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.tof_max_depth_m = 0; }, "tof_max_depth_m");
  ExpectInvalidField(valid, [](SensorNoiseOptions& o) { o.edge_jump_m = NAN; }, "edge_jump_m");
}

TEST(SynthOptionsDeathTest, ApplySensorNoiseChecksItsOptions) {
  SensorNoiseOptions bad;
  bad.model = NoiseModel::kKinect1;
  bad.kinect_baseline_m = 0;
  Camera camera;
  DepthImage depth(camera.width, camera.height, 0.5f);
  EXPECT_DEATH(ApplySensorNoise(bad, camera, 1, 0, &depth), "kinect_baseline_m");
}

TEST(SynthOptionsTest, SynthesizeSequenceReturnsTheError) {
  SynthOptions o;
  o.mesh_path = "/tmp/unused.glb";
  SynthSummary summary;
  const Status s = SynthesizeSequence(o, nullptr, &summary);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("out_folder"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace gausshand

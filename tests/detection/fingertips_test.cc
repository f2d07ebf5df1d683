#include "gausshand/detection/fingertips.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/test_camera.h"

namespace gausshand {
namespace {

// A flat scene at 0.4 m: a palm square, an index finger (base and tip strips) pointing up
// (-y) from the palm, and a thumb tip strip to the side. The part map is one-hot from the
// drawn labels, so the detections have a known answer.
struct Scene {
  Camera camera;
  DepthImage depth;
  LabelImage labels;
  PartMap map;
};

Scene MakeScene() {
  Scene s;
  s.camera = PinholeCamera(320, 240, 224.0, 224.0, 160, 120);
  s.depth = DepthImage(320, 240, 0.0f);
  s.labels = LabelImage(320, 240, 0);
  const double z = 0.4;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const double X = (x - 160) * z / 224.0, Y = (y - 120) * z / 224.0;
      int label = -1;
      if (std::abs(X) < 0.04 && Y > 0.0 && Y < 0.08) label = kPartPalm;
      else if (std::abs(X - 0.01) < 0.009 && Y <= 0.0 && Y > -0.045) label = kPartIndexBase;
      else if (std::abs(X - 0.01) < 0.008 && Y <= -0.045 && Y > -0.09) label = kPartIndexTip;
      else if (X >= 0.06 && X < 0.09 && std::abs(Y - 0.03) < 0.008) label = kPartThumbTip;
      if (label < 0) continue;
      s.depth.at(x, y) = static_cast<float>(z);
      s.labels.at(x, y) = static_cast<uint8_t>(label);
    }
  PartMap& m = s.map;
  m.width = 320;
  m.height = 240;
  m.roi_x = m.roi_y = 0;
  m.roi_width = 320;
  m.roi_height = 240;
  m.probabilities.assign(320 * 240 * kNumParts, 0.0f);
  m.labels = s.labels;
  m.classified = Image<uint8_t>(320, 240, 0);
  for (int i = 0; i < 320 * 240; ++i)
    if (s.depth.data[i] > 0) {
      m.classified.data[i] = 1;
      m.probabilities[i * kNumParts + s.labels.data[i]] = 1.0f;
    }
  return s;
}

TEST(FingertipsTest, DetectsLabelledTipsAndPalmWithKnownPositions) {
  const Scene s = MakeScene();
  FingertipDetectionOptions o;
  HandDetections d;
  ASSERT_TRUE(DetectHandParts(s.depth, s.camera, s.map, o, &d).ok());
  ASSERT_TRUE(d.palm.found);
  // The palm's mode (0, 0.04) pushed behind the surface, then moved towards the finger base.
  EXPECT_NEAR(d.palm.position_m.x(), 0.0, 0.006);
  EXPECT_NEAR(d.palm.position_m.y(), 0.04 * (0.4 + o.palm_depth_offset_m) / 0.4 - o.palm_towards_fingers_m, 0.006);
  EXPECT_NEAR(d.palm.position_m.z(), 0.4 + o.palm_depth_offset_m, 1e-3);
  EXPECT_LT(d.palm_normal.z(), -0.99);
  EXPECT_EQ(d.NumFingertips(), 2);
  const PartDetection& index = d.fingertips[1];
  ASSERT_TRUE(index.found);
  // The tip is the far end of the strip (y = -0.09 m), moved tip_extension_m further along
  // it (the visible end of a real finger lies short of the finger's end), then pushed
  // along the ray.
  const double scale = 1.0 + o.tip_depth_offset_m / 0.4;
  EXPECT_NEAR(index.position_m.x(), 0.01 * scale, 0.003);
  EXPECT_NEAR(index.position_m.y(), (-0.09 - o.tip_extension_m) * scale, 0.006);
  EXPECT_GT(index.confidence, 0.9);
  ASSERT_TRUE(d.finger_bases[1].found);
  EXPECT_NEAR(d.finger_bases[1].position_m.y(), -0.0225 * (1 + o.base_depth_offset_m / 0.4), 0.006);
  // The thumb strip has no base: its direction comes from the palm, far end at x = 0.09.
  ASSERT_TRUE(d.fingertips[0].found);
  EXPECT_NEAR(d.fingertips[0].position_m.x(), (0.09 + o.tip_extension_m) * scale, 0.008);
  // Without the extension the tip is the visible far end itself.
  FingertipDetectionOptions no_extension = o;
  no_extension.tip_extension_m = 0.0;
  HandDetections at_end;
  ASSERT_TRUE(DetectHandParts(s.depth, s.camera, s.map, no_extension, &at_end).ok());
  ASSERT_TRUE(at_end.fingertips[1].found);
  EXPECT_NEAR(at_end.fingertips[1].position_m.y(), -0.09 * scale, 0.006);
  EXPECT_NEAR(index.position_m.y() - at_end.fingertips[1].position_m.y(), -o.tip_extension_m * scale, 0.002);
  for (int f = 2; f < kNumFingers; ++f) EXPECT_FALSE(d.fingertips[f].found);
  EXPECT_NEAR(index.pixel.x(), s.camera.Project(index.position_m).x(), 1e-9);
}

TEST(FingertipsTest, ConfidenceFollowsMassAndEmptyMapFindsNothing) {
  Scene s = MakeScene();
  FingertipDetectionOptions o;
  o.full_tip_mass_m2 = 1.0;  // unreachable: confidences tiny, all dropped
  HandDetections d;
  ASSERT_TRUE(DetectHandParts(s.depth, s.camera, s.map, o, &d).ok());
  EXPECT_EQ(d.NumFingertips(), 0);
  std::fill(s.map.classified.data.begin(), s.map.classified.data.end(), 0);
  ASSERT_TRUE(DetectHandParts(s.depth, s.camera, s.map, FingertipDetectionOptions(), &d).ok());
  EXPECT_FALSE(d.palm.found);
  EXPECT_EQ(d.NumFingertips(), 0);
}

TEST(FingertipsTest, RejectsBadInput) {
  const Scene s = MakeScene();
  HandDetections d;
  FingertipDetectionOptions o;
  o.tip_bandwidth_m = 0;
  EXPECT_FALSE(DetectHandParts(s.depth, s.camera, s.map, o, &d).ok());
  for (double extension : {-0.001, 0.05, std::nan("")}) {
    o = FingertipDetectionOptions();
    o.tip_extension_m = extension;
    const Status st = DetectHandParts(s.depth, s.camera, s.map, o, &d);
    EXPECT_FALSE(st.ok()) << extension;
    EXPECT_NE(st.message().find("tip_extension_m"), std::string::npos) << st.message();
  }
  DepthImage small(4, 4, 0.4f);
  EXPECT_FALSE(DetectHandParts(small, s.camera, s.map, FingertipDetectionOptions(), &d).ok());
}

}  // namespace
}  // namespace gausshand

namespace gausshand {
namespace {

// The middle finger's tip label also on the index tip (a forest confusion): two fingers'
// tips at one place. Only the index (its base is detected, and it is more confident) keeps
// it; with the test disabled both are reported.
TEST(FingertipsTest, TwoFingersTipsAtOnePlaceKeepOne) {
  Scene s = MakeScene();
  for (int i = 0; i < 320 * 240; ++i)
    if (s.labels.data[i] == kPartIndexTip && s.depth.data[i] > 0) s.map.probabilities[i * kNumParts + kPartMiddleTip] = 0.6f;
  FingertipDetectionOptions o;
  HandDetections d;
  ASSERT_TRUE(DetectHandParts(s.depth, s.camera, s.map, o, &d).ok());
  EXPECT_TRUE(d.fingertips[1].found);
  EXPECT_FALSE(d.fingertips[2].found);
  EXPECT_FALSE(d.tip_centres[2].found);
  o.min_tip_separation_m = 0;
  ASSERT_TRUE(DetectHandParts(s.depth, s.camera, s.map, o, &d).ok());
  EXPECT_TRUE(d.fingertips[1].found);
  ASSERT_TRUE(d.fingertips[2].found);
  EXPECT_LT((d.fingertips[1].position_m - d.fingertips[2].position_m).norm(), 0.012);
  o.min_tip_separation_m = -1;
  EXPECT_FALSE(DetectHandParts(s.depth, s.camera, s.map, o, &d).ok());
}

}  // namespace
}  // namespace gausshand

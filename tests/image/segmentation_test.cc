#include "gausshand/image/segmentation.h"

#include <gtest/gtest.h>

namespace gausshand {
namespace {

// Four "fingers" (7 px = 1.5 cm wide strips at 0.45 m) above a palm disc of radius 22 px (4.4 cm)
// centred at (160, 90), reaching y = 33: hand finding (image/hand_shape.h) needs them.
bool OnFinger(int x, int y) {
  if (y < 33 || y > 85) return false;
  for (int fx : {140, 153, 166, 179})
    if (x >= fx && x < fx + 7) return true;
  return false;
}

// A scene: background wall at 1.2 m, a "hand" (palm disc and fingers) at 0.45 m and an
// "arm" strip from the disc to the bottom border at 0.47-0.55 m (continuous in depth with
// the hand).
DepthImage Scene(const Camera& c) {
  DepthImage d(c.width, c.height, 1.2f);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      const double dx = x - 160, dy = y - 90;
      if (dx * dx + dy * dy < 22 * 22 || OnFinger(x, y)) d.at(x, y) = 0.45f;
      else if (std::abs(dx) < 14 && y > 90) d.at(x, y) = static_cast<float>(0.45 + 0.0008 * (y - 90));
    }
  }
  return d;
}

TEST(Segmentation, FindsNearestBlobAndCutsForearmWithHint) {
  Camera c;
  DepthImage d = Scene(c);
  HandSegmentation seg;
  SegmentationOptions o;
  WristHint hint;
  hint.wrist_m = c.Unproject(160, 120, 0.45);
  hint.direction = Eigen::Vector3d(0, -1, 0);
  ASSERT_TRUE(SegmentHand(d, c, o, &hint, &seg).ok());
  ASSERT_TRUE(seg.found) << seg.message;
  EXPECT_TRUE(seg.forearm_cut);
  EXPECT_EQ(seg.mask.at(160, 90), 1);
  EXPECT_EQ(seg.mask.at(5, 5), 0);     // wall
  EXPECT_EQ(seg.mask.at(160, 200), 0); // forearm beyond the wrist
  EXPECT_EQ(seg.y_begin, 33);  // the fingertips
  EXPECT_LE(seg.y_end, 126);
  EXPECT_NEAR(seg.near_depth_m, 0.45, 1e-6);
}

TEST(Segmentation, CutsForearmWithoutHintAtTheBorderEnd) {
  Camera c;
  DepthImage d = Scene(c);
  HandSegmentation seg;
  SegmentationOptions o;
  o.max_hand_extent_m = 0.1;
  // A 10 cm "hand" keeps too little of the palm and too much arm to score as a hand: this
  // test is about where the cut falls, so the nearest candidate is taken.
  o.score_candidates = false;
  ASSERT_TRUE(SegmentHand(d, c, o, nullptr, &seg).ok());
  ASSERT_TRUE(seg.found) << seg.message;
  EXPECT_TRUE(seg.forearm_cut);
  EXPECT_EQ(seg.mask.at(160, 80), 1);
  EXPECT_EQ(seg.mask.at(160, 235), 0);
}

TEST(Segmentation, IgnoresSmallNearSpecks) {
  Camera c;
  DepthImage d = Scene(c);
  for (int y = 10; y < 14; ++y)
    for (int x = 10; x < 14; ++x) d.at(x, y) = 0.2f;  // 16 px, nearer than the hand
  HandSegmentation seg;
  ASSERT_TRUE(SegmentHand(d, c, SegmentationOptions(), nullptr, &seg).ok());
  ASSERT_TRUE(seg.found);
  EXPECT_EQ(seg.mask.at(11, 11), 0);
  EXPECT_NEAR(seg.near_depth_m, 0.45, 1e-6);
}

TEST(Segmentation, NoHandAndBadInput) {
  Camera c;
  DepthImage empty(c.width, c.height, 0.0f);
  HandSegmentation seg;
  ASSERT_TRUE(SegmentHand(empty, c, SegmentationOptions(), nullptr, &seg).ok());
  EXPECT_FALSE(seg.found);
  EXPECT_FALSE(seg.message.empty());
  DepthImage wrong(10, 10, 0.5f);
  const Status s = SegmentHand(wrong, c, SegmentationOptions(), nullptr, &seg);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("does not match"), std::string::npos);
  SegmentationOptions bad;
  bad.band_m = -1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("band_m"), std::string::npos);
}

}  // namespace
}  // namespace gausshand

namespace gausshand {
namespace {

TEST(Segmentation, SearchWindowGivesTheSameHandAndFallsBack) {
  Camera c;
  DepthImage d(c.width, c.height, 0.0f);  // no background: only the hand (palm and fingers)
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x)
      if ((x - 160) * (x - 160) + (y - 90) * (y - 90) < 22 * 22 || OnFinger(x, y)) d.at(x, y) = 0.45f;
  HandSegmentation full, windowed, elsewhere;
  HandSegmenter segmenter;
  ASSERT_TRUE(segmenter.Segment(d, c, SegmentationOptions(), nullptr, &full).ok());
  PixelWindow around{110, 20, 210, 140};
  ASSERT_TRUE(segmenter.Segment(d, c, SegmentationOptions(), nullptr, &windowed, &around).ok());
  ASSERT_TRUE(windowed.found);
  EXPECT_EQ(windowed.mask.data, full.mask.data);
  PixelWindow empty_corner{0, 200, 40, 240};  // no data there: falls back to the whole frame
  ASSERT_TRUE(segmenter.Segment(d, c, SegmentationOptions(), nullptr, &elsewhere, &empty_corner).ok());
  ASSERT_TRUE(elsewhere.found);
  EXPECT_EQ(elsewhere.mask.data, full.mask.data);
}

}  // namespace
}  // namespace gausshand

#include "gausshand/hands/hand_finder.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "support/hand_shapes.h"

namespace gausshand {
namespace {

// An open hand (support/hand_shapes.h) with its forearm, centred at (cx, cy) metres on the
// image plane at depth z.
void DrawHand(Shapes* s, double cx, double cy, double z) {
  s->Draw(z, [&](const Eigen::Vector2d& p) { return OpenHand(p - Eigen::Vector2d(cx, cy), true); });
}

// Pixels of `mask` (1 = in) whose 3D centroid, x metres.
double MaskCentroidX(const HandSegmentation& seg) { return seg.centroid_m.x(); }

TEST(HandFinder, FindsTwoHandsSideBySide) {
  Shapes s;
  DrawHand(&s, -0.12, -0.02, 0.45);
  DrawHand(&s, 0.12, -0.02, 0.47);
  HandFinder finder;
  HandFinding f;
  ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
  EXPECT_EQ(f.clusters.size(), 2u);
  ASSERT_EQ(f.hands.size(), 2u);
  const double x0 = MaskCentroidX(f.hands[0].segmentation), x1 = MaskCentroidX(f.hands[1].segmentation);
  EXPECT_NEAR(std::min(x0, x1), -0.12, 0.03);
  EXPECT_NEAR(std::max(x0, x1), 0.12, 0.03);
  for (const FoundHand& h : f.hands) {
    EXPECT_TRUE(h.segmentation.found);
    EXPECT_TRUE(h.segmentation.forearm_cut);
    EXPECT_FALSE(h.split);
  }
  // The two masks do not share a pixel.
  for (size_t p = 0; p < s.depth.data.size(); ++p)
    ASSERT_FALSE(f.hands[0].segmentation.mask.data[p] && f.hands[1].segmentation.mask.data[p]);
}

TEST(HandFinder, ARegionSegmentedInItsCropAsInTheWholeFrame) {
  // A hand in the middle and one towards the image's right, their forearms reaching the
  // bottom border (the crop ends there): the hand found is what the segmenter finds in the
  // whole frame with only that cluster's pixels.
  for (double cx : {0.0, 0.15}) {
    Shapes s;
    DrawHand(&s, cx, 0.0, 0.45);
    HandFinder finder;
    HandFinding f;
    ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
    ASSERT_EQ(f.hands.size(), 1u) << cx;
    DepthImage region(s.depth.width, s.depth.height, 0.0f);
    for (size_t p = 0; p < region.data.size(); ++p)
      if (f.cluster_labels.data[p] == f.hands[0].cluster) region.data[p] = s.depth.data[p];
    HandSegmenter segmenter;
    HandSegmentation whole;
    ASSERT_TRUE(segmenter.Segment(region, s.c, HandFinderOptions().segmentation, nullptr, &whole).ok());
    const HandSegmentation& crop = f.hands[0].segmentation;
    ASSERT_TRUE(whole.found);
    EXPECT_EQ(crop.mask.data, whole.mask.data) << cx;
    EXPECT_EQ(crop.region_mask.data, whole.region_mask.data) << cx;
    // Pixel count, box and forearm cut.
    auto summary = [](const HandSegmentation& h) {
      return std::array<int, 6>{h.pixel_count, h.x_begin, h.y_begin, h.x_end, h.y_end, h.forearm_cut};
    };
    EXPECT_EQ(summary(crop), summary(whole)) << cx;
    EXPECT_NEAR(crop.hand_score, whole.hand_score, 1e-9);
    EXPECT_NEAR((crop.centroid_m - whole.centroid_m).norm(), 0.0, 1e-9);
  }
}

TEST(HandFinder, TheHandNotTheNearerBox) {
  Shapes s;
  DrawHand(&s, 0.0, -0.02, 0.5);
  // A box nearer than the hand, at the image's right border.
  s.Draw(0.3, [](const Eigen::Vector2d& p) { return p.x() > 0.13 && std::abs(p.y()) < 0.05; });
  HandFinder finder;
  HandFinding f;
  ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
  EXPECT_EQ(f.clusters.size(), 2u);
  ASSERT_EQ(f.hands.size(), 1u);
  EXPECT_NEAR(f.hands[0].segmentation.centroid_m.z(), 0.5, 0.01);
  EXPECT_NEAR(f.hands[0].segmentation.centroid_m.x(), 0.0, 0.03);
}

TEST(HandFinder, NoHandAmongBoxes) {
  Shapes s;
  s.Draw(0.3, [](const Eigen::Vector2d& p) { return p.x() > 0.13 && std::abs(p.y()) < 0.05; });
  s.Draw(0.6, [](const Eigen::Vector2d& p) { return std::abs(p.x() + 0.05) < 0.06 && std::abs(p.y()) < 0.06; });
  HandFinder finder;
  HandFinding f;
  ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
  EXPECT_EQ(f.clusters.size(), 2u);
  EXPECT_TRUE(f.hands.empty());
  // An empty frame: no cluster, no hand, no error.
  Shapes empty;
  ASSERT_TRUE(finder.Find(empty.depth, empty.c, HandFinderOptions(), {}, &f).ok());
  EXPECT_TRUE(f.clusters.empty());
  EXPECT_TRUE(f.hands.empty());
}

TEST(HandFinder, SpeckleIsNoise) {
  Shapes s;
  DrawHand(&s, 0.0, -0.02, 0.5);
  // Isolated flying pixels between the camera and the hand.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> x(0, s.c.width - 1), y(0, s.c.height - 1);
  std::uniform_real_distribution<float> z(0.2f, 0.4f);
  for (int i = 0; i < 300; ++i) s.depth.at(x(rng), y(rng)) = z(rng);
  HandFinder finder;
  HandFinding f;
  ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
  ASSERT_EQ(f.clusters.size(), 1u);
  ASSERT_EQ(f.hands.size(), 1u);
  EXPECT_NEAR(f.hands[0].segmentation.centroid_m.z(), 0.5, 0.01);
}

TEST(HandFinder, TwoHandsJoinedThroughTheArmsAndBody) {
  Shapes s;
  // A torso at 0.75 m and two arms rising from it to the hands at 0.45 m: one blob.
  const double zh = 0.45, zt = 0.75;
  for (int yy = 0; yy < s.c.height; ++yy)
    for (int xx = 0; xx < s.c.width; ++xx) {
      const Eigen::Vector2d p = s.Metres(xx, yy, zt);
      if (p.y() > 0.09 && std::abs(p.x()) < 0.2) s.depth.at(xx, yy) = static_cast<float>(zt);
    }
  for (double side : {-1.0, 1.0}) {
    // The forearm from the wrist (side * 0.12, 0.06) down to y = 0.2 on the image plane at
    // the hand's depth, its depth rising linearly to the torso's.
    for (int yy = 0; yy < s.c.height; ++yy)
      for (int xx = 0; xx < s.c.width; ++xx) {
        const Eigen::Vector2d p = s.Metres(xx, yy, zh);
        if (std::abs(p.x() - side * 0.12) < 0.0275 && p.y() > 0.0 && p.y() < 0.2) {
          const double t = std::clamp((p.y() - 0.03) / 0.17, 0.0, 1.0);
          s.depth.at(xx, yy) = static_cast<float>(zh + t * (zt - zh));
        }
      }
    s.Draw(zh, [&](const Eigen::Vector2d& p) { return OpenHand(p - Eigen::Vector2d(side * 0.12, -0.02), false); });
  }
  HandFinder finder;
  HandFinding f;
  ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
  EXPECT_EQ(f.clusters.size(), 1u);
  ASSERT_EQ(f.hands.size(), 2u);
  const double x0 = f.hands[0].segmentation.centroid_m.x(), x1 = f.hands[1].segmentation.centroid_m.x();
  EXPECT_NEAR(std::min(x0, x1), -0.12, 0.03);
  EXPECT_NEAR(std::max(x0, x1), 0.12, 0.03);
}

TEST(HandFinder, SeparatesTouchingHands) {
  Shapes s;
  // Two hands whose thumbs and palms touch at the same depth: one cluster.
  DrawHand(&s, -0.07, -0.02, 0.5);
  s.Draw(0.5, [](const Eigen::Vector2d& p) { return OpenHand(Eigen::Vector2d(-(p.x() - 0.07), p.y() + 0.02), true); });
  HandFinder finder;
  HandFinding f;
  ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
  EXPECT_EQ(f.clusters.size(), 1u);
  ASSERT_EQ(f.hands.size(), 2u);
  EXPECT_TRUE(f.hands[0].split);
  const double x0 = f.hands[0].segmentation.centroid_m.x(), x1 = f.hands[1].segmentation.centroid_m.x();
  EXPECT_LT(std::min(x0, x1), -0.03);
  EXPECT_GT(std::max(x0, x1), 0.03);
}

TEST(HandFinder, OneLargeHandIsNotSplit) {
  // A near hand with a long forearm: the area of two hands, but one hand.
  for (double z : {0.3, 0.35, 0.45}) {
    Shapes s;
    DrawHand(&s, 0.0, -0.03, z);
    HandFinder finder;
    HandFinding f;
    ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
    ASSERT_EQ(f.hands.size(), 1u) << "z " << z;
    EXPECT_FALSE(f.hands[0].split) << "z " << z;
  }
}

TEST(HandFinder, BadInputIsAnError) {
  Shapes s;
  HandFinder finder;
  HandFinding f;
  DepthImage small(10, 10, 0.5f);
  EXPECT_FALSE(finder.Find(small, s.c, HandFinderOptions(), {}, &f).ok());
  HandFinderOptions o;
  o.fine_radius_m = std::nan("");
  const Status st = finder.Find(s.depth, s.c, o, {}, &f);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("fine_radius_m"), std::string::npos) << st.message();
  // NaN depth is not a point.
  s.depth.data.assign(s.depth.data.size(), std::nanf(""));
  ASSERT_TRUE(finder.Find(s.depth, s.c, HandFinderOptions(), {}, &f).ok());
  EXPECT_TRUE(f.hands.empty());
}

}  // namespace
}  // namespace gausshand

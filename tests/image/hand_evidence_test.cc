#include "gausshand/image/hand_evidence.h"

#include <gtest/gtest.h>

#include <cmath>

#include "gausshand/image/plane_removal.h"
#include "gausshand/image/segmentation.h"
#include "support/hand_shapes.h"
#include "support/options_test_util.h"

namespace gausshand {
namespace {

TEST(HandEvidence, OpenHandHasItsPalmRadiusAndFingers) {
  Shapes s;
  s.Draw(0.45, [](const Eigen::Vector2d& p) { return OpenHand(p, false); });
  HandEvidenceMeter meter;
  HandEvidenceOptions o;
  for (int step : {1, 2}) {
    std::vector<int> pixels;
    for (int p : s.Pixels())
      if (step == 1 || ((p % s.c.width) % 2 == 0 && (p / s.c.width) % 2 == 0)) pixels.push_back(p);
    HandEvidence e;
    meter.Measure(s.depth, s.c, pixels, step, 0, nullptr, o, &e);
    EXPECT_NEAR(e.palm_radius_m, 0.04, 0.006) << "step " << step;
    EXPECT_EQ(e.fingers, 5) << "step " << step << ": " << e.Describe();
    // Area: the drawn pixels times their footprint (same depth everywhere).
    const double footprint = 0.45 * 0.45 / (s.c.fx * s.c.fy);
    EXPECT_NEAR(e.area_m2, s.Pixels().size() * footprint, 0.05 * e.area_m2) << "step " << step;
    EXPECT_NEAR(e.centroid_m.z(), 0.45, 1e-6);
    EXPECT_EQ(e.border_contact, 0.0);
    EXPECT_TRUE(e.within_limits);
    EXPECT_DOUBLE_EQ(e.score, o.finger_weight * o.max_counted_fingers);  // no forearm, no hint
  }
  // Where the hand is expected: continuity 1 at the centroid, small 15 cm away.
  HandEvidence e;
  const std::vector<int> pixels = s.Pixels();
  meter.Measure(s.depth, s.c, pixels, 1, 0, nullptr, o, &e);
  const Eigen::Vector3d at = e.centroid_m, away = e.centroid_m + Eigen::Vector3d(0.15, 0, 0);
  HandEvidence near_expected, far_expected;
  meter.Measure(s.depth, s.c, pixels, 1, 0, &at, o, &near_expected);
  meter.Measure(s.depth, s.c, pixels, 1, 0, &away, o, &far_expected);
  EXPECT_NEAR(near_expected.continuity, 1.0, 1e-9);
  EXPECT_LT(far_expected.continuity, 0.02);
  EXPECT_NEAR(near_expected.score - e.score, o.continuity_weight, 1e-9);
  // A forearm the wrist cut removed: 40 % of the candidate.
  HandEvidence with_arm;
  meter.Measure(s.depth, s.c, pixels, 1, static_cast<int>(0.4 / 0.6 * pixels.size()), nullptr, o,
                &with_arm);
  EXPECT_NEAR(with_arm.forearm_fraction, 0.4, 1e-3);
  EXPECT_DOUBLE_EQ(with_arm.score, e.score + o.forearm_weight);
}

TEST(HandEvidence, BoxCupAndHeadHaveNoFingers) {
  HandEvidenceMeter meter;
  HandEvidenceOptions o;
  // A 10 cm box face at 0.32 m in the bottom-right corner, partly outside the image.
  Shapes box;
  const Eigen::Vector2d corner = box.Metres(box.c.width - 1, box.c.height - 1, 0.32);
  box.Draw(0.32, [&](const Eigen::Vector2d& p) {
    return (p - corner + Eigen::Vector2d(0.03, 0.03)).cwiseAbs().maxCoeff() < 0.05;
  });
  HandEvidence e;
  meter.Measure(box.depth, box.c, box.Pixels(), 1, 0, nullptr, o, &e);
  EXPECT_EQ(e.fingers, 0) << e.Describe();
  EXPECT_GT(e.border_contact, 0.5);
  EXPECT_LT(e.score, 0.0);
  // A cup seen from the side: an 8 x 11 cm rectangle.
  Shapes cup;
  cup.Draw(0.35, [](const Eigen::Vector2d& p) {
    return std::abs(p.x()) < 0.04 && std::abs(p.y()) < 0.055;
  });
  meter.Measure(cup.depth, cup.c, cup.Pixels(), 1, 0, nullptr, o, &e);
  EXPECT_EQ(e.fingers, 0) << e.Describe();
  EXPECT_TRUE(e.within_limits);
  EXPECT_NEAR(e.palm_radius_m, 0.04, 0.005);
  EXPECT_EQ(e.score, 0.0);
  // A head: a disc of radius 9.5 cm is too big a palm.
  Shapes head;
  head.Draw(0.75, [](const Eigen::Vector2d& p) { return p.norm() < 0.095; });
  meter.Measure(head.depth, head.c, head.Pixels(), 1, 0, nullptr, o, &e);
  EXPECT_FALSE(e.within_limits);
  EXPECT_TRUE(std::isinf(e.score) && e.score < 0);
  EXPECT_NEAR(e.palm_radius_m, 0.095, 0.008);
}

TEST(HandEvidence, OptionsAreValidated) {
  const HandEvidenceOptions valid;
  ExpectInvalidField(valid, [](HandEvidenceOptions& o) { o.max_palm_radius_m = 0.01; }, "palm_radius");
  ExpectInvalidField(valid, [](HandEvidenceOptions& o) { o.finger_rings = 1; }, "finger_rings");
  ExpectInvalidField(SegmentationOptions(), [](SegmentationOptions& o) { o.evidence.continuity_sigma_m = 0; },
                     "continuity_sigma_m");
}

// Issue 20's known answers: the nearest object is a box at the image border, the hand (with
// its forearm) is farther: the hand is found, not the box; the box alone is no hand.
TEST(HandFinding, TheHandBehindANearerBoxIsFoundAndTheBoxAloneIsNoHand) {
  Shapes scene;
  scene.Draw(0.45, [](const Eigen::Vector2d& p) {
    return OpenHand(p - Eigen::Vector2d(-0.03, -0.02), true);
  });
  Shapes box_only;
  for (Shapes* s : {&scene, &box_only}) {
    const Eigen::Vector2d corner = s->Metres(s->c.width - 1, s->c.height - 1, 0.3);
    s->Draw(0.3, [&](const Eigen::Vector2d& p) {
      return (p - corner + Eigen::Vector2d(0.02, 0.02)).cwiseAbs().maxCoeff() < 0.05;
    });
  }
  HandSegmenter segmenter;
  HandSegmentation seg;
  ASSERT_TRUE(segmenter.Segment(scene.depth, scene.c, SegmentationOptions(), nullptr, &seg).ok());
  ASSERT_TRUE(seg.found) << seg.message;
  EXPECT_NEAR(seg.near_depth_m, 0.45, 1e-6);  // the hand's depth, not the box's 0.3 m
  ASSERT_EQ(seg.candidates.size(), 2u);
  int hand_pixels = 0, box_pixels = 0;
  for (size_t i = 0; i < seg.mask.data.size(); ++i) {
    if (!seg.mask.data[i]) continue;
    ++(scene.depth.data[i] > 0.4f ? hand_pixels : box_pixels);
  }
  EXPECT_EQ(box_pixels, 0);
  EXPECT_GT(hand_pixels, 1500);
  EXPECT_TRUE(seg.forearm_cut);
  // The palm centre is in the mask; the box's candidate is not chosen and scores lower.
  const Eigen::Vector2d palm_px(scene.c.cx + (-0.03) * scene.c.fx / 0.45,
                                scene.c.cy + (-0.02) * scene.c.fy / 0.45);
  EXPECT_EQ(seg.mask.at(static_cast<int>(palm_px.x()), static_cast<int>(palm_px.y())), 1);
  const HandCandidate& box = seg.candidates[0].chosen ? seg.candidates[1] : seg.candidates[0];
  EXPECT_NEAR(box.near_depth_m, 0.3, 1e-6);
  EXPECT_LT(box.evidence.score, SegmentationOptions().min_hand_score);
  EXPECT_GT(seg.hand_score, box.evidence.score);
  // The hand's region mask keeps the forearm the wrist cut removed from the hand mask.
  const int arm_y = static_cast<int>(scene.c.cy + 0.2 * scene.c.fy / 0.45);
  EXPECT_EQ(seg.region_mask.at(static_cast<int>(palm_px.x()), arm_y), 1);
  EXPECT_EQ(seg.mask.at(static_cast<int>(palm_px.x()), arm_y), 0);

  ASSERT_TRUE(
      segmenter.Segment(box_only.depth, box_only.c, SegmentationOptions(), nullptr, &seg).ok());
  EXPECT_FALSE(seg.found);
  EXPECT_NE(seg.message.find("no candidate looks like a hand"), std::string::npos) << seg.message;
  ASSERT_EQ(seg.candidates.size(), 1u);
  EXPECT_FALSE(seg.candidates[0].chosen);
  // The nearest blob (hand finding off) is the box.
  SegmentationOptions nearest;
  nearest.score_candidates = false;
  ASSERT_TRUE(segmenter.Segment(scene.depth, scene.c, nearest, nullptr, &seg).ok());
  ASSERT_TRUE(seg.found);
  EXPECT_NEAR(seg.near_depth_m, 0.3, 1e-6);
}

// A table (the plane y = 0.12 m below the optical axis) in `depth`, wherever it is nearer
// than what is drawn there already.
void DrawTable(Shapes* s) {
  for (int y = 0; y < s->c.height; ++y)
    for (int x = 0; x < s->c.width; ++x) {
      const Eigen::Vector3d ray = s->c.Unproject(x, y, 1.0);
      if (!(ray.y() > 1e-3)) continue;
      const float t = static_cast<float>(0.12 / ray.y());
      float& z = s->depth.at(x, y);
      if (t <= 1.5f && (z == 0.0f || t < z)) z = t;
    }
}

// What plane removal leaves of a torso standing behind a table (its front face at 0.8 m,
// 36 cm wide, 10 cm of it above the table) is long and cut like a forearm: without the
// removed plane's pixels it scores as a hand (the forearm alone), with them it is no hand.
TEST(HandFinding, ATorsoCutByARemovedTableIsNoHand) {
  Shapes s;
  s.Draw(0.8, [](const Eigen::Vector2d& p) { return std::abs(p.x()) < 0.18 && p.y() > 0.02; });
  DrawTable(&s);
  DepthImage removed;
  const std::vector<RemovedPlane> planes = RemoveLargePlanes(s.c, PlaneRemovalOptions(), &s.depth, &removed);
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_GT(std::abs(planes[0].normal.y()), 0.999);
  HandSegmenter segmenter;
  HandSegmentation seg;
  ASSERT_TRUE(segmenter.Segment(s.depth, s.c, SegmentationOptions(), nullptr, &seg, nullptr, &removed).ok());
  EXPECT_FALSE(seg.found) << seg.message;
  ASSERT_EQ(seg.candidates.size(), 1u);
  const HandEvidence& torso = seg.candidates[0].evidence;
  EXPECT_NEAR(seg.candidates[0].near_depth_m, 0.8, 0.01);
  EXPECT_EQ(torso.fingers, 0) << torso.Describe();
  EXPECT_GT(torso.plane_contact, SegmentationOptions().evidence.max_plane_contact) << torso.Describe();
  // A removal image of another size is an error.
  const DepthImage wrong(s.c.width / 2, s.c.height / 2, 0.0f);
  const Status bad = segmenter.Segment(s.depth, s.c, SegmentationOptions(), nullptr, &seg, nullptr, &wrong);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("removed-plane image"), std::string::npos) << bad.message();
  // The same piece without the removal mask: a forearm cut, taken for a hand.
  ASSERT_TRUE(segmenter.Segment(s.depth, s.c, SegmentationOptions(), nullptr, &seg).ok());
  EXPECT_TRUE(seg.found) << seg.message;
  EXPECT_EQ(seg.candidates[0].evidence.plane_contact, 0.0);
}

// A hand standing on a table, its forearm going into it: plane removal takes the table,
// the hand (fingers, palm) is found and none of its pixels is removed.
TEST(HandFinding, AHandOnARemovedTableIsFound) {
  Shapes s;
  // The hand faces the camera at 0.45 m; its forearm goes down and away (its depth grows by
  // half of its drop) into the table.
  for (int y = 0; y < s.c.height; ++y)
    for (int x = 0; x < s.c.width; ++x) {
      const Eigen::Vector2d p = s.Metres(x, y, 0.45) - Eigen::Vector2d(0.0, -0.04);
      if (OpenHand(p, false)) s.depth.at(x, y) = 0.45f;
      else if (OpenHand(p, true)) s.depth.at(x, y) = static_cast<float>(0.45 + 0.5 * p.y());
    }
  const DepthImage hand_only = s.depth;
  DrawTable(&s);
  DepthImage removed;
  ASSERT_EQ(RemoveLargePlanes(s.c, PlaneRemovalOptions(), &s.depth, &removed).size(), 1u);
  int hand_pixels = 0, hand_kept = 0;
  for (size_t i = 0; i < s.depth.data.size(); ++i) {
    if (hand_only.data[i] == 0.0f) continue;
    // Hidden by the table, or within 15 mm of its plane (12 mm count as on it).
    const Eigen::Vector3d x = s.c.Unproject(static_cast<int>(i) % s.c.width, static_cast<int>(i) / s.c.width, hand_only.data[i]);
    if (x.y() > 0.12 - 0.015) continue;
    ++hand_pixels;
    hand_kept += s.depth.data[i] == hand_only.data[i];
  }
  EXPECT_EQ(hand_kept, hand_pixels);
  HandSegmenter segmenter;
  HandSegmentation seg;
  ASSERT_TRUE(segmenter.Segment(s.depth, s.c, SegmentationOptions(), nullptr, &seg, nullptr, &removed).ok());
  ASSERT_TRUE(seg.found) << seg.message;
  EXPECT_NEAR(seg.near_depth_m, 0.45, 1e-6);
  for (const HandCandidate& c : seg.candidates)
    if (c.chosen) {
      EXPECT_GE(c.evidence.fingers, 2) << c.evidence.Describe();
    }
}

}  // namespace
}  // namespace gausshand

#include "gausshand/image/plane_removal.h"
#include "support/options_test_util.h"

#include <gtest/gtest.h>

#include <cmath>

namespace gausshand {
namespace {

// A depth image of a table (the plane y = 0.12 m below the camera's axis, seen from above
// at a slant) with a box-shaped "hand" 8 x 15 cm standing above it, and a wall 0.9 m away.
struct Scene {
  Camera camera;
  DepthImage depth;
  int hand_pixels = 0;
};

Scene MakeScene(bool wall) {
  Scene s;
  s.depth = DepthImage(s.camera.width, s.camera.height, 0.0f);
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x) {
      const Eigen::Vector3d ray = s.camera.Unproject(x, y, 1.0);
      float z = 0.0f;
      // Table: points with camera y = 0.12 (below the optical axis), up to 1 m away.
      if (ray.y() > 1e-3) {
        const double t = 0.12 / ray.y();
        if (t <= 1.0) z = static_cast<float>(t);
      }
      if (wall && (z == 0.0f || z > 0.9f)) z = 0.9f;
      // The hand: a slab facing the camera at 0.45 m, 8 cm wide and 15 cm tall, above the
      // table.
      const Eigen::Vector3d p = s.camera.Unproject(x, y, 0.45);
      if (std::abs(p.x()) < 0.04 && p.y() > -0.05 && p.y() < 0.10 && (z == 0.0f || z > 0.45f)) {
        z = 0.45f;
        ++s.hand_pixels;
      }
      s.depth.at(x, y) = z;
    }
  return s;
}

int ValidPixelsNear(const DepthImage& d, float z) {
  int n = 0;
  for (float v : d.data) n += std::abs(v - z) < 1e-4f;
  return n;
}

TEST(PlaneRemoval, RemovesTheTableAndKeepsTheHand) {
  Scene s = MakeScene(false);
  const std::vector<RemovedPlane> planes = RemoveLargePlanes(s.camera, PlaneRemovalOptions(), &s.depth);
  ASSERT_EQ(planes.size(), 1u);
  // The table's plane y = 0.12: normal (0, +-1, 0), offset -+0.12.
  EXPECT_GT(std::abs(planes[0].normal.y()), 0.999);
  EXPECT_NEAR(std::abs(planes[0].offset_m), 0.12, 0.002);
  EXPECT_GT(planes[0].area_m2, 0.3);
  // Every hand pixel stays (none is within 12 mm of the table), nothing else does.
  EXPECT_EQ(ValidPixelsNear(s.depth, 0.45f), s.hand_pixels);
  int valid = 0;
  for (float v : s.depth.data) valid += v > 0.0f;
  EXPECT_EQ(valid, s.hand_pixels);
}

TEST(PlaneRemoval, RemovesAWallTooAndLeavesAHandSizedPlane) {
  Scene s = MakeScene(true);
  const std::vector<RemovedPlane> planes = RemoveLargePlanes(s.camera, PlaneRemovalOptions(), &s.depth);
  ASSERT_EQ(planes.size(), 2u);
  EXPECT_GE(planes[0].area_m2, planes[1].area_m2 * 0.5);
  EXPECT_EQ(ValidPixelsNear(s.depth, 0.45f), s.hand_pixels);
  // The hand slab alone (about 0.012 m^2, flat) is not a "large plane".
  DepthImage only_hand(s.camera.width, s.camera.height, 0.0f);
  for (size_t i = 0; i < s.depth.data.size(); ++i)
    if (std::abs(s.depth.data[i] - 0.45f) < 1e-4f) only_hand.data[i] = 0.45f;
  const DepthImage before = only_hand;
  EXPECT_TRUE(RemoveLargePlanes(s.camera, PlaneRemovalOptions(), &only_hand).empty());
  EXPECT_EQ(only_hand.data, before.data);
}

TEST(PlaneRemoval, IsDeterministicAndHandlesEmptyImages) {
  Scene a = MakeScene(true), b = MakeScene(true);
  const auto pa = RemoveLargePlanes(a.camera, PlaneRemovalOptions(), &a.depth);
  const auto pb = RemoveLargePlanes(b.camera, PlaneRemovalOptions(), &b.depth);
  ASSERT_EQ(pa.size(), pb.size());
  EXPECT_EQ(a.depth.data, b.depth.data);
  Camera camera;
  DepthImage empty(camera.width, camera.height, 0.0f);
  EXPECT_TRUE(RemoveLargePlanes(camera, PlaneRemovalOptions(), &empty).empty());
  PlaneRemovalOptions off;
  off.max_planes = 0;
  Scene c = MakeScene(true);
  const DepthImage before = c.depth;
  EXPECT_TRUE(RemoveLargePlanes(c.camera, off, &c.depth).empty());
  EXPECT_EQ(c.depth.data, before.data);
}

// A plane is removed only where it is big in metres: a ball whose sphere the wall's plane
// passes through (in front of the wall, apart from it in the image) keeps every pixel; a
// flat slab of hand size alone on that plane too.
TEST(PlaneRemoval, KeepsWhatThePlaneOnlyPassesThrough) {
  Camera camera;
  DepthImage depth(camera.width, camera.height, 0.0f);
  DepthImage ball(camera.width, camera.height, 0.0f);
  // The wall's plane z = 0.70 passes 7 cm in front of the ball's centre.
  const Eigen::Vector3d centre(0.0, -0.12, 0.77);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d ray = camera.Unproject(x, y, 1.0).normalized();
      // The ball (radius 9 cm): nearest intersection of the ray with the sphere.
      const double b = ray.dot(centre), c = centre.squaredNorm() - 0.09 * 0.09;
      if (b * b - c > 0) {
        ball.at(x, y) = static_cast<float>((b - std::sqrt(b * b - c)) * ray.z());
        depth.at(x, y) = ball.at(x, y);
      } else if (ray.y() > 0.05) {
        depth.at(x, y) = 0.70f;  // the wall's lower part, below the ball and apart from it
      }
    }
  DepthImage removed;
  const std::vector<RemovedPlane> planes = RemoveLargePlanes(camera, PlaneRemovalOptions(), &depth, &removed);
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_NEAR(std::abs(planes[0].offset_m), 0.70, 0.003);
  int ball_pixels = 0, kept = 0, wall_left = 0;
  for (size_t i = 0; i < depth.data.size(); ++i) {
    if (ball.data[i] > 0.0f) {
      ++ball_pixels;
      kept += depth.data[i] == ball.data[i];
      EXPECT_EQ(removed.data[i], 0.0f);
    } else {
      wall_left += depth.data[i] > 0.0f;
    }
  }
  EXPECT_GT(ball_pixels, 1000);
  EXPECT_EQ(kept, ball_pixels);
  EXPECT_EQ(wall_left, 0);
  // Without the region rule the plane cuts a band out of the ball.
  PlaneRemovalOptions any_region;
  any_region.min_region_m2 = 0.0;
  DepthImage again = ball;
  for (size_t i = 0; i < again.data.size(); ++i)
    if (removed.data[i] > 0.0f) again.data[i] = removed.data[i];
  RemoveLargePlanes(camera, any_region, &again);
  int kept_any = 0;
  for (size_t i = 0; i < again.data.size(); ++i) kept_any += ball.data[i] > 0.0f && again.data[i] == ball.data[i];
  EXPECT_LT(kept_any, ball_pixels - 100);
}

// A far table seen as scattered pixels among sensor holes (2 pixels in 5 missing, in a
// fixed pattern) is removed whole: the holes do not stop the opening.
TEST(PlaneRemoval, RemovesATableSeenThroughSensorHoles) {
  Scene s = MakeScene(false);
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x)
      if ((7 * x + 13 * y) % 5 < 2 && std::abs(s.depth.at(x, y) - 0.45f) > 1e-4f) s.depth.at(x, y) = 0.0f;
  DepthImage removed;
  ASSERT_EQ(RemoveLargePlanes(s.camera, PlaneRemovalOptions(), &s.depth, &removed).size(), 1u);
  int valid = 0, removed_pixels = 0;
  for (size_t i = 0; i < s.depth.data.size(); ++i) {
    valid += s.depth.data[i] > 0.0f;
    removed_pixels += removed.data[i] > 0.0f;
  }
  EXPECT_EQ(valid, s.hand_pixels);
  EXPECT_GT(removed_pixels, 10000);
}

TEST(PlaneRemoval, OptionsAreValidated) {
  const PlaneRemovalOptions valid;
  ExpectInvalidField(valid, [](PlaneRemovalOptions& o) { o.inlier_m = 0.0; }, "inlier_m");
  ExpectInvalidField(valid, [](PlaneRemovalOptions& o) { o.sample_stride = 0; }, "sample_stride");
  ExpectInvalidField(valid, [](PlaneRemovalOptions& o) { o.max_depth_m = 0.05; }, "max_depth_m");
  ExpectInvalidField(valid, [](PlaneRemovalOptions& o) { o.min_region_m2 = -1.0; }, "min_region_m2");
}

}  // namespace
}  // namespace gausshand

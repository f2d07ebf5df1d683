#include "gausshand/image/resample.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include "support/test_camera.h"
#include "support/options_test_util.h"

namespace gausshand {
namespace {

Camera Vga() { return PinholeCamera(640, 480, 475.0, 476.0, 313.5, 245.2); }

TEST(Resample, FactorBringsWidthUnderTheLimit) {
  EXPECT_EQ(DownsampleFactor(320, 320), 1);
  EXPECT_EQ(DownsampleFactor(200, 320), 1);
  EXPECT_EQ(DownsampleFactor(640, 320), 2);
  EXPECT_EQ(DownsampleFactor(641, 320), 3);
  EXPECT_EQ(DownsampleFactor(1280, 320), 4);
  EXPECT_EQ(DownsampleFactor(640, 0), 1);  // no limit
}

// A tilted plane: every output pixel unprojects onto the plane, at the centre of its block.
TEST(Resample, PlaneKeepsItsGeometry) {
  const Camera cam = Vga();
  DepthImage depth(cam.width, cam.height, 0.0f);
  // z = 0.5 + 0.0004 * u: smooth, so block means are exact up to float rounding.
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) depth.at(u, v) = static_cast<float>(0.5 + 0.0004 * u);
  DepthImage small;
  Camera small_cam;
  ASSERT_TRUE(DownsampleDepth(depth, cam, 2, DownsampleOptions(), &small, &small_cam).ok());
  EXPECT_EQ(small.width, 320);
  EXPECT_EQ(small.height, 240);
  EXPECT_EQ(small_cam.width, 320);
  EXPECT_DOUBLE_EQ(small_cam.fx, cam.fx / 2);
  for (int y = 0; y < small.height; y += 17) {
    for (int x = 0; x < small.width; x += 13) {
      const double z = small.at(x, y);
      EXPECT_NEAR(z, 0.5 + 0.0004 * (2 * x + 0.5), 1e-6);
      // The block centre in the input: pixel (2x + 0.5, 2y + 0.5).
      const Eigen::Vector3d p_small = small_cam.Unproject(x, y, z);
      const Eigen::Vector3d p_big = cam.Unproject(2 * x + 0.5, 2 * y + 0.5, z);
      EXPECT_NEAR((p_small - p_big).norm(), 0.0, 1e-9);
    }
  }
}

TEST(Resample, EdgesTakeTheNearDepthAndSparseBlocksAreInvalid) {
  Camera cam;
  cam.width = 6;
  cam.height = 2;
  DepthImage d(6, 2, 0.0f);
  // Block 0: finger edge, two pixels at 0.40 m and two of background at 1.0 m.
  d.at(0, 0) = 0.40f; d.at(1, 0) = 1.0f; d.at(0, 1) = 0.41f; d.at(1, 1) = 1.0f;
  // Block 1: one valid pixel of four (not more than half): invalid.
  d.at(2, 0) = 0.5f;
  // Block 2: three valid, one NaN (treated as invalid).
  d.at(4, 0) = 0.50f; d.at(5, 0) = 0.51f; d.at(4, 1) = 0.52f;
  d.at(5, 1) = std::numeric_limits<float>::quiet_NaN();
  DepthImage out;
  Camera out_cam;
  ASSERT_TRUE(DownsampleDepth(d, cam, 2, DownsampleOptions(), &out, &out_cam).ok());
  ASSERT_EQ(out.width, 3);
  ASSERT_EQ(out.height, 1);
  EXPECT_NEAR(out.at(0, 0), 0.405f, 1e-6);
  EXPECT_EQ(out.at(1, 0), 0.0f);
  EXPECT_NEAR(out.at(2, 0), 0.51f, 1e-6);
}

TEST(Resample, FactorOneCopies) {
  const Camera cam = Vga();
  DepthImage d(cam.width, cam.height, 0.7f);
  DepthImage out;
  Camera out_cam;
  ASSERT_TRUE(DownsampleDepth(d, cam, 1, DownsampleOptions(), &out, &out_cam).ok());
  EXPECT_EQ(out.data, d.data);
  EXPECT_EQ(out_cam.fx, cam.fx);
  EXPECT_EQ(out_cam.cx, cam.cx);
}

TEST(Resample, BadInputIsAnError) {
  const Camera cam = Vga();
  DepthImage out;
  Camera out_cam;
  DepthImage wrong(320, 240, 0.5f);
  Status s = DownsampleDepth(wrong, cam, 2, DownsampleOptions(), &out, &out_cam);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("does not match camera"), std::string::npos) << s.message();
  DepthImage d(cam.width, cam.height, 0.5f);
  EXPECT_FALSE(DownsampleDepth(d, cam, 0, DownsampleOptions(), &out, &out_cam).ok());
  EXPECT_FALSE(DownsampleDepth(d, cam, 17, DownsampleOptions(), &out, &out_cam).ok());
  Camera tiny;
  tiny.width = 3;
  tiny.height = 3;
  s = DownsampleDepth(DepthImage(3, 3, 0.5f), tiny, 4, DownsampleOptions(), &out, &out_cam);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("smaller than one"), std::string::npos) << s.message();
  DownsampleOptions bad;
  bad.edge_m = -1;
  EXPECT_FALSE(DownsampleDepth(d, cam, 2, bad, &out, &out_cam).ok());
}

// Each rule of DownsampleOptions::IsValid rejects its field by name; the defaults pass.
TEST(Resample, OptionsValidation) {
  const DownsampleOptions valid;
  ExpectInvalidField(valid, [](DownsampleOptions& o) { o.edge_m = 0.0; }, "edge_m");
  ExpectInvalidField(valid, [](DownsampleOptions& o) { o.min_valid_fraction = 1.0; }, "min_valid_fraction");
}

}  // namespace
}  // namespace gausshand

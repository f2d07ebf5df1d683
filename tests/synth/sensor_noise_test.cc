#include "gausshand/synth/sensor_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace gausshand {
namespace {

Camera DexterCamera() { return Camera(); }  // 320 x 240, Dexter 1 intrinsics

DepthImage Plane(const Camera& c, float z) { return DepthImage(c.width, c.height, z); }

// A near square (0.4 m) in front of a wall (0.8 m).
DepthImage BoxOnWall(const Camera& c) {
  DepthImage d = Plane(c, 0.8f);
  for (int y = 80; y < 160; ++y)
    for (int x = 120; x < 200; ++x) d.at(x, y) = 0.4f;
  return d;
}

SensorNoiseOptions NoiseOf(NoiseModel model) {
  SensorNoiseOptions o;
  o.model = model;
  return o;
}

// `depth` with the noise of `o` for (seed, frame) applied.
DepthImage Noisy(const SensorNoiseOptions& o, const Camera& c, uint64_t seed, int frame,
                 DepthImage depth) {
  ApplySensorNoise(o, c, seed, frame, &depth);
  return depth;
}

// The Kinect 1 model's focal length (pixels, at this camera's width) times its baseline (m).
double KinectFocalBaseline(const Camera& c) { return 580.0 * c.width / 640.0 * 0.075; }

void MeanStd(const DepthImage& d, double* mean, double* std, int* valid) {
  double s = 0, s2 = 0;
  int n = 0;
  for (float z : d.data)
    if (z > 0) {
      s += z;
      s2 += static_cast<double>(z) * z;
      ++n;
    }
  *valid = n;
  *mean = s / n;
  *std = std::sqrt(std::max(0.0, s2 / n - *mean * *mean));
}

TEST(SensorNoiseTest, NoneLeavesDepthUntouched) {
  const Camera c = DexterCamera();
  DepthImage d = BoxOnWall(c);
  const DepthImage clean = d;
  ApplySensorNoise(SensorNoiseOptions(), c, 1, 0, &d);
  EXPECT_EQ(d.data, clean.data);
}

TEST(SensorNoiseTest, TofSigmaAtHalfMetreIsAboutTwoMillimetres) {
  const Camera c = DexterCamera();
  const SensorNoiseOptions o = NoiseOf(NoiseModel::kTof);
  const DepthImage d = Noisy(o, c, 7, 3, Plane(c, 0.5f));
  double mean, std;
  int valid;
  MeanStd(d, &mean, &std, &valid);
  EXPECT_GT(valid, c.width * c.height * 0.99);
  EXPECT_NEAR(mean, 0.5, 2e-4);
  EXPECT_GT(std, 0.001);
  EXPECT_LT(std, 0.003);
  EXPECT_NEAR(std, 0.002, 2e-4);
  // Grows with z^2.
  const DepthImage far = Noisy(o, c, 7, 3, Plane(c, 1.0f));
  double mean_far, std_far;
  MeanStd(far, &mean_far, &std_far, &valid);
  EXPECT_NEAR(std_far / std, 4.0, 0.4);
}

TEST(SensorNoiseTest, TofMakesFlyingPixelsBetweenForegroundAndBackground) {
  const Camera c = DexterCamera();
  SensorNoiseOptions o = NoiseOf(NoiseModel::kTof);
  o.tof_sigma_at_half_metre_m = 0.0;
  const DepthImage d = Noisy(o, c, 3, 0, BoxOnWall(c));
  int flying = 0;
  for (float z : d.data) flying += (z > 0.41f && z < 0.79f) ? 1 : 0;
  // Edge pixels: 4 x 80 on each side of the box border, half of them fly.
  EXPECT_GT(flying, 150);
  EXPECT_LT(flying, 700);
}

TEST(SensorNoiseTest, Kinect1QuantisesDisparityAndGrowsWithDepth) {
  const Camera c = DexterCamera();
  const SensorNoiseOptions o = NoiseOf(NoiseModel::kKinect1);
  const double fb = KinectFocalBaseline(c);
  for (float z : {0.5f, 1.0f}) {
    const DepthImage d = Noisy(o, c, 11, 0, Plane(c, z));
    int valid = 0;
    for (float v : d.data) {
      if (v <= 0) continue;
      ++valid;
      const double disparity_steps = fb / v / 0.125;
      EXPECT_NEAR(disparity_steps, std::round(disparity_steps), 1e-2);
    }
    EXPECT_GT(valid, c.width * c.height * 0.99);
    double mean, std;
    MeanStd(d, &mean, &std, &valid);
    EXPECT_NEAR(mean, z, 0.004 * z * z + 0.001);
    // Quantisation step z^2 / (8 f b) plus sigma 1.4e-3 z^2: between the two and their sum.
    EXPECT_GT(std, 1.4e-3 * z * z * 0.8);
    EXPECT_LT(std, 1.4e-3 * z * z + z * z / (8 * fb));
  }
}

TEST(SensorNoiseTest, Kinect1ShadowsTheLeftOfNearObjects) {
  const Camera c = DexterCamera();
  SensorNoiseOptions o = NoiseOf(NoiseModel::kKinect1);
  o.kinect_edge_dropout = 0.0;
  const DepthImage d = Noisy(o, c, 5, 0, BoxOnWall(c));
  // Disparity difference between 0.4 m and 0.8 m: fb (1/0.4 - 1/0.8) ~ 25 px.
  const double fb = KinectFocalBaseline(c);
  const int band = static_cast<int>(fb * (1 / 0.4 - 1 / 0.8));
  int holes_left = 0, holes_right = 0;
  for (int y = 90; y < 150; ++y) {
    for (int x = 120 - band + 2; x < 118; ++x) holes_left += d.at(x, y) == 0 ? 1 : 0;
    for (int x = 202; x < 202 + band - 4; ++x) holes_right += d.at(x, y) == 0 ? 1 : 0;
  }
  EXPECT_GT(holes_left, 0.95 * 60 * (band - 4));
  EXPECT_EQ(holes_right, 0);
  EXPECT_GT(d.at(160, 120), 0.0f);  // the box itself is seen
}

TEST(SensorNoiseTest, SameSeedSameNoiseOtherSeedOther) {
  const Camera c = DexterCamera();
  for (NoiseModel m : {NoiseModel::kKinect1, NoiseModel::kTof}) {
    const SensorNoiseOptions o = NoiseOf(m);
    const DepthImage a = Noisy(o, c, 42, 5, BoxOnWall(c)), b = Noisy(o, c, 42, 5, BoxOnWall(c));
    const DepthImage e = Noisy(o, c, 43, 5, BoxOnWall(c)), f = Noisy(o, c, 42, 6, BoxOnWall(c));
    EXPECT_EQ(a.data, b.data);
    EXPECT_NE(a.data, e.data);
    EXPECT_NE(a.data, f.data);
  }
}

TEST(SensorNoiseTest, InvalidStaysInvalidAndNamesParse) {
  const Camera c = DexterCamera();
  for (NoiseModel m : {NoiseModel::kKinect1, NoiseModel::kTof}) {
    SensorNoiseOptions o;
    o.model = m;
    DepthImage d(c.width, c.height, 0.0f);
    ApplySensorNoise(o, c, 1, 0, &d);
    for (float z : d.data) EXPECT_EQ(z, 0.0f);
  }
  NoiseModel m;
  EXPECT_TRUE(ParseNoiseModel("kinect1", &m).ok());
  EXPECT_EQ(m, NoiseModel::kKinect1);
  const Status s = ParseNoiseModel("kinect2", &m);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("kinect2"), std::string::npos);
  SensorNoiseOptions bad;
  bad.tof_flying_probability = 2.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("tof_flying_probability"), std::string::npos);
}

}  // namespace
}  // namespace gausshand

// Reliability of Tracker::Track on frames a real camera delivers but a tracker rarely sees
// in its own tests: no hand, all zeros, everything at maximum range, a hand cut by the
// image border, too near, too far, two hands, random noise, and non-finite or negative
// depths. The contract (docs/reliability.md): an invalid frame gives an error status and
// tracked = false; any other frame gives status ok and either tracked = false with a
// message or a pose; in every case every number in the result is finite, the confidence
// is in [0, 1], and the tracker keeps working on the frames that follow.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "gausshand/model/hand_model.h"
#include "gausshand/tracker/tracker.h"
#include "support/test_paths.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

HandModel ShippedSog() {
  HandModel model;
  const Status s = LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &model);
  return s.ok() ? model : testing::MakeTestSogModel();
}

// Every number of a result is finite and in its range; tracked=false carries a message.
void ExpectSane(const TrackResult& r, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(r.dofs.allFinite()) << r.dofs.transpose();
  EXPECT_TRUE(std::isfinite(r.confidence));
  EXPECT_GE(r.confidence, 0.0);
  EXPECT_LE(r.confidence, 1.0);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_TRUE(r.joints.positions[j].allFinite()) << "joint " << j;
    EXPECT_TRUE(r.joints.orientations[j].coeffs().allFinite()) << "joint " << j;
    EXPECT_NEAR(r.joints.orientations[j].norm(), 1.0, 1e-6) << "joint " << j;
    EXPECT_TRUE(std::isfinite(r.joints.radii[j])) << "joint " << j;
  }
  for (const auto& tip : r.fingertips) EXPECT_TRUE(tip.allFinite());
  EXPECT_TRUE(std::isfinite(r.energy.total));
  EXPECT_TRUE(std::isfinite(r.timing_ms.total));
  if (!r.tracked) {
    EXPECT_FALSE(r.message.empty());
  }
  if (!r.status.ok()) {
    EXPECT_FALSE(r.tracked);
  }
}

class OddFrames : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = ShippedSog();
    ASSERT_TRUE(Tracker::Create(model_, testing::TrackingAlone(), &tracker_).ok());
    good_ = MakeFrame(HandDepth(Eigen::Vector3d(0.0, 0.06, 0.45)));
  }

  DepthImage HandDepth(const Eigen::Vector3d& wrist_m, bool forearm = true) const {
    const Dofs d = testing::FacingPose(model_.skeleton, wrist_m);
    return testing::RenderModelDepth(model_, d, Camera(), 1.3, forearm);
  }
  Frame MakeFrame(const DepthImage& depth) {
    Frame f;
    f.index = index_;
    f.time_s = index_ / 30.0;
    ++index_;
    f.depth = depth;
    return f;
  }
  // Tracks `frame` from a fresh state and from a tracking state, then checks that the
  // tracker still tracks a good frame afterwards.
  void CheckOdd(const DepthImage& depth, const std::string& what, bool expect_error = false) {
    tracker_->Reset();
    TrackResult r = tracker_->Track(MakeFrame(depth));
    ExpectSane(r, what + " (fresh)");
    EXPECT_EQ(r.status.ok(), !expect_error) << what << ": " << r.status.message();
    for (int i = 0; i < 3; ++i) ExpectSane(tracker_->Track(MakeFrame(good_.depth)), "good");
    r = tracker_->Track(MakeFrame(depth));
    ExpectSane(r, what + " (while tracking)");
    EXPECT_EQ(r.status.ok(), !expect_error) << what;
    // Recovery: within max_lost_frames + 2 good frames the hand is found and tracked again
    // (a wrong pose from the odd frame may cost a few frames before the state resets).
    const int budget = tracker_->options().max_lost_frames + 2;
    bool recovered = false;
    std::string last_message;
    for (int i = 0; i < budget && !recovered; ++i) {
      const TrackResult after = tracker_->Track(MakeFrame(good_.depth));
      ExpectSane(after, what + " then a good frame");
      EXPECT_TRUE(after.status.ok());
      recovered = after.hand_found && after.tracked;
      last_message = after.message;
    }
    EXPECT_TRUE(recovered) << what << ": not tracked again within " << budget
                           << " good frames: " << last_message;
  }

  HandModel model_;
  std::unique_ptr<Tracker> tracker_;
  Frame good_;
  int index_ = 0;
};

TEST_F(OddFrames, GoodFrameIsTracked) {
  const TrackResult r = tracker_->Track(good_);
  ExpectSane(r, "good");
  EXPECT_TRUE(r.hand_found);
}

// Finding 3: results of untracked frames (invalid frame, no hand) carried uninitialized
// joint positions and orientations (garbage, possibly NaN); now zero and identity.
TEST_F(OddFrames, UntrackedResultsHaveDefinedJoints) {
  for (const DepthImage& d : {DepthImage(320, 240, 0.0f), DepthImage(16, 16, 0.5f)}) {
    tracker_->Reset();
    const TrackResult r = tracker_->Track(MakeFrame(d));
    EXPECT_FALSE(r.tracked);
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_EQ(r.joints.positions[j], Eigen::Vector3d::Zero());
      EXPECT_EQ(r.joints.orientations[j].coeffs(), Eigen::Quaterniond::Identity().coeffs());
    }
  }
}

TEST_F(OddFrames, AllZeros) {
  CheckOdd(DepthImage(320, 240, 0.0f), "all zeros");
  tracker_->Reset();
  const TrackResult r = tracker_->Track(MakeFrame(DepthImage(320, 240, 0.0f)));
  EXPECT_FALSE(r.tracked);
  EXPECT_FALSE(r.hand_found);
}

TEST_F(OddFrames, AllAtMaximumRange) {
  CheckOdd(DepthImage(320, 240, 65.535f), "all at 65.535 m (16-bit mm maximum)");
  CheckOdd(DepthImage(320, 240, 10.0f), "all at 10 m");
  tracker_->Reset();
  EXPECT_FALSE(tracker_->Track(MakeFrame(DepthImage(320, 240, 65.535f))).tracked);
}

TEST_F(OddFrames, NoHandOnlyAWallAndATable) {
  DepthImage wall(320, 240, 1.2f);
  for (int y = 160; y < 240; ++y)
    for (int x = 0; x < 320; ++x) wall.at(x, y) = 0.6f + 0.002f * (240 - y);  // tilted table
  CheckOdd(wall, "wall and table");
}

TEST_F(OddFrames, HandCutByTheImageBorder) {
  CheckOdd(HandDepth(Eigen::Vector3d(0.16, 0.06, 0.45)), "cut at the right border");
  CheckOdd(HandDepth(Eigen::Vector3d(-0.17, 0.0, 0.45)), "cut at the left border");
  CheckOdd(HandDepth(Eigen::Vector3d(0.0, -0.12, 0.45)), "fingers cut at the top");
  CheckOdd(HandDepth(Eigen::Vector3d(0.0, 0.2, 0.45)), "only fingertips at the bottom");
}

TEST_F(OddFrames, TooNearAndTooFar) {
  CheckOdd(HandDepth(Eigen::Vector3d(0.0, 0.02, 0.12)), "hand at 12 cm");
  CheckOdd(HandDepth(Eigen::Vector3d(0.0, 0.01, 0.05), false), "hand at 5 cm");
  CheckOdd(HandDepth(Eigen::Vector3d(0.0, 0.1, 2.5)), "hand at 2.5 m");
  CheckOdd(HandDepth(Eigen::Vector3d(0.0, 0.5, 6.0)), "hand at 6 m");
}

TEST_F(OddFrames, TwoHands) {
  DepthImage a = HandDepth(Eigen::Vector3d(-0.09, 0.06, 0.45));
  const DepthImage b = HandDepth(Eigen::Vector3d(0.09, 0.06, 0.5));
  for (size_t i = 0; i < a.data.size(); ++i)
    if (b.data[i] > 0 && (a.data[i] == 0 || b.data[i] < a.data[i])) a.data[i] = b.data[i];
  CheckOdd(a, "two hands side by side");
  // Overlapping: one hand in front of the other.
  DepthImage c = HandDepth(Eigen::Vector3d(0.0, 0.06, 0.5));
  const DepthImage d = HandDepth(Eigen::Vector3d(0.03, 0.08, 0.38));
  for (size_t i = 0; i < c.data.size(); ++i)
    if (d.data[i] > 0 && (c.data[i] == 0 || d.data[i] < c.data[i])) c.data[i] = d.data[i];
  CheckOdd(c, "two overlapping hands");
}

TEST_F(OddFrames, RandomNoiseAndSpeckle) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.15f, 3.0f);
  DepthImage noise(320, 240);
  for (float& v : noise.data) v = depth(rng);
  CheckOdd(noise, "uniform random depth");
  DepthImage speckle = good_.depth;
  std::uniform_int_distribution<int> pick(0, 9);
  for (float& v : speckle.data) {
    const int k = pick(rng);
    if (k == 0) v = 0.0f;
    if (k == 1) v = depth(rng);
  }
  CheckOdd(speckle, "hand with 20 % speckle");
  DepthImage one(320, 240, 0.0f);
  one.at(160, 120) = 0.4f;
  CheckOdd(one, "a single valid pixel");
}

TEST_F(OddFrames, NonFiniteAndNegativeDepthIsAnError) {
  const float kBad[] = {std::numeric_limits<float>::quiet_NaN(),
                        std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity(), -0.5f};
  for (float bad : kBad) {
    DepthImage d = good_.depth;
    d.at(100, 100) = bad;
    d.at(0, 0) = bad;
    CheckOdd(d, "depth " + std::to_string(bad), /*expect_error=*/true);
    const TrackResult r = tracker_->Track(MakeFrame(d));
    EXPECT_FALSE(r.status.message().empty());
  }
}

TEST_F(OddFrames, WrongSizeAndEmptyFrameIsAnError) {
  CheckOdd(DepthImage(160, 120, 0.5f), "160x120 frame for a 320x240 camera", true);
  CheckOdd(DepthImage(), "empty image", true);
  Frame f = MakeFrame(good_.depth);
  f.depth_camera.fx = std::numeric_limits<double>::quiet_NaN();
  const TrackResult r = tracker_->Track(f);
  ExpectSane(r, "NaN focal length");
  EXPECT_FALSE(r.status.ok());
}

TEST_F(OddFrames, LongRunOfOddFramesNeverProducesNaN) {
  // Cycle through the odd frames for a while, interleaved with good frames, without Reset.
  std::vector<DepthImage> frames = {good_.depth, DepthImage(320, 240, 0.0f),
                                    HandDepth(Eigen::Vector3d(0.16, 0.06, 0.45)),
                                    DepthImage(320, 240, 65.535f),
                                    HandDepth(Eigen::Vector3d(0.0, 0.02, 0.12)), good_.depth,
                                    HandDepth(Eigen::Vector3d(0.0, 0.1, 2.5))};
  tracker_->Reset();
  for (int i = 0; i < 60; ++i) ExpectSane(tracker_->Track(MakeFrame(frames[i % frames.size()])),
                                          "cycle frame " + std::to_string(i));
}

}  // namespace
}  // namespace gausshand

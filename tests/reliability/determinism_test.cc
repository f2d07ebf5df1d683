// Determinism of the tracker: identical input gives bit-identical output, run after run,
// and N trackers tracking in N threads give exactly what one tracker gives when the same
// sequences are tracked one at a time (no shared state, no data races: the sanitizer
// build of this test would report one). The sequences start without an initial pose, so
// the whole path (blob start, tracking, loss on empty frames, re-start) is covered.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gausshand/model/hand_model.h"
#include "gausshand/tracker/tracker.h"
#include "support/test_paths.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

struct Output {
  std::vector<Dofs> dofs;
  std::vector<double> confidence;
  std::vector<int> tracked;
  std::vector<std::array<Eigen::Vector3d, kNumJoints>> joints;
};

// Sequence k: the hand moves along a path of its own; frames 8-10 are empty (loss and
// re-start).
std::vector<Frame> MakeFrames(const HandModel& model, int k, int n) {
  std::vector<Frame> frames;
  const Dofs base = testing::FacingPose(model.skeleton, Eigen::Vector3d(0.0, 0.06, 0.45));
  for (int f = 0; f < n; ++f) {
    const double t = f / 30.0;
    Dofs d = base;
    d[0] += 0.02 * std::sin(2.0 * t + k);
    d[1] += 0.01 * k;
    d[2] += 0.03 * std::sin(1.1 * t) + 0.02 * k;
    for (int finger = 1; finger < kNumFingers; ++finger) d[6 + 4 * finger] += 0.3 * std::sin(3.0 * t + finger + k);
    Frame frame;
    frame.index = f;
    frame.time_s = t;
    frame.depth = (f >= 8 && f <= 10) ? DepthImage(320, 240, 0.0f)
                                      : testing::RenderModelDepth(model, d, frame.depth_camera, 1.3, true);
    frames.push_back(frame);
  }
  return frames;
}

// `tracker`'s output on `frames`, tracked in order.
Output TrackFrames(const std::vector<Frame>& frames, Tracker* tracker) {
  Output out;
  for (const Frame& f : frames) {
    const TrackResult r = tracker->Track(f);
    out.dofs.push_back(r.dofs);
    out.confidence.push_back(r.confidence);
    out.tracked.push_back(r.tracked ? 1 : 0);
    out.joints.push_back(r.joints.positions);
  }
  return out;
}

Output RunTracker(const HandModel& model, const std::vector<Frame>& frames) {
  std::unique_ptr<Tracker> tracker;
  const Status s = Tracker::Create(model, testing::TrackingAlone(), &tracker);
  if (!s.ok()) {
    ADD_FAILURE() << s.message();
    return Output();
  }
  return TrackFrames(frames, tracker.get());
}

void ExpectIdentical(const Output& a, const Output& b, const std::string& what) {
  ASSERT_FALSE(a.dofs.empty()) << what;
  ASSERT_EQ(a.dofs.size(), b.dofs.size()) << what;
  for (size_t i = 0; i < a.dofs.size(); ++i) {
    EXPECT_EQ(a.dofs[i], b.dofs[i]) << what << ", frame " << i;  // bit-exact
    EXPECT_EQ(a.confidence[i], b.confidence[i]) << what << ", frame " << i;
    EXPECT_EQ(a.tracked[i], b.tracked[i]) << what << ", frame " << i;
    if (a.tracked[i]) {
      for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(a.joints[i][j], b.joints[i][j]) << what;
    }
  }
}

HandModel ShippedSog() {
  HandModel model;
  const Status s = LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &model);
  return s.ok() ? model : testing::MakeTestSogModel();
}

TEST(Determinism, SameInputSameOutput) {
  const HandModel model = ShippedSog();
  const std::vector<Frame> frames = MakeFrames(model, 0, 16);
  const Output a = RunTracker(model, frames);
  const Output b = RunTracker(model, frames);
  ASSERT_EQ(a.dofs.size(), frames.size());
  ExpectIdentical(a, b, "second run");
  int tracked = 0;
  for (int t : a.tracked) tracked += t;
  EXPECT_GT(tracked, 8) << "the sequence should mostly be tracked";
  // A tracker that is Reset() (pose) and ResetShape() (online scale) behaves like a new one,
  // whatever the number of frames it tracked before (15: not a multiple of the refinement
  // schedules' intervals).
  std::unique_ptr<Tracker> tracker;
  ASSERT_TRUE(Tracker::Create(model, testing::TrackingAlone(), &tracker).ok());
  for (size_t i = 0; i + 1 < frames.size(); ++i) tracker->Track(frames[i]);
  tracker->Reset();
  tracker->ResetShape();
  const Output c = TrackFrames(frames, tracker.get());
  ExpectIdentical(a, c, "after Reset() and ResetShape()");
}

TEST(Determinism, NThreadsEqualOneAtATime) {
  const HandModel sog = ShippedSog();
  const HandModel sag = testing::MakeTestSagModel();
  constexpr int kThreads = 4;
  std::vector<const HandModel*> models;
  std::vector<std::vector<Frame>> sequences;
  for (int k = 0; k < kThreads; ++k) {
    models.push_back(k % 2 == 0 ? &sog : &sag);
    sequences.push_back(MakeFrames(*models.back(), k, 12));
  }
  std::vector<Output> serial(kThreads), parallel(kThreads);
  for (int k = 0; k < kThreads; ++k) serial[k] = RunTracker(*models[k], sequences[k]);
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k)
    threads.emplace_back([&, k] { parallel[k] = RunTracker(*models[k], sequences[k]); });
  for (std::thread& t : threads) t.join();
  for (int k = 0; k < kThreads; ++k) ExpectIdentical(serial[k], parallel[k], "thread " + std::to_string(k));
  // Two threads on the very same input agree as well.
  Output x, y;
  std::thread tx([&] { x = RunTracker(sog, sequences[0]); }), ty([&] { y = RunTracker(sog, sequences[0]); });
  tx.join();
  ty.join();
  ExpectIdentical(x, y, "same input in two threads");
  ExpectIdentical(x, serial[0], "thread vs serial");
}

}  // namespace
}  // namespace gausshand

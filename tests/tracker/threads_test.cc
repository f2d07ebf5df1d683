// TrackerOptions::num_threads: the independent refinements of a frame (the online shape's
// candidates, the per-finger hypotheses) on several threads give the same results, to the
// bit, as on one.
#include <gtest/gtest.h>

#include <memory>

#include "gausshand/tracker/tracker.h"
#include "tracker/mesh_scene.h"

namespace gausshand {
namespace {

TEST(TrackerThreads, ResultsAreBitIdenticalToOneThread) {
  const testing::MeshScene s = testing::MakeMeshScene("random", 3, 0, 24);
  if (!s.ok) GTEST_SKIP() << "shipped models not available: " << s.error;
  std::vector<TrackResult> results[2];
  for (int threads : {1, 2}) {
    TrackerOptions o;
    o.num_threads = threads;
    o.finger_reset_interval = 1;  // the per-finger refinements on every frame
    o.online_scale.interval = 1;  // and a shape measurement whenever the track is confident
    std::unique_ptr<Tracker> tracker;
    ASSERT_TRUE(Tracker::Create(s.model, o, &tracker).ok());
    for (const Frame& frame : s.frames) results[threads - 1].push_back(tracker->track(frame));
  }
  int fingers = 0, shapes = 0;
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const TrackResult &a = results[0][f], &b = results[1][f];
    ASSERT_TRUE(a.status.ok() && b.status.ok());
    EXPECT_EQ(a.dofs, b.dofs) << "frame " << f;
    EXPECT_EQ(a.confidence, b.confidence) << "frame " << f;
    EXPECT_EQ(a.evaluations, b.evaluations) << "frame " << f;
    EXPECT_EQ(a.hand_scale, b.hand_scale) << "frame " << f;
    EXPECT_EQ(a.best_hypothesis_source, b.best_hypothesis_source) << "frame " << f;
    fingers += a.timing_ms.fingers > 0;
    shapes += a.scale_measured;
  }
  EXPECT_GT(fingers, 10) << "the per-finger stage should have run";
  EXPECT_GT(shapes, 5) << "the shape should have been measured";
}

TEST(TrackerThreads, CountIsChecked) {
  TrackerOptions o;
  std::string error;
  o.num_threads = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("num_threads"), std::string::npos) << error;
  o.num_threads = 2;
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

}  // namespace
}  // namespace gausshand

// Tracking with colour views (TrackerOptions::views; docs/multiview.md) on the rendered
// waving sequence with colour views of the model itself (tracker/color_testing.h).
#include <gtest/gtest.h>

#include "support/options_test_util.h"
#include "tracker/color_testing.h"
#include "tracker/scene_test_util.h"

namespace gausshand {
namespace {

using Sequence = testing::RenderedSequence;

Sequence MakeSequence(int frames, int views) {
  Sequence s;
  s.model = testing::MakeTestSagModel();
  testing::RenderWavingFrames(s.model, s.model, frames, &s.truth, &s.frames);
  testing::AddColorViews(s.model, s.truth, views, &s.frames);
  return s;
}

double TipErrorMm(const TrackResult& r, const HandModel& model, const Dofs& truth) {
  return testing::FingertipErrorMm(r, model, truth);
}

TrackerOptions WithViews(TrackingViews views) {
  TrackerOptions o = testing::TrackingAlone();
  o.views = views;
  return o;
}

// Mean fingertip error (mm) over the sequence tracked from the first true pose.
double TrackFromTruth(const Sequence& s, const TrackerOptions& options, int* color_views) {
  std::unique_ptr<Tracker> tracker;
  Status st = Tracker::Create(s.model, options, &tracker);
  if (st.ok()) st = tracker->Initialize(s.truth[0]);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return 1e9;
  double sum = 0;
  *color_views = 0;
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const TrackResult r = tracker->Track(s.frames[f]);
    EXPECT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_TRUE(r.tracked) << TrackingViewsName(options.views) << " frame " << f << ": " << r.message;
    sum += TipErrorMm(r, s.model, s.truth[f]);
    *color_views += r.num_color_views;
  }
  return sum / s.frames.size();
}

TEST(ColorTracking, ViewsNames) {
  for (TrackingViews v : {TrackingViews::kDepth, TrackingViews::kColor, TrackingViews::kAll}) {
    TrackingViews back = TrackingViews::kDepth;
    ASSERT_TRUE(ParseTrackingViews(TrackingViewsName(v), &back));
    EXPECT_EQ(back, v);
  }
  TrackingViews v = TrackingViews::kAll;
  EXPECT_FALSE(ParseTrackingViews("colour", &v));
  EXPECT_FALSE(ParseTrackingViews("", &v));
  EXPECT_EQ(v, TrackingViews::kAll);
  EXPECT_EQ(TrackerOptions().views, TrackingViews::kDepth);
}

TEST(ColorTracking, OptionsValidation) {
  ExpectInvalidField(
      TrackerOptions(), [](TrackerOptions& o) { o.color.weight = 0; }, "weight");
  ExpectInvalidField(
      TrackerOptions(), [](TrackerOptions& o) { o.color.min_views = 0; }, "min_views");
  ExpectInvalidField(
      TrackerOptions(), [](TrackerOptions& o) { o.color.confidence_high = 0.01; }, "confidence_low");
  TrackerOptions o = WithViews(TrackingViews::kColor);
  o.color.skin_model_path = "/nonexistent/skin.json";
  std::unique_ptr<Tracker> tracker;
  const Status st = Tracker::Create(testing::MakeTestSagModel(), o, &tracker);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("skin"), std::string::npos) << st.message();
}

// The default (depth) ignores colour views: the same poses as without them, bit for bit.
TEST(ColorTracking, DepthOnlyIgnoresColourViews) {
  const Sequence s = MakeSequence(6, 2);
  std::vector<Frame> plain = s.frames;
  for (Frame& f : plain) f.color_views.clear();
  std::unique_ptr<Tracker> a, b;
  ASSERT_TRUE(Tracker::Create(s.model, testing::TrackingAlone(), &a).ok());
  ASSERT_TRUE(Tracker::Create(s.model, testing::TrackingAlone(), &b).ok());
  ASSERT_TRUE(a->Initialize(s.truth[0]).ok());
  ASSERT_TRUE(b->Initialize(s.truth[0]).ok());
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const TrackResult ra = a->Track(s.frames[f]), rb = b->Track(plain[f]);
    EXPECT_EQ(ra.dofs, rb.dofs) << "frame " << f;
    EXPECT_EQ(ra.num_color_views, 0);
    EXPECT_EQ(ra.energy.color_views, 0);
  }
}

// Depth and colour, and colour alone, follow the waving hand from its first pose.
TEST(ColorTracking, TracksWithColourViews) {
  const Sequence s = MakeSequence(12, 3);
  int views = 0;
  const double all = TrackFromTruth(s, WithViews(TrackingViews::kAll), &views);
  EXPECT_GE(views, 3 * 12 - 2);  // nearly every view used on every frame
  EXPECT_LT(all, 12.0);
  const double color = TrackFromTruth(s, WithViews(TrackingViews::kColor), &views);
  EXPECT_GE(views, 3 * 12 - 2);
  EXPECT_LT(color, 15.0);
}

// The views prepared and evaluated on several threads (TrackerOptions::num_threads) track
// bit-identically to one thread, with depth and colour alone (whose window about the
// predicted hand is then looked in).
TEST(ColorTracking, ThreadsGiveTheSameTrackBitForBit) {
  const Sequence s = MakeSequence(6, 3);
  for (TrackingViews views : {TrackingViews::kAll, TrackingViews::kColor}) {
    std::vector<std::vector<TrackResult>> runs;
    for (int threads : {1, 2, 3}) {
      TrackerOptions o = WithViews(views);
      o.num_threads = threads;
      std::unique_ptr<Tracker> tracker;
      ASSERT_TRUE(Tracker::Create(s.model, o, &tracker).ok());
      ASSERT_TRUE(tracker->Initialize(s.truth[0]).ok());
      runs.emplace_back();
      for (const Frame& f : s.frames) runs.back().push_back(tracker->Track(f));
    }
    for (size_t k = 1; k < runs.size(); ++k)
      for (size_t f = 0; f < s.frames.size(); ++f) {
        const TrackResult &a = runs[0][f], &b = runs[k][f];
        ASSERT_TRUE(a.tracked) << TrackingViewsName(views) << " frame " << f << ": " << a.message;
        EXPECT_EQ(a.dofs, b.dofs) << TrackingViewsName(views) << " frame " << f << ", threads " << k + 1;
        EXPECT_EQ(a.confidence, b.confidence);
        EXPECT_EQ(a.num_color_views, b.num_color_views);
        EXPECT_EQ(a.num_color_gaussians, b.num_color_gaussians);
      }
  }
}

// Colour alone with no pose: the skin regions of three views triangulated, the start poses
// placed there, the hand found within a few centimetres.
TEST(ColorTracking, StartsFromTheSkinRegions) {
  const Sequence s = MakeSequence(1, 3);
  std::unique_ptr<Tracker> tracker;
  ASSERT_TRUE(Tracker::Create(s.model, WithViews(TrackingViews::kColor), &tracker).ok());
  const TrackResult r = tracker->Track(s.frames[0]);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_TRUE(r.hand_found) << r.message;
  EXPECT_EQ(r.best_hypothesis_source.rfind("color_start", 0), 0u) << r.best_hypothesis_source;
  const Skeleton sk(s.model.skeleton);
  const HandJoints truth = ComputeJoints(sk, s.truth[0]);
  EXPECT_LT((r.joints.positions[kPalm] - truth.positions[kPalm]).norm(), 0.03);
  // One view is not enough to start (no triangulation).
  Frame one = s.frames[0];
  one.color_views.resize(1);
  tracker->Reset();
  const TrackResult r1 = tracker->Track(one);
  EXPECT_TRUE(r1.status.ok());
  EXPECT_FALSE(r1.hand_found);
  EXPECT_NE(r1.message.find("colour views"), std::string::npos) << r1.message;
}

}  // namespace
}  // namespace gausshand

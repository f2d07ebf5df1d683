// Known answers of the contour pipeline (classic/contour_hand.h, classic_tracker.h) on
// binary-like depth images drawn in pixels: a palm disc with finger rectangles, a fist (the
// disc alone), one finger, a forearm to the image border, and frames with no hand.
#include "gausshand/classic/contour_hand.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include "gausshand/classic/classic_hands.h"
#include "gausshand/classic/classic_tracker.h"

namespace gausshand {
namespace {

constexpr double kZ = 0.45;

// A depth image of the default camera with shapes at depth kZ, drawn in pixels.
struct Drawing {
  Camera camera;
  DepthImage depth{camera.width, camera.height, 0.0f};

  void Disc(const Eigen::Vector2d& c, double r, double z = kZ) {
    for (int y = 0; y < depth.height; ++y)
      for (int x = 0; x < depth.width; ++x)
        if ((Eigen::Vector2d(x, y) - c).norm() <= r) depth.at(x, y) = static_cast<float>(z);
  }
  // A finger: a rectangle of `width` pixels from `from` to `to` with a round end (a capsule).
  void Bar(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double width, double z = kZ) {
    const Eigen::Vector2d d = (to - from).normalized();
    const double length = (to - from).norm();
    for (int y = 0; y < depth.height; ++y)
      for (int x = 0; x < depth.width; ++x) {
        const Eigen::Vector2d p = Eigen::Vector2d(x, y) - from;
        const double along = p.dot(d), across = std::abs(p.x() * d.y() - p.y() * d.x());
        const bool in_bar = along >= 0 && along <= length && across <= width / 2;
        if (in_bar || (p - length * d).norm() <= width / 2) depth.at(x, y) = static_cast<float>(z);
      }
  }
  Frame MakeFrame(int index = 0) const {
    Frame f;
    f.index = index;
    f.time_s = index / 30.0;
    f.depth_camera = camera;
    f.depth = depth;
    return f;
  }
};

const Eigen::Vector2d kCentre(160, 140);
constexpr double kRadius = 20;
// Finger directions: the signed angle to "up" (positive to the image's right, where a
// right hand's thumb is with its palm to the camera) and the length in palm radii.
const double kAngles[5] = {0.95, 0.30, 0.03, -0.25, -0.55};
const double kLengths[5] = {2.3, 2.9, 3.1, 2.9, 2.4};

Eigen::Vector2d FingerAxisEnd(int f, double sign = 1.0, const Eigen::Vector2d& centre = kCentre) {
  const double a = sign * kAngles[f];
  return centre + kLengths[f] * kRadius * Eigen::Vector2d(std::sin(a), -std::cos(a));
}
constexpr double kFingerWidth = 8;
// The far end of finger f's round tip.
Eigen::Vector2d FingerEnd(int f, double sign = 1.0) {
  return FingerAxisEnd(f, sign) +
         kFingerWidth / 2 * (FingerAxisEnd(f, sign) - kCentre).normalized();
}

// A hand at `centre` into `d`: the palm disc and the fingers (sign -1: mirrored, a left
// hand with its palm to the camera).
void DrawHand(const std::vector<int>& fingers, double sign, const Eigen::Vector2d& centre, Drawing* d) {
  d->Disc(centre, kRadius);
  for (int f : fingers) d->Bar(centre, FingerAxisEnd(f, sign, centre), kFingerWidth);
}

Drawing Hand(const std::vector<int>& fingers, double sign = 1.0) {
  Drawing d;
  DrawHand(fingers, sign, kCentre, &d);
  return d;
}

ContourHand Detect(const Drawing& d, const ContourHandOptions& options = ContourHandOptions(),
                   const Image<uint8_t>* region = nullptr) {
  ContourHandDetector detector;
  ContourHand hand;
  const Status s = detector.Detect(d.depth, d.camera, options, &hand, region);
  EXPECT_TRUE(s.ok()) << s.message();
  return hand;
}

TEST(ContourHand, FiveFingersGiveFiveNamedTipsAndThePalmAtTheDiscCentre) {
  const Drawing d = Hand({0, 1, 2, 3, 4});
  ContourHandOptions exact;  // the surface itself: no offsets to the joints behind it
  exact.tip_depth_offset_m = exact.palm_depth_offset_m = exact.palm_axis_offset_factor = 0.0;
  const ContourHand hand = Detect(d, exact);
  ASSERT_TRUE(hand.found) << hand.message;
  EXPECT_LT((hand.palm_px - kCentre).norm(), 2.0);
  EXPECT_NEAR(hand.palm_radius_px, kRadius, 2.0);
  EXPECT_NEAR(hand.palm_m.z(), kZ, 1e-6);
  EXPECT_LT((hand.palm_m - d.camera.Unproject(kCentre.x(), kCentre.y(), kZ)).norm(), 0.005);
  EXPECT_FALSE(hand.touches_border);
  ASSERT_EQ(hand.fingertips.size(), 5u);
  EXPECT_TRUE(hand.fingers_named);
  EXPECT_GE(hand.candidates.size(), 5u);
  for (int f = 0; f < 5; ++f) {
    const ContourFingertip& t = hand.fingertips[f];
    EXPECT_EQ(t.finger, f);
    // Within a few pixels of the finger's end (the dilation moves it out by one).
    EXPECT_LT((t.tip_px - FingerEnd(f)).norm(), 4.0)
        << "finger " << f << " at " << t.tip_px.transpose();
    EXPECT_NEAR(t.tip_m.z(), kZ, 1e-6);
  }
  // The default offsets: the palm joint behind the surface and towards the fingers, the
  // tips behind it.
  const ContourHandOptions defaults;
  const ContourHand joints = Detect(d);
  EXPECT_NEAR(joints.palm_m.z(), kZ + defaults.palm_depth_offset_m, 1e-6);
  const Eigen::Vector2d palm_px = d.camera.Project(joints.palm_m);
  EXPECT_NEAR(palm_px.x(), joints.palm_px.x(), 1e-6);
  EXPECT_NEAR(palm_px.y(),
              joints.palm_px.y() - defaults.palm_axis_offset_factor * joints.palm_radius_px, 1e-6);
  EXPECT_NEAR(joints.fingertips[1].tip_m.z(), kZ + defaults.tip_depth_offset_m, 1e-6);
}

TEST(ContourHand, ALeftHandIsNamedMirrored) {
  const Drawing d = Hand({0, 1, 2, 3, 4}, -1.0);
  ContourHandOptions options;
  options.handedness = Handedness::kLeft;
  const ContourHand hand = Detect(d, options);
  ASSERT_EQ(hand.fingertips.size(), 5u);
  ASSERT_TRUE(hand.fingers_named);
  for (int f = 0; f < 5; ++f)
    EXPECT_LT((hand.fingertips[f].tip_px - FingerEnd(f, -1.0)).norm(), 4.0) << f;
}

TEST(ContourHand, TheBackOfTheHandIsNamedByTheMirroredAssignment) {
  // A right hand's five fingers seen from the back (the thumb on the image's left).
  const ContourHand hand = Detect(Hand({0, 1, 2, 3, 4}, -1.0));
  ASSERT_EQ(hand.fingertips.size(), 5u);
  EXPECT_EQ(hand.fingertips[0].finger, 0);
  EXPECT_LT((hand.fingertips[0].tip_px - FingerEnd(0, -1.0)).norm(), 4.0);
}

TEST(ContourHand, AForearmToTheImageBorderIsCutAtTheWrist) {
  Drawing d = Hand({0, 1, 2, 3, 4});
  d.Bar(kCentre, Eigen::Vector2d(160, 260), 30);
  const ContourHand hand = Detect(d);
  ASSERT_TRUE(hand.found);
  EXPECT_TRUE(hand.touches_border);
  EXPECT_GT(hand.wrist_direction.y(), 0.99);
  EXPECT_LT((hand.palm_px - kCentre).norm(), 4.0);
  ASSERT_EQ(hand.fingertips.size(), 5u);
  for (const Eigen::Vector2i& p : hand.contour) EXPECT_LT(p.y(), kCentre.y() + 1.3 * kRadius + 2);
}

TEST(ContourHand, AFistHasNoFingers) {
  const ContourHand hand = Detect(Hand({}));
  ASSERT_TRUE(hand.found);
  EXPECT_TRUE(hand.fingertips.empty());
  EXPECT_LT((hand.palm_px - kCentre).norm(), 1.5);
}

TEST(ContourHand, OneFingerIsTheIndex) {
  const ContourHand hand = Detect(Hand({1}));
  ASSERT_EQ(hand.fingertips.size(), 1u);
  EXPECT_EQ(hand.fingertips[0].finger, 1);
  EXPECT_LT((hand.fingertips[0].tip_px - FingerEnd(1)).norm(), 4.0);
}

TEST(ContourHand, NoHandIsAResultNotAnError) {
  Drawing empty;
  ContourHand hand = Detect(empty);
  EXPECT_FALSE(hand.found);
  EXPECT_NE(hand.message.find("no valid depth"), std::string::npos) << hand.message;
  // A few pixels only.
  Drawing speck;
  speck.Disc(kCentre, 3);
  hand = Detect(speck);
  EXPECT_FALSE(hand.found);
  EXPECT_NE(hand.message.find("pixels in the depth slab"), std::string::npos) << hand.message;
  // Not a number everywhere, and inside a hand: no data, no crash.
  Drawing nan;
  for (float& z : nan.depth.data) z = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(Detect(nan).found);
  Drawing holes = Hand({0, 1, 2, 3, 4});
  for (int x = 100; x < 220; ++x) holes.depth.at(x, 100) = std::numeric_limits<float>::quiet_NaN();
  holes.depth.at(0, 0) = std::numeric_limits<float>::infinity();
  hand = Detect(holes);
  EXPECT_TRUE(hand.found);
  EXPECT_TRUE(hand.palm_m.allFinite());
  for (const ContourFingertip& t : hand.fingertips) EXPECT_TRUE(t.tip_m.allFinite());
}

TEST(ContourHand, ARegionSelectsItsHandAndBadSizesAreErrors) {
  // Two hands; the region holds the right one (without it: the nearer left one).
  Drawing d;
  d.Disc(Eigen::Vector2d(70, 140), kRadius, 0.40);
  d.Disc(Eigen::Vector2d(240, 140), kRadius, 0.60);
  d.Bar(Eigen::Vector2d(240, 140), Eigen::Vector2d(240, 80), 6, 0.60);
  Image<uint8_t> region(d.camera.width, d.camera.height, 0);
  for (int y = 0; y < region.height; ++y)
    for (int x = 170; x < region.width; ++x) region.at(x, y) = 1;
  const ContourHand hand = Detect(d, ContourHandOptions(), &region);
  ASSERT_TRUE(hand.found);
  EXPECT_NEAR(hand.palm_px.x(), 240, 2.0);
  EXPECT_EQ(hand.fingertips.size(), 1u);
  EXPECT_NEAR(Detect(d).palm_px.x(), 70, 2.0);  // without the region: the nearest

  ContourHandDetector detector;
  ContourHand out;
  Image<uint8_t> small(10, 10, 1);
  Status s = detector.Detect(d.depth, d.camera, ContourHandOptions(), &out, &small);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("region mask is 10x10"), std::string::npos) << s.message();
  Camera other = d.camera;
  other.width = 640;
  s = detector.Detect(d.depth, other, ContourHandOptions(), &out);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("depth image is 320x240"), std::string::npos) << s.message();
  ContourHandOptions bad;
  bad.max_fingers = 7;
  s = detector.Detect(d.depth, d.camera, bad, &out);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("max_fingers"), std::string::npos) << s.message();
}

// Runs `frames` identical frames through a tracker; returns the last result.
ClassicResult Hold(const Drawing& d, int frames, ClassicTracker* tracker,
                   std::vector<GestureEngineEvent>* events) {
  ClassicResult r;
  for (int i = 0; i < frames; ++i) {
    const Status s = tracker->Track(d.MakeFrame(i), &r);
    EXPECT_TRUE(s.ok()) << s.message();
    events->insert(events->end(), r.events.begin(), r.events.end());
  }
  return r;
}

bool Active(const ClassicResult& r, const std::string& name) {
  for (const GestureState& g : r.gestures)
    if (g.name == name) return g.active;
  ADD_FAILURE() << "no gesture " << name;
  return false;
}

TEST(ClassicTracker, FistOpenAndPointAreSpottedThroughTheFilter) {
  std::unique_ptr<ClassicTracker> tracker;
  ASSERT_TRUE(ClassicTracker::Create(ClassicTrackerOptions(), &tracker).ok());
  std::vector<GestureEngineEvent> events;
  ClassicResult r = Hold(Hand({}), 1, tracker.get(), &events);
  EXPECT_TRUE(r.gestures[1].detected);
  EXPECT_FALSE(Active(r, "fist"));  // one frame is not enough for the filter
  r = Hold(Hand({}), 30, tracker.get(), &events);
  EXPECT_TRUE(Active(r, "fist"));
  EXPECT_TRUE(Active(r, "count_0"));
  EXPECT_FALSE(Active(r, "open"));
  r = Hold(Hand({0, 1, 2, 3, 4}), 40, tracker.get(), &events);
  EXPECT_EQ(r.finger_count, 5);
  EXPECT_TRUE(Active(r, "open"));
  EXPECT_TRUE(Active(r, "count_5"));
  EXPECT_FALSE(Active(r, "fist"));  // ended by open's start (group "shape")
  EXPECT_FALSE(Active(r, "count_0"));
  r = Hold(Hand({1}), 40, tracker.get(), &events);
  EXPECT_TRUE(Active(r, "point"));
  EXPECT_TRUE(Active(r, "count_1"));
  EXPECT_FALSE(Active(r, "open"));
  // Events: fist, open and point each started once, fist and open ended.
  int starts = 0, ends = 0;
  for (const GestureEngineEvent& e : events) {
    starts += e.type == GestureEventType::kStart &&
              (e.name == "fist" || e.name == "open" || e.name == "point");
    ends += e.type == GestureEventType::kEnd && (e.name == "fist" || e.name == "open");
  }
  EXPECT_EQ(starts, 3);
  EXPECT_EQ(ends, 2);
  // No hand: nothing is detected, the filters run down.
  Drawing empty;
  r = Hold(empty, 60, tracker.get(), &events);
  EXPECT_FALSE(r.hand.found);
  for (const GestureState& g : r.gestures) EXPECT_FALSE(g.active) << g.name;
}

TEST(ClassicTracker, InvalidOptionsAreAnError) {
  ClassicTrackerOptions options;
  options.filter.order = 0;
  std::unique_ptr<ClassicTracker> tracker;
  const Status s = ClassicTracker::Create(options, &tracker);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("filter: order"), std::string::npos) << s.message();
}

// The naming cost as a left against a right hand says which hand it is (palm to the
// camera): positive for a right hand's five fingers, negative for their mirror image, none
// for a single finger; renamed as a left hand, the mirror image has its thumb first.
TEST(ContourHand, ShapeEvidenceSaysWhichHand) {
  const ContourHand right = Detect(Hand({0, 1, 2, 3, 4}));
  const ContourHand left = Detect(Hand({0, 1, 2, 3, 4}, -1.0));
  const ContourHandOptions defaults;
  EXPECT_GT(right.right_log_odds, 0.5 * defaults.max_handedness_evidence);
  EXPECT_LT(left.right_log_odds, -0.5 * defaults.max_handedness_evidence);
  EXPECT_LE(std::abs(right.right_log_odds), defaults.max_handedness_evidence);
  EXPECT_EQ(Detect(Hand({1})).right_log_odds, 0.0);
  ContourHand renamed = left;
  NameContourFingers(defaults, Handedness::kLeft, &renamed);
  ASSERT_TRUE(renamed.fingers_named);
  ASSERT_EQ(renamed.fingertips.size(), 5u);
  for (int f = 0; f < 5; ++f) {
    EXPECT_EQ(renamed.fingertips[f].finger, f);
    EXPECT_LT((renamed.fingertips[f].tip_px - FingerEnd(f, -1.0)).norm(), 4.0) << f;
  }
}

// Two hands with their forearms to the image's bottom: a right hand on the image's left (the
// user's right with the camera facing the user) and a left one on its right, `gap` pixels
// between the palm centres around x = 160.
Drawing TwoHands(double gap, const std::vector<int>& fingers = {0, 1, 2, 3, 4}) {
  Drawing d;
  const Eigen::Vector2d right(160 - gap / 2, 130), left(160 + gap / 2, 130);
  DrawHand(fingers, 1.0, right, &d);
  DrawHand(fingers, -1.0, left, &d);
  d.Bar(right, Eigen::Vector2d(right.x(), 250), 26);
  d.Bar(left, Eigen::Vector2d(left.x(), 250), 26);
  return d;
}

std::unique_ptr<ClassicHandsTracker> MakeHandsTracker() {
  std::unique_ptr<ClassicHandsTracker> tracker;
  const Status s = ClassicHandsTracker::Create(ClassicHandsOptions(), &tracker);
  EXPECT_TRUE(s.ok()) << s.message();
  return tracker;
}

// Both hands are found, established after three frames with their own ids, labelled (the
// hand on the image's left is the right hand) and named as hands of their labels; each one's
// gestures are its own (fingers 5 and 1: open and point, with their hand's id on the events).
TEST(ClassicHands, TwoHandsGetIdsLabelsFingersAndGestures) {
  std::unique_ptr<ClassicHandsTracker> tracker = MakeHandsTracker();
  ASSERT_TRUE(tracker);
  Drawing d;
  const Eigen::Vector2d right(90, 130), left(230, 130);
  DrawHand({0, 1, 2, 3, 4}, 1.0, right, &d);
  DrawHand({1}, -1.0, left, &d);
  d.Bar(right, Eigen::Vector2d(right.x(), 250), 26);
  d.Bar(left, Eigen::Vector2d(left.x(), 250), 26);
  std::map<int, std::vector<std::string>> started;  // by hand id
  ClassicHandsResult r;
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(tracker->Track(d.MakeFrame(i), &r).ok());
    for (const GestureEngineEvent& e : r.events)
      if (e.type == GestureEventType::kStart) started[e.hand].push_back(e.name);
    if (i < 2) {
      EXPECT_TRUE(r.hands.empty()) << "frame " << i << ": not established yet";
      continue;
    }
    ASSERT_EQ(r.hands.size(), 2u) << "frame " << i;
    for (const ClassicHandResult& h : r.hands) {
      ASSERT_TRUE(h.seen && h.result.hand.found);
      const bool on_left = h.result.hand.palm_px.x() < 160;
      EXPECT_EQ(h.handedness, on_left ? Handedness::kRight : Handedness::kLeft) << "frame " << i;
      EXPECT_LT((h.result.hand.palm_px - (on_left ? right : left)).norm(), 3.0);
      ASSERT_EQ(h.result.finger_count, on_left ? 5 : 1);
      if (on_left) {
        EXPECT_TRUE(h.result.hand.fingers_named);
        EXPECT_LT((h.result.hand.fingertips[0].tip_px - FingerEnd(0, 1.0) + kCentre - right).norm(), 4.0);
      }
    }
  }
  ASSERT_EQ(r.hands.size(), 2u);
  EXPECT_NE(r.hands[0].id, r.hands[1].id);
  const int right_id = r.hands[0].result.hand.palm_px.x() < 160 ? r.hands[0].id : r.hands[1].id;
  const int left_id = r.hands[0].id == right_id ? r.hands[1].id : r.hands[0].id;
  EXPECT_EQ(started[right_id], std::vector<std::string>({"open", "count_5"}));
  EXPECT_EQ(started[left_id], std::vector<std::string>({"point", "count_1"}));
}

// Hands that approach until they touch (one region) keep their ids and labels: the region is
// split between the two hands followed until then.
TEST(ClassicHands, TouchingHandsKeepTheirIds) {
  std::unique_ptr<ClassicHandsTracker> tracker = MakeHandsTracker();
  ASSERT_TRUE(tracker);
  ClassicHandsResult r;
  std::map<int, Handedness> labels;
  int right_id = -1, left_id = -1;
  for (int i = 0; i < 16; ++i) {
    const double gap = std::max(40.0, 150.0 - 10.0 * i);  // palms 40 px apart: touching
    ASSERT_TRUE(tracker->Track(TwoHands(gap).MakeFrame(i), &r).ok());
    if (i < 2) continue;
    ASSERT_EQ(r.hands.size(), 2u) << "frame " << i << ", gap " << gap;
    for (const ClassicHandResult& h : r.hands) {
      ASSERT_TRUE(h.result.hand.found) << "frame " << i;
      const bool on_left = h.result.hand.palm_px.x() < 160;
      int& id = on_left ? right_id : left_id;
      if (id < 0) id = h.id;
      EXPECT_EQ(h.id, id) << "frame " << i << ", gap " << gap;
      EXPECT_EQ(h.handedness, on_left ? Handedness::kRight : Handedness::kLeft);
      EXPECT_NEAR(h.result.hand.palm_px.x(), 160 + (on_left ? -gap : gap) / 2, 6.0) << "frame " << i;
    }
  }
  EXPECT_NE(right_id, left_id);
}

TEST(ClassicHands, NoHandsBadInputAndOptions) {
  std::unique_ptr<ClassicHandsTracker> tracker = MakeHandsTracker();
  ASSERT_TRUE(tracker);
  ClassicHandsResult r;
  ASSERT_TRUE(tracker->Track(Drawing().MakeFrame(), &r).ok());
  EXPECT_TRUE(r.hands.empty());
  Frame bad = TwoHands(150).MakeFrame();
  bad.depth = DepthImage(10, 10, 0.5f);
  EXPECT_FALSE(tracker->Track(bad, &r).ok());
  ClassicHandsOptions options;
  options.claim_radius_m = 0;
  std::unique_ptr<ClassicHandsTracker> none;
  const Status s = ClassicHandsTracker::Create(options, &none);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("claim_radius_m"), std::string::npos) << s.message();
  options = ClassicHandsOptions();
  options.identity.gate_m = -1;
  EXPECT_FALSE(ClassicHandsTracker::Create(options, &none).ok());
  options = ClassicHandsOptions();
  options.tracker.contour.min_evidence_tips = 0;
  EXPECT_FALSE(ClassicHandsTracker::Create(options, &none).ok());
}

}  // namespace
}  // namespace gausshand

#include "gausshand/gestures/engine.h"

#include <gtest/gtest.h>

#include "gausshand/gestures/synthetic.h"
#include "gestures/test_util.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

RuleSet ShippedRules() {
  RuleSet rules;
  EXPECT_TRUE(LoadRules(testing_support::ModelsDir() + "/gestures/rules.json", &rules).ok());
  return rules;
}

TEST(EngineTest, StaticGestureEventsThroughCallbacks) {
  GestureEngineOptions o;
  o.filter.order = 10;
  GestureEngine engine(ShippedRules(), o);
  std::vector<GestureEngineEvent> events;
  int frames_seen = 0;
  engine.AddEventCallback([&](const GestureEngineEvent& e) { events.push_back(e); });
  engine.AddFrameCallback([&](const GestureFrameOutput&) { ++frames_seen; });
  std::vector<HandJoints> joints;
  std::vector<std::string> labels;
  PerformanceOptions po;
  MakeStaticGestureSequence({"open", "fist", "open"}, 40, 6, po, &joints, &labels);
  std::vector<GestureEngineEvent> returned;
  for (size_t i = 0; i < joints.size(); ++i) {
    HandFrameInput in;
    in.id = 3;
    in.joints = joints[i];
    const GestureFrameOutput out = engine.ProcessFrame(static_cast<int>(i), i / 30.0, {in});
    ASSERT_EQ(out.hands.size(), 1u);
    EXPECT_EQ(out.hands[0].gestures.size(), engine.rules().gestures.size());
    returned.insert(returned.end(), out.events.begin(), out.events.end());
  }
  const auto finish = engine.Finish(static_cast<int>(joints.size()), joints.size() / 30.0);
  returned.insert(returned.end(), finish.begin(), finish.end());
  EXPECT_EQ(frames_seen, static_cast<int>(joints.size()));
  ASSERT_EQ(events.size(), returned.size());
  auto count = [&](GestureEventType type, const std::string& name) {
    int n = 0;
    for (const auto& e : events) n += (e.type == type && e.name == name && e.hand == 3) ? 1 : 0;
    return n;
  };
  EXPECT_EQ(count(GestureEventType::kStart, "open"), 2);
  EXPECT_EQ(count(GestureEventType::kEnd, "open"), 2);
  EXPECT_EQ(count(GestureEventType::kStart, "fist"), 1);
  EXPECT_EQ(count(GestureEventType::kEnd, "fist"), 1);
  EXPECT_EQ(count(GestureEventType::kStart, "point"), 0);
  // The first start of "open" comes when 3 of 10 frames held it (y > 0.25): frame 2.
  for (const auto& e : events) {
    if (e.type == GestureEventType::kStart && e.name == "open") {
      EXPECT_EQ(e.frame, 2);
      break;
    }
  }
  EXPECT_STREQ(GestureEventTypeName(GestureEventType::kEnd), "gesture_end");
}

// Two held gestures of the "shape" group with N = 100: with exclusive groups the first ends
// in the frame the second starts (end event first); without, it stays on for most of the
// filter's memory into the second hold.
TEST(EngineTest, ExclusiveGroupsEndTheOtherGestureOfTheGroup) {
  std::vector<HandJoints> joints;
  std::vector<std::string> labels;
  PerformanceOptions po;
  MakeStaticGestureSequence({"open", "fist"}, 90, 10, po, &joints, &labels);
  for (bool exclusive : {true, false}) {
    GestureEngineOptions o;
    o.filter.order = 100;
    o.exclusive_groups = exclusive;
    GestureEngine engine(ShippedRules(), o);
    const int open = engine.rules().Find("open"), fist = engine.rules().Find("fist");
    ASSERT_EQ(engine.rules().gestures[open].group, engine.rules().gestures[fist].group);
    int fist_start = -1, open_end = -1, both_on = 0;
    std::vector<std::string> order;
    for (size_t i = 0; i < joints.size(); ++i) {
      HandFrameInput in;
      in.joints = joints[i];
      const GestureFrameOutput out = engine.ProcessFrame(static_cast<int>(i), i / 30.0, {in});
      for (const GestureEngineEvent& e : out.events) {
        if (e.name != "open" && e.name != "fist") continue;
        order.push_back(std::string(GestureEventTypeName(e.type)) + " " + e.name);
        if (e.type == GestureEventType::kStart && e.name == "fist") fist_start = static_cast<int>(i);
        if (e.type == GestureEventType::kEnd && e.name == "open") open_end = static_cast<int>(i);
      }
      both_on += out.hands[0].gestures[open].active && out.hands[0].gestures[fist].active;
    }
    ASSERT_GE(fist_start, 0);
    if (exclusive) {
      EXPECT_EQ(open_end, fist_start);
      EXPECT_EQ(both_on, 0);
      EXPECT_EQ(order, (std::vector<std::string>{"gesture_start open", "gesture_end open",
                                                 "gesture_start fist"}));
    } else {
      EXPECT_GT(open_end, fist_start + 40) << "the order-100 filter's memory";
      EXPECT_GT(both_on, 40);
    }
  }
}

TEST(EngineTest, MissingHandEndsItsGestures) {
  GestureEngineOptions o;
  o.filter.order = 4;
  GestureEngine engine(ShippedRules(), o);
  HandFrameInput in;
  in.joints = testing_util::PoseJoints("fist", Handedness::kRight);
  int ends = 0;
  for (int i = 0; i < 10; ++i) engine.ProcessFrame(i, i / 30.0, {in});
  for (int i = 10; i < 20; ++i) {
    const auto out = engine.ProcessFrame(i, i / 30.0, {});
    ASSERT_EQ(out.hands.size(), 1u);
    EXPECT_FALSE(out.hands[0].tracked);
    for (const auto& e : out.events) ends += e.type == GestureEventType::kEnd ? 1 : 0;
  }
  EXPECT_EQ(ends, 2);  // fist and count_0
}

TEST(EngineTest, TracedDigitIsRecognized) {
  GestureEngineOptions o;
  o.filter.order = 6;
  GestureEngine engine(ShippedRules(), o);
  std::vector<NamedStroke> templates;
  for (const auto& n : SyntheticStrokeNames()) templates.push_back({n, SyntheticStroke(n, 32)});
  ASSERT_TRUE(engine.SetTrajectoryTemplates(templates).ok());
  // A pointing hand whose index tip traces a "2" (0.12 m tall), then opens.
  const Skeleton skeleton(DefaultRightHandDefinition());
  const Stroke two = SyntheticStroke("2", 60);
  const Dofs rest = MakeHandDofs(Eigen::Vector3d(0, 0.08, 0.45), PalmTowardsCameraRotation(),
                                 SyntheticPoseFingerDofs("point"));
  const Eigen::Vector3d tip0 = ComputeJoints(skeleton, rest).positions[kIndexTip];
  std::vector<GestureEngineEvent> events;
  engine.AddEventCallback([&](const GestureEngineEvent& e) { events.push_back(e); });
  int frame = 0;
  auto run = [&](const Dofs& d) {
    HandFrameInput in;
    in.joints = ComputeJoints(skeleton, d);
    engine.ProcessFrame(frame, frame / 30.0, {in});
    ++frame;
  };
  for (int i = 0; i < 10; ++i) run(rest);
  for (const auto& p : two) {
    Dofs d = rest;
    d.head<2>() += 0.12 * (p - two.front());
    run(d);
  }
  Dofs open = rest;
  open.head<2>() += 0.12 * (two.back() - two.front());
  open.tail<20>() = SyntheticPoseFingerDofs("open");
  for (int i = 0; i < 20; ++i) run(open);
  int found = 0;
  for (const auto& e : events) {
    if (e.type == GestureEventType::kTrajectory) {
      EXPECT_EQ(e.name, "2");
      EXPECT_GT(e.score, 0.7);
      ++found;
    }
  }
  EXPECT_EQ(found, 1);
  (void)tip0;
}

TEST(EngineTest, RejectsBadConfiguration) {
  GestureEngineOptions o;
  o.trajectory_gesture = "no_such_gesture";
  GestureEngine engine(ShippedRules(), o);
  EXPECT_FALSE(engine.SetTrajectoryTemplates({}).ok());
  DynamicGestureModelSet models;
  models.symbols.shapes = {"fist", "nope"};
  EXPECT_FALSE(engine.SetDynamicModels(models).ok());
  std::string error;
  o.trajectory_joint = 40;
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace gausshand

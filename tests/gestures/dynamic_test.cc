#include "gausshand/gestures/dynamic.h"

#include <gtest/gtest.h>

#include <random>

#include "gausshand/gestures/synthetic.h"
#include "gestures/test_util.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

const std::string kModelsDir = testing_support::ModelsDir();

RuleSet ShippedRules() {
  RuleSet rules;
  const Status s = LoadRules(kModelsDir + "/gestures/rules.json", &rules);
  EXPECT_TRUE(s.ok()) << s.message();
  return rules;
}

TEST(DynamicTest, MotionSymbols) {
  const double dt = 0.1, still = 0.06;
  EXPECT_EQ(MotionSymbol(Eigen::Vector3d(0.001, 0.002, 0), dt, still), 0);
  EXPECT_EQ(MotionSymbol(Eigen::Vector3d(0.02, 0.005, 0), dt, still), 1);   // right
  EXPECT_EQ(MotionSymbol(Eigen::Vector3d(-0.02, 0.005, 0), dt, still), 2);  // left
  EXPECT_EQ(MotionSymbol(Eigen::Vector3d(0, -0.02, 0.01), dt, still), 3);   // up
  EXPECT_EQ(MotionSymbol(Eigen::Vector3d(0, 0.02, 0.01), dt, still), 4);    // down
  EXPECT_EQ(MotionSymbol(Eigen::Vector3d(0, 0, -0.02), dt, still), 5);      // forward
  EXPECT_EQ(MotionSymbol(Eigen::Vector3d(0, 0, 0.02), dt, still), 6);       // backward
  EXPECT_STREQ(MotionSymbolName(5), "forward");
}

TEST(DynamicTest, SpotterFindsOneSegmentWithKnownSymbols) {
  DynamicSymbolOptions so;
  so.frames_per_symbol = 2;
  DynamicSpottingOptions sp;
  sp.pre_roll_symbols = 1;
  sp.end_rest_symbols = 2;
  sp.min_active_symbols = 2;
  DynamicGestureSpotter spotter(so, sp);
  // Shapes: 0 fist for 8 frames still, then 6 frames of fist->open moving right at 0.3 m/s,
  // then open still for 8 frames (30 fps).
  std::vector<int> shape;
  std::vector<Eigen::Vector3d> palm;
  Eigen::Vector3d p(0, 0, 0.5);
  for (int i = 0; i < 8; ++i) { shape.push_back(0); palm.push_back(p); }
  for (int i = 0; i < 6; ++i) {
    p.x() += 0.01;
    shape.push_back(i < 2 ? 0 : 1);
    palm.push_back(p);
  }
  for (int i = 0; i < 8; ++i) { shape.push_back(1); palm.push_back(p); }
  std::vector<DynamicSegment> segments;
  for (size_t i = 0; i < shape.size(); ++i) {
    DynamicSegment s;
    if (spotter.Push(static_cast<int>(i), i / 30.0, shape[i], palm[i], &s)) segments.push_back(s);
  }
  ASSERT_EQ(segments.size(), 1u);
  // Symbols (shape * 7 + motion): pre-roll fist-still, fist-right, open-right, open-right,
  // then two rests open-still.
  const std::vector<int> expected = {0, 1, 7 + 1, 7 + 1, 7, 7};
  EXPECT_EQ(segments[0].symbols, expected);
  EXPECT_EQ(segments[0].start_frame, 8);
}

TEST(DynamicTest, TrainedModelsRecognizeUnseenPerformancesAndRejectOthers) {
  const RuleSet rules = ShippedRules();
  RobotTrainingOptions o;
  o.train_per_command = 15;
  o.test_per_command = 8;
  DynamicGestureModelSet set;
  RobotTrainingReport report;
  const Status s = TrainRobotCommandModels(o, rules, &set, &report);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(report.tests, 40);
  EXPECT_GE(report.recognition_rate(), 0.9) << report.Table();
  // Open hand moving right without closing: not a command.
  const Skeleton skeleton(DefaultRightHandDefinition());
  std::vector<HandJoints> joints;
  std::vector<double> times;
  for (int i = 0; i < 60; ++i) {
    const double x = -0.1 + 0.2 * std::clamp((i - 15) / 20.0, 0.0, 1.0);
    joints.push_back(ComputeJoints(skeleton, MakeHandDofs(Eigen::Vector3d(x, 0.08, 0.45),
                                                          PalmTowardsCameraRotation(),
                                                          SyntheticPoseFingerDofs("open"))));
    times.push_back(i / 30.0);
  }
  EXPECT_TRUE(RecognizeDynamicStream(set, rules, joints, times, Handedness::kRight).empty());
}

TEST(DynamicTest, ShippedModelsRecognizeFreshPerformances) {
  const RuleSet rules = ShippedRules();
  DynamicGestureModelSet set;
  const Status s = LoadDynamicModels(kModelsDir + "/gestures/robot_hmms.json", &set);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(set.names, RobotCommandNames());
  int correct = 0, total = 0;
  for (size_t c = 0; c < set.names.size(); ++c) {
    for (int i = 0; i < 4; ++i) {
      PerformanceOptions po;
      po.seed = 777000 + static_cast<uint32_t>(10 * c + i);
      po.speed = 0.8 + 0.2 * i;
      po.hand_scale = 0.8 + 0.12 * i;
      po.handedness = i % 2 ? Handedness::kLeft : Handedness::kRight;
      const SyntheticPerformance p = MakeRobotCommandPerformance(set.names[c], po);
      const auto found = RecognizeDynamicStream(set, rules, p.joints, p.time_s, po.handedness);
      ++total;
      if (found.size() == 1 && found[0].name == set.names[c]) ++correct;
    }
  }
  EXPECT_GE(correct, total - 1) << correct << "/" << total;
}

TEST(DynamicTest, ModelFileRoundTripAndMalformed) {
  const RuleSet rules = ShippedRules();
  RobotTrainingOptions o;
  o.train_per_command = 3;
  o.test_per_command = 0;
  DynamicGestureModelSet set;
  ASSERT_TRUE(TrainRobotCommandModels(o, rules, &set, nullptr).ok());
  const std::string path = testing_util::TempPath("hmms.json");
  ASSERT_TRUE(SaveDynamicModels(path, set).ok());
  DynamicGestureModelSet back;
  const Status s = LoadDynamicModels(path, &back);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(back.names, set.names);
  EXPECT_EQ(back.symbols.shapes, set.symbols.shapes);
  EXPECT_EQ(back.spotting.end_rest_symbols, set.spotting.end_rest_symbols);
  ASSERT_EQ(back.models.size(), set.models.size());
  for (size_t i = 0; i < set.models.size(); ++i) {
    EXPECT_EQ(back.models[i].a(), set.models[i].a());
    EXPECT_EQ(back.models[i].b(), set.models[i].b());
  }
  EXPECT_EQ(back.garbage.b(), set.garbage.b());
  EXPECT_EQ(SerializeDynamicModels(back), SerializeDynamicModels(set));

  const std::string head = R"({"format": "gausshand.dynamic_gestures", "version": 1, )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"nope", "not valid JSON"},
      {R"({"format": "x", "version": 1})", "format"},
      {head + R"("models": []})", "models"},
      {head + R"("models": [{"pi": [1], "a": [[1]], "b": [[1]]}]})", "models[0].name"},
      {head + R"("models": [{"name": "m", "pi": [1], "a": [[1]], "b": [[1]]}]})",
       "models[0].b: must have 21 columns"},
      {head + R"("symbols": {"frames_per_symbol": "three"}, "models": []})",
       "symbols.frames_per_symbol"},
      {head + R"("spotting": {"end_rest_symbols": 0}, "models": []})", "spotting"},
      {head + R"("models": [{"name": "m", "pi": [1, 0], "a": [[1, 0]], "b": [[1]]}]})",
       "models[0]"},
  };
  for (const auto& [text, field] : cases) {
    DynamicGestureModelSet out = set;
    const Status e = ParseDynamicModels(text, "bad_hmms.json", &out);
    ASSERT_FALSE(e.ok()) << text;
    EXPECT_EQ(e.message().rfind("bad_hmms.json: ", 0), 0u) << e.message();
    EXPECT_NE(e.message().find(field), std::string::npos) << e.message();
    EXPECT_EQ(out.names, set.names);
  }
}

}  // namespace
}  // namespace gausshand

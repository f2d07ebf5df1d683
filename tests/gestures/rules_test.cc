#include "gausshand/gestures/rules.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "gausshand/core/file_util.h"
#include "gestures/test_util.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

const std::string kRulesPath = testing_support::ModelsDir() + "/gestures/rules.json";

std::set<std::string> ActiveGestures(const RuleSet& rules, const HandJoints& joints, Handedness h) {
  PoseFeatures f;
  EXPECT_TRUE(ComputePoseFeatures(joints, h, rules.feature_options, &f).ok());
  std::set<std::string> out;
  const auto scores = EvaluateRules(rules, f);
  for (size_t g = 0; g < scores.size(); ++g) {
    EXPECT_EQ(scores[g].active, scores[g].score > 0.5) << rules.gestures[g].name;
    if (scores[g].active) out.insert(rules.gestures[g].name);
  }
  return out;
}

TEST(RulesTest, ShippedRulesHaveTheRequiredGestures) {
  RuleSet rules;
  const Status s = LoadRules(kRulesPath, &rules);
  ASSERT_TRUE(s.ok()) << s.message();
  for (const char* name : {"open", "fist", "point", "v_sign", "pinch", "thumbs_up", "ok", "count_0",
                           "count_1", "count_2", "count_3", "count_4", "count_5"})
    EXPECT_GE(rules.Find(name), 0) << name;
}

TEST(RulesTest, TypicalPosesFireExactlyTheirGestures) {
  RuleSet rules;
  ASSERT_TRUE(LoadRules(kRulesPath, &rules).ok());
  const std::vector<std::pair<std::string, std::set<std::string>>> expected = {
      {"open", {"open", "count_5"}},       {"fist", {"fist", "count_0"}},
      {"point", {"point", "count_1"}},     {"v_sign", {"v_sign", "count_2"}},
      {"three", {"count_3"}},              {"four", {"count_4"}},
      {"pinch", {"pinch", "count_0"}},     {"thumbs_up", {"thumbs_up", "count_1"}},
      {"ok", {"ok", "count_3"}}};
  for (Handedness h : {Handedness::kRight, Handedness::kLeft}) {
    for (double scale : {0.8, 1.0, 1.2}) {
      for (const auto& [pose, gestures] : expected) {
        EXPECT_EQ(ActiveGestures(rules, testing_util::PoseJoints(pose, h, scale), h), gestures)
            << pose << " " << HandednessName(h) << " scale " << scale;
      }
    }
  }
}

TEST(RulesTest, RoundTrip) {
  RuleSet rules;
  ASSERT_TRUE(LoadRules(kRulesPath, &rules).ok());
  rules.feature_options.extended_threshold = 0.55;
  const std::string path = testing_util::TempPath("rules_roundtrip.json");
  ASSERT_TRUE(SaveRules(path, rules).ok());
  RuleSet back;
  const Status s = LoadRules(path, &back);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(back.gestures.size(), rules.gestures.size());
  EXPECT_EQ(back.feature_options.extended_threshold, 0.55);
  for (size_t g = 0; g < rules.gestures.size(); ++g) {
    EXPECT_EQ(back.gestures[g].name, rules.gestures[g].name);
    EXPECT_EQ(back.gestures[g].description, rules.gestures[g].description);
    EXPECT_EQ(back.gestures[g].group, rules.gestures[g].group);
    ASSERT_EQ(back.gestures[g].all.size(), rules.gestures[g].all.size());
    for (size_t k = 0; k < rules.gestures[g].all.size(); ++k) {
      const auto& a = rules.gestures[g].all[k];
      const auto& b = back.gestures[g].all[k];
      EXPECT_EQ(a.feature, b.feature);
      EXPECT_EQ(a.feature_index, b.feature_index);
      EXPECT_EQ(a.op, b.op);
      EXPECT_EQ(a.value, b.value);
      EXPECT_EQ(a.softness, b.softness);
    }
  }
  EXPECT_EQ(SerializeRules(back), SerializeRules(rules));
}

TEST(RulesTest, AUserGestureNeedsNoRecompile) {
  const std::string text = R"({"format": "gausshand.gesture_rules", "version": 1,
    "gestures": [{"name": "rock", "all": [
      {"feature": "extension.index", "op": ">", "value": 0.6},
      {"feature": "extension.little", "op": ">", "value": 0.6},
      {"feature": "extension.middle", "op": "<", "value": 0.35},
      {"feature": "extension.ring", "op": "<=", "value": 0.35}]}]})";
  RuleSet rules;
  ASSERT_TRUE(ParseRules(text, "user.json", &rules).ok());
  FingerDofs fingers = SyntheticPoseFingerDofs("fist");
  fingers.segment<4>(4) = SyntheticPoseFingerDofs("open").segment<4>(4);    // index
  fingers.segment<4>(16) = SyntheticPoseFingerDofs("open").segment<4>(16);  // little
  const HandJoints j = ComputeJoints(Skeleton(DefaultRightHandDefinition()),
      MakeHandDofs(Eigen::Vector3d(0, 0, 0.4), PalmTowardsCameraRotation(), fingers));
  EXPECT_EQ(ActiveGestures(rules, j, Handedness::kRight), std::set<std::string>{"rock"});
  EXPECT_TRUE(ActiveGestures(rules, testing_util::PoseJoints("open", Handedness::kRight),
                             Handedness::kRight).empty());
}

TEST(RulesTest, MalformedInputNamesFileAndField) {
  const std::string head = R"({"format": "gausshand.gesture_rules", "version": 1, "gestures": [)";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{not json", "not valid JSON"},
      {R"({"format": "other", "version": 1, "gestures": []})", "format"},
      {R"({"format": "gausshand.gesture_rules", "version": 2, "gestures": []})", "version"},
      {R"({"format": "gausshand.gesture_rules", "version": 1})", "gestures"},
      {head + R"({"name": "a", "all": [{"feature": "extension.pinky", "op": ">", "value": 1}]}]})",
       "gestures[0].all[0].feature: unknown feature 'extension.pinky'"},
      {head + R"({"name": "a", "all": [{"feature": "openness", "op": ">", "value": "high"}]}]})",
       "gestures[0].all[0].value: must be a number"},
      {head + R"({"name": "a", "all": [{"feature": "openness", "op": "~", "value": 1}]}]})",
       "gestures[0].all[0].op"},
      {head + R"({"name": "a", "all": [{"feature": "openness", "op": ">"}]}]})",
       "gestures[0].all[0].value: missing"},
      {head + R"({"name": "a", "all": [{"feature": "openness", "op": ">", "value": 1e999}]}]})",
       ""},
      {head + R"({"name": "a", "all": [{"feature": "openness", "op": ">", "value": 1,
                  "softness": 0}]}]})", "gestures[0].all[0].softness"},
      {head + R"({"name": "a", "all": [{"feature": "openness", "op": ">", "value": 1,
                  "weight": 2}]}]})", "gestures[0].all[0].weight: unknown field"},
      {head + R"({"name": "a", "all": []}]})", "gestures[0].all"},
      {head + R"({"all": [{"feature": "openness", "op": ">", "value": 1}]}]})", "gestures[0].name"},
      {head + R"({"name": "a", "group": 3, "all": [{"feature": "openness", "op": ">", "value": 1}]}]})",
       "gestures[0].group: must be a string"},
      {head + R"({"name": "a", "priority": 3, "all": [{"feature": "openness", "op": ">", "value": 1}]}]})",
       "gestures[0].priority: unknown field"},
      {head + R"({"name": "a", "all": [{"feature": "openness", "op": ">", "value": 1}]},
                 {"name": "a", "all": [{"feature": "openness", "op": ">", "value": 1}]}]})",
       "gestures[1].name: duplicate gesture 'a'"},
      {R"({"format": "gausshand.gesture_rules", "version": 1, "feature_options":
          {"extended_threshold": 2}, "gestures": []})", "feature_options"},
      {R"({"format": "gausshand.gesture_rules", "version": 1, "feature_options":
          {"bogus": 2}, "gestures": []})", "feature_options.bogus: unknown option"},
  };
  for (const auto& [text, field] : cases) {
    RuleSet rules;
    rules.gestures.push_back({"kept", "", {}, ""});
    const Status s = ParseRules(text, "bad_rules.json", &rules);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_EQ(s.message().rfind("bad_rules.json: ", 0), 0u) << s.message();
    EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
    EXPECT_EQ(rules.gestures.size(), 1u) << "output touched on error";
  }
  RuleSet rules;
  const Status missing = LoadRules("/nonexistent/rules.json", &rules);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("/nonexistent/rules.json"), std::string::npos);
}

TEST(RulesTest, ResolveRejectsUnknownFeatures) {
  RuleSet rules;
  GestureRule r;
  r.name = "x";
  r.all.push_back({"extension.index", -1, CompareOp::kGreater, 0.5, 0.05});
  rules.gestures.push_back(r);
  ASSERT_TRUE(ResolveRules(&rules).ok());
  EXPECT_EQ(rules.gestures[0].all[0].feature_index, FeatureIndex("extension.index"));
  rules.gestures[0].all[0].feature = "nope";
  EXPECT_FALSE(ResolveRules(&rules).ok());
}

TEST(RulesTest, ScoreIsMinimumOfPredicateScores) {
  PoseFeatures f;
  f.values.assign(FeatureNames().size(), 0.0);
  f.values[FeatureIndex("openness")] = 0.7;
  f.values[FeatureIndex("extended_count")] = 3;
  GestureRule r;
  r.all.push_back({"openness", FeatureIndex("openness"), CompareOp::kGreater, 0.6, 0.1});
  RuleScore s = EvaluateRule(r, f);
  EXPECT_TRUE(s.active);
  EXPECT_NEAR(s.score, 1.0, 1e-12);  // margin 0.1 = softness -> 0.5 + 0.5
  r.all.push_back({"openness", FeatureIndex("openness"), CompareOp::kLess, 0.72, 0.1});
  s = EvaluateRule(r, f);
  EXPECT_TRUE(s.active);
  EXPECT_NEAR(s.score, 0.6, 1e-12);  // margin 0.02 -> 0.5 + 0.1
  r.all.push_back({"extended_count", FeatureIndex("extended_count"), CompareOp::kEqual, 2, 0.5});
  s = EvaluateRule(r, f);
  EXPECT_FALSE(s.active);
  EXPECT_LE(s.score, 0.5);
}

}  // namespace
}  // namespace gausshand

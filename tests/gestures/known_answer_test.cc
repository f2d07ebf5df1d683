// Known answers for every shipped static gesture (open, fist, point, v_sign, pinch,
// thumbs_up, ok, count_0 .. count_5) with the shipped rules:
//  - ground-truth poses of the synth `gestures` motion (the generator that labels the
//    evaluation sequences): every labelled frame of two seeds, right and left hands, hand
//    scales 0.8 / 1.0 / 1.2, fires exactly the expected gestures;
//  - poses that look like the named gesture but are not it (thumbs down or sideways, a V
//    with the fingers together, a V with the thumb out, pointing with the thumb out) do
//    not fire it;
//  - tracked poses (tests/gestures/data/tracked_gestures.jsonl: frames of `gausshand track`
//    on the synthetic gestures motion whose fingertips were within 10 mm of the ground
//    truth) fire the labelled gesture and no other gesture of its family.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "gausshand/core/rotation.h"
#include "gausshand/gestures/rules.h"
#include "gausshand/synth/motion.h"
#include "gestures/test_util.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

const std::string kRulesPath = testing_support::ModelsDir() + "/gestures/rules.json";

std::set<std::string> Active(const RuleSet& rules, const HandJoints& joints, Handedness h) {
  PoseFeatures f;
  const Status s = ComputePoseFeatures(joints, h, rules.feature_options, &f);
  EXPECT_TRUE(s.ok()) << s.message();
  std::set<std::string> out;
  const auto scores = EvaluateRules(rules, f);
  for (size_t g = 0; g < scores.size(); ++g)
    if (scores[g].active) out.insert(rules.gestures[g].name);
  return out;
}

// What each labelled gesture of the synth motion fires: itself and its finger count (the
// two families overlap by design: a fist shows 0 fingers, a V two).
const std::map<std::string, std::set<std::string>>& Expected() {
  static const std::map<std::string, std::set<std::string>> e = {
      {"open", {"open", "count_5"}},       {"fist", {"fist", "count_0"}},
      {"point", {"point", "count_1"}},     {"v_sign", {"v_sign", "count_2"}},
      {"pinch", {"pinch", "count_0"}},     {"thumbs_up", {"thumbs_up", "count_1"}},
      {"ok", {"ok", "count_3"}},           {"count_0", {"count_0", "fist"}},
      {"count_1", {"count_1", "point"}},   {"count_2", {"count_2"}},  // fingers together: no V
      {"count_3", {"count_3"}},            {"count_4", {"count_4"}},
      {"count_5", {"count_5", "open"}}};
  return e;
}

bool IsCount(const std::string& name) { return name.rfind("count_", 0) == 0; }

TEST(KnownAnswerTest, EveryLabelledFrameOfTheSynthGesturesMotion) {
  RuleSet rules;
  ASSERT_TRUE(LoadRules(kRulesPath, &rules).ok());
  for (Handedness h : {Handedness::kRight, Handedness::kLeft}) {
    for (double scale : {0.8, 1.0, 1.2}) {
      for (uint64_t seed : {1u, 2u}) {
        SkeletonDefinition def = ScaleDefinition(DefaultRightHandDefinition(), scale);
        if (h == Handedness::kLeft) def = MirrorDefinition(def);
        const Skeleton skeleton(def);
        MotionOptions mo;
        mo.motion = "gestures";
        mo.seed = seed;
        MotionGenerator motion;
        ASSERT_TRUE(MotionGenerator::Create(skeleton, mo, &motion).ok());
        std::map<std::string, int> frames, wrong;
        for (int i = 0; i < 900; ++i) {
          const MotionSample s = motion.Sample(i);
          ASSERT_TRUE(s.gesture.has_value());
          if (s.gesture->empty()) continue;
          ++frames[*s.gesture];
          const std::set<std::string> got = Active(rules, ComputeJoints(skeleton, s.dofs), h);
          if (got != Expected().at(*s.gesture)) {
            if (wrong[*s.gesture]++ == 0) {
              std::string list;
              for (const auto& g : got) list += g + " ";
              ADD_FAILURE() << *s.gesture << " (" << HandednessName(h) << ", scale " << scale
                            << ", seed " << seed << ", frame " << i << ") fires: " << list;
            }
          }
        }
        EXPECT_EQ(frames.size(), Expected().size()) << "every gesture is held";
      }
    }
  }
}

TEST(KnownAnswerTest, LookAlikesDoNotFire) {
  RuleSet rules;
  ASSERT_TRUE(LoadRules(kRulesPath, &rules).ok());
  for (Handedness h : {Handedness::kRight, Handedness::kLeft}) {
    // Thumbs up rolled the other way (thumb down) or not rolled (thumb sideways).
    for (double roll : {1.3 - 3.14159265358979, 0.0, 0.5 * 1.3 - 3.14159265358979 / 2}) {
      const auto got = Active(rules, testing_util::PoseJoints("thumbs_up", h, 1.0, roll), h);
      EXPECT_EQ(got.count("thumbs_up"), 0u) << "roll " << roll << " " << HandednessName(h);
      EXPECT_EQ(got.count("count_1"), 1u) << "still one finger (the thumb) out";
    }
    const Skeleton skeleton(h == Handedness::kRight ? DefaultRightHandDefinition()
                                                    : MirrorDefinition(DefaultRightHandDefinition()));
    auto joints = [&](FingerDofs fingers) {
      Eigen::Vector3d r = PalmTowardsCameraRotation();
      if (h == Handedness::kLeft) r = Eigen::Vector3d(r.x(), -r.y(), -r.z());
      return ComputeJoints(skeleton, MakeHandDofs(Eigen::Vector3d(0, 0.08, 0.45), r, fingers));
    };
    const FingerDofs open = SyntheticPoseFingerDofs("open");
    // A V with the index and middle side by side: two fingers, not a V.
    FingerDofs together = SyntheticPoseFingerDofs("v_sign");
    together[5] = 0.0;  // index MCP abduction
    together[9] = 0.0;  // middle MCP abduction
    EXPECT_EQ(Active(rules, joints(together), h), (std::set<std::string>{"count_2"}))
        << HandednessName(h);
    // A V with the thumb out: three fingers.
    FingerDofs three = SyntheticPoseFingerDofs("v_sign");
    three.head<4>() = open.head<4>();
    EXPECT_EQ(Active(rules, joints(three), h), (std::set<std::string>{"count_3"}))
        << HandednessName(h);
    // Pointing with the thumb out ("L"): two fingers, not a point.
    FingerDofs l_shape = SyntheticPoseFingerDofs("point");
    l_shape.head<4>() = open.head<4>();
    EXPECT_EQ(Active(rules, joints(l_shape), h), (std::set<std::string>{"count_2"}))
        << HandednessName(h);
  }
}

TEST(KnownAnswerTest, TrackedPosesFireTheLabelledGesture) {
  const std::string path =
      testing_support::SourceDir() + "/tests/gestures/data" + "/tracked_gestures.jsonl";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  RuleSet rules;
  ASSERT_TRUE(LoadRules(kRulesPath, &rules).ok());
  std::map<std::string, int> frames, wrong;
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const std::string label = j.at("gesture").get<std::string>();
    HandJoints joints;
    for (int k = 0; k < kNumJoints; ++k)
      for (int a = 0; a < 3; ++a) joints.positions[k][a] = j.at("joints").at(k).at(a).get<double>();
    const Handedness h = j.at("handedness") == "left" ? Handedness::kLeft : Handedness::kRight;
    ++frames[label];
    const std::set<std::string> got = Active(rules, joints, h);
    // The labelled gesture, and no other gesture of its family (named or count).
    bool ok = got.count(label) == 1;
    for (const std::string& g : got) ok = ok && (g == label || IsCount(g) != IsCount(label));
    if (!ok && wrong[label]++ == 0) {
      std::string list;
      for (const auto& g : got) list += g + " ";
      ADD_FAILURE() << label << " (" << j.at("source").get<std::string>() << " frame "
                    << j.at("frame").get<int>() << ") fires: " << list;
    }
  }
  for (const auto& [label, n] : frames) {
    EXPECT_GE(n, 5) << label;
    EXPECT_EQ(wrong[label], 0) << label << ": " << wrong[label] << " of " << n << " frames";
  }
  // Every shipped static gesture has tracked frames.
  EXPECT_EQ(frames.size(), 13u);
}

}  // namespace
}  // namespace gausshand

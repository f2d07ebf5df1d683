// Gestures and events in poses.jsonl (docs/sequences.md "poses.jsonl"): per hand
// "gestures": [{"name", "score", "active"}], per frame "events": [{"type", "name", "hand"}]
// plus the optional event "score". Round trip, malformed input naming the file, line and
// field, and (when the CLI is built) `gausshand gestures` end to end on a synthetic
// sequence: the annotated file agrees with itself (events <-> active states, scores in
// range) and spots the held gestures in order.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "gausshand/gestures/rules.h"
#include "gausshand/gestures/spotting.h"
#include "gausshand/gestures/synthetic.h"
#include "gausshand/io/poses.h"
#include "gestures/test_util.h"
#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

bool IsCount(const std::string& name) { return name.rfind("count_", 0) == 0; }

PoseRecord RecordWithGestures(int frame) {
  PoseRecord r;
  r.frame = frame;
  r.time_s = frame / 30.0;
  TrackedHand hand;
  hand.id = 2;
  const HandJoints j = testing_util::PoseJoints("open", Handedness::kRight);
  for (int k = 0; k < kNumJoints; ++k) hand.joints[k] = j.positions[k];
  hand.gestures = {{"open", 0.875, true}, {"fist", 0.0, false}, {"pinch", 0.25, false}};
  r.hands.push_back(hand);
  r.events.push_back({"gesture_start", "open", 2, 0.2916666666666667});
  r.events.push_back({"trajectory_gesture", "circle", 2, 0.81});
  r.events.push_back({"gesture_end", "fist", 2, std::nullopt});  // score is optional
  return r;
}

TEST(PosesGesturesTest, RoundTripKeepsGesturesEventsAndScores) {
  const PoseRecord r = RecordWithGestures(4);
  std::string line;
  ASSERT_TRUE(FormatPoseRecord(r, &line).ok());
  EXPECT_NE(line.find(R"("gestures":[{"name":"open","score":0.875,"active":true})"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find(R"({"type":"gesture_end","name":"fist","hand":2})"), std::string::npos)
      << "an event without a score is written without one: " << line;
  PoseRecord back;
  const Status s = ParsePoseRecord(line, "poses.jsonl:5", &back);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(back.hands.size(), 1u);
  ASSERT_EQ(back.hands[0].gestures.size(), r.hands[0].gestures.size());
  for (size_t g = 0; g < r.hands[0].gestures.size(); ++g) {
    EXPECT_EQ(back.hands[0].gestures[g].name, r.hands[0].gestures[g].name);
    EXPECT_EQ(back.hands[0].gestures[g].score, r.hands[0].gestures[g].score);
    EXPECT_EQ(back.hands[0].gestures[g].active, r.hands[0].gestures[g].active);
  }
  ASSERT_EQ(back.events.size(), r.events.size());
  for (size_t e = 0; e < r.events.size(); ++e) {
    EXPECT_EQ(back.events[e].type, r.events[e].type);
    EXPECT_EQ(back.events[e].name, r.events[e].name);
    EXPECT_EQ(back.events[e].hand, r.events[e].hand);
    EXPECT_EQ(back.events[e].score, r.events[e].score);
  }
  std::string again;
  ASSERT_TRUE(FormatPoseRecord(back, &again).ok());
  EXPECT_EQ(again, line);
}

TEST(PosesGesturesTest, NonFiniteEventScoreIsNotWritten) {
  PoseRecord r = RecordWithGestures(0);
  r.events[1].score = std::nan("");
  std::string line;
  const Status s = FormatPoseRecord(r, &line);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("events.score"), std::string::npos) << s.message();
}

TEST(PosesGesturesTest, MalformedGestureFieldsNameFileLineAndField) {
  std::string joints;
  for (int k = 0; k < kNumJoints; ++k) joints += std::string(k ? "," : "") + "[0, 0, 0.5]";
  auto hand = [&](const std::string& extra) {
    return R"({"frame": 3, "hands": [{"joints": [)" + joints + "]" + extra + "}]";
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {hand(R"(, "gestures": {"open": 1})") + "}", "hands[0].gestures: must be an array"},
      {hand(R"(, "gestures": ["open"])") + "}", "hands[0].gestures[0]: must be an object"},
      {hand(R"(, "gestures": [{"score": 0.5}])") + "}", "hands[0].gestures[0].name"},
      {hand(R"(, "gestures": [{"name": "open", "score": "high"}])") + "}",
       "hands[0].gestures[0].score"},
      {hand(R"(, "gestures": [{"name": "open", "score": null}])") + "}",
       "hands[0].gestures[0].score"},
      {hand(R"(, "gestures": [{"name": "open", "active": 1}])") + "}",
       "hands[0].gestures[0].active: must be true or false"},
      {hand("") + R"(, "events": {"type": "gesture_start"}})", "events: must be an array"},
      {hand("") + R"(, "events": [{"name": "open"}]})", "events[0].type"},
      {hand("") + R"(, "events": [{"type": "gesture_start", "hand": 1.5}]})", "events[0].hand"},
      {hand("") + R"(, "events": [{"type": "gesture_start", "name": "open", "score": "x"}]})",
       "events[0].score"},
      {hand("") + R"(, "events": [{"type": "gesture_start", "score": [0.5]}]})",
       "events[0].score"},
  };
  for (const auto& [line, field] : cases) {
    PoseRecord r = RecordWithGestures(9);
    const Status s = ParsePoseRecord(line, "bad_poses.jsonl:7", &r);
    ASSERT_FALSE(s.ok()) << line;
    EXPECT_EQ(s.message().rfind("bad_poses.jsonl:7", 0), 0u) << s.message();
    EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
    EXPECT_EQ(r.frame, 9) << "output touched on error";
    EXPECT_EQ(r.events.size(), 3u) << "output touched on error";
  }
}

std::string RunCli(const std::string& args, int* exit_code) {
  std::string out;
  *exit_code = testing_support::RunCommand(testing_support::CliPath() + " " + args, &out);
  return out;
}

TEST(PosesGesturesTest, GesturesCommandAnnotatesPosesExactly) {
  if (testing_support::CliPath().empty()) GTEST_SKIP() << "the gausshand program is not built";
  // Six poses held 60 frames each with 12-frame transitions, DOF and joint jitter.
  const std::vector<std::string> held = {"open", "fist", "point", "v_sign", "pinch", "ok"};
  PerformanceOptions po;
  po.seed = 11;
  std::vector<HandJoints> joints;
  std::vector<std::string> labels;
  MakeStaticGestureSequence(held, 60, 12, po, &joints, &labels);
  std::vector<PoseRecord> records;
  for (size_t i = 0; i < joints.size(); ++i) {
    PoseRecord r;
    r.frame = static_cast<int>(i);
    r.time_s = i / 30.0;
    TrackedHand h;
    h.id = 5;
    for (int k = 0; k < kNumJoints; ++k) h.joints[k] = joints[i].positions[k];
    r.hands.push_back(h);
    records.push_back(r);
  }
  const std::filesystem::path dir = testing_util::TempPath("poses_cli");
  std::filesystem::create_directories(dir);
  const std::string in = (dir / "poses.jsonl").string(), out = (dir / "annotated.jsonl").string();
  std::filesystem::remove(out);
  ASSERT_TRUE(WritePosesJsonl(in, records).ok());
  int code = -1;
  const std::string log = RunCli("gestures " + in + " --out " + out +
                                     " --templates none --hmms none --quiet", &code);
  ASSERT_EQ(code, 0) << log;
  std::vector<PoseRecord> annotated;
  const Status s = ReadPosesJsonl(out, &annotated);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(annotated.size(), records.size());

  RuleSet rules;
  ASSERT_TRUE(LoadRules(testing_support::ModelsDir() + "/gestures/rules.json", &rules).ok());
  const SpottingFilterOptions filter;  // the CLI's defaults
  std::vector<bool> active(rules.gestures.size(), false);
  std::vector<std::string> started;
  for (const PoseRecord& r : annotated) {
    ASSERT_EQ(r.hands.size(), 1u);
    const TrackedHand& h = r.hands[0];
    EXPECT_EQ(h.id, 5);
    ASSERT_EQ(h.gestures.size(), rules.gestures.size()) << "frame " << r.frame;
    std::set<std::string> starts, ends;
    for (const GestureEvent& e : r.events) {
      EXPECT_EQ(e.hand, 5);
      ASSERT_TRUE(e.score.has_value()) << e.type << " " << e.name;
      if (e.type == "gesture_start") {
        starts.insert(e.name);
        started.push_back(e.name);
        EXPECT_GT(*e.score, filter.on_threshold);
      } else if (e.type == "gesture_end") {
        ends.insert(e.name);
      } else {
        ADD_FAILURE() << "unexpected event type " << e.type;
      }
    }
    // An end's score fell below `off`, unless a gesture of its group started in that frame
    // (the shipped rules group the named gestures and the counts) or it is the last frame.
    for (const GestureEvent& e : r.events) {
      if (e.type != "gesture_end" || r.frame + 1 == static_cast<int>(annotated.size())) continue;
      bool forced = false;
      for (const std::string& s : starts) forced = forced || IsCount(s) == IsCount(e.name);
      if (!forced) {
        EXPECT_LT(*e.score, filter.off_threshold) << e.name << " frame " << r.frame;
      } else {
        EXPECT_LE(*e.score, 1.0);
      }
    }
    for (size_t g = 0; g < rules.gestures.size(); ++g) {
      const GestureScore& gs = h.gestures[g];
      EXPECT_EQ(gs.name, rules.gestures[g].name);
      EXPECT_GE(gs.score, 0.0);
      EXPECT_LE(gs.score, 1.0);
      if (gs.active) {
        EXPECT_GE(gs.score, filter.off_threshold) << gs.name << " frame " << r.frame;
      }
      const bool last = r.frame + 1 == static_cast<int>(annotated.size());
      // A start event exactly where the state turns on, an end exactly where it turns off
      // (the last frame also ends every open gesture).
      EXPECT_EQ(starts.count(gs.name) == 1, gs.active && !active[g]) << gs.name << " " << r.frame;
      if (!last) {
        EXPECT_EQ(ends.count(gs.name) == 1, !gs.active && active[g]) << gs.name;
      } else {
        EXPECT_EQ(ends.count(gs.name) == 1, gs.active) << gs.name;
      }
      active[g] = gs.active;
    }
  }
  // Every held named gesture started, in the order held (count_* gestures interleave).
  std::vector<std::string> named;
  for (const std::string& n : started)
    if (n.rfind("count_", 0) != 0) named.push_back(n);
  EXPECT_EQ(named, held);
}

}  // namespace
}  // namespace gausshand

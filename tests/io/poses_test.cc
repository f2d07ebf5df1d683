#include "gausshand/io/poses.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "io_test_util.h"

namespace gausshand {
namespace {

PoseRecord MakeRecord(int frame) {
  PoseRecord r;
  r.frame = frame;
  r.time_s = frame / 30.0;
  TrackedHand hand;
  hand.id = 3;
  hand.handedness = frame % 2 ? "left" : "right";
  hand.tracked = frame != 2;
  hand.confidence = 0.93;
  for (int d = 0; d < kNumDofs; ++d) hand.dofs[d] = 0.01 * d * (frame + 1);
  for (int k = 0; k < kNumJoints; ++k) {
    hand.joints[k] = Eigen::Vector3d(0.001 * k, -0.1 + 0.003 * k, 0.45 + 1e-5 * frame);
    hand.joint_rotations[k] = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d(1, 2, 3).normalized()));
    hand.joint_radii[k] = 0.004 + 0.0001 * k;
  }
  hand.gestures = {{"open", 0.97, true}, {"fist", 0.1, false}};
  if (frame != 0) hand.confidence_cues = {{"similarity", 0.61}, {"has_previous", 1.0}, {"motion_mm", 3.25 + frame}};
  r.hands.push_back(hand);
  if (frame == 1) r.events.push_back({"gesture_start", "open", 3, 0.62});
  if (frame == 1) r.events.push_back({"gesture_end", "fist", 3, std::nullopt});
  r.timing_ms = {{"total", 2.1}, {"optimizer", 1.25}};
  return r;
}

void ExpectSame(const PoseRecord& a, const PoseRecord& b) {
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.time_s, b.time_s);
  ASSERT_EQ(a.hands.size(), b.hands.size());
  for (size_t h = 0; h < a.hands.size(); ++h) {
    const TrackedHand& x = a.hands[h];
    const TrackedHand& y = b.hands[h];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.handedness, y.handedness);
    EXPECT_EQ(x.tracked, y.tracked);
    EXPECT_EQ(x.confidence, y.confidence);
    EXPECT_EQ(x.confidence_cues, y.confidence_cues);
    EXPECT_EQ(x.dofs, y.dofs);
    for (int k = 0; k < kNumJoints; ++k) {
      EXPECT_EQ(x.joints[k], y.joints[k]);
      EXPECT_NEAR(x.joint_rotations[k].angularDistance(y.joint_rotations[k]), 0.0, 1e-12);
      EXPECT_EQ(x.joint_radii[k], y.joint_radii[k]);
    }
    ASSERT_EQ(x.gestures.size(), y.gestures.size());
    for (size_t g = 0; g < x.gestures.size(); ++g) {
      EXPECT_EQ(x.gestures[g].name, y.gestures[g].name);
      EXPECT_EQ(x.gestures[g].score, y.gestures[g].score);
      EXPECT_EQ(x.gestures[g].active, y.gestures[g].active);
    }
  }
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t e = 0; e < a.events.size(); ++e) {
    EXPECT_EQ(a.events[e].type, b.events[e].type);
    EXPECT_EQ(a.events[e].name, b.events[e].name);
    EXPECT_EQ(a.events[e].hand, b.events[e].hand);
    EXPECT_EQ(a.events[e].score, b.events[e].score);
  }
  EXPECT_EQ(a.timing_ms, b.timing_ms);
}

TEST(Poses, StreamingRoundTrip) {
  TempFolder tmp;
  const std::string path = tmp / "poses.jsonl";
  std::vector<PoseRecord> records;
  {
    PosesWriter writer;
    ASSERT_TRUE(writer.Open(path).ok());
    for (int i = 0; i < 4; ++i) {
      records.push_back(MakeRecord(i));
      if (i == 3) records.back().hands.clear();  // no hand: "hands": []
      ASSERT_TRUE(writer.Append(records.back()).ok());
      EXPECT_FALSE(std::filesystem::exists(path));  // only the temporary until Close()
    }
    EXPECT_FALSE(writer.Append(MakeRecord(2)).ok());  // frames must increase
    ASSERT_TRUE(writer.Close().ok());
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::vector<PoseRecord> back;
  const Status s = ReadPosesJsonl(path, &back);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(back.size(), records.size());
  for (size_t i = 0; i < records.size(); ++i) ExpectSame(back[i], records[i]);
  // One JSON object per line with the keys of docs/sequences.md, "poses.jsonl".
  const std::string text = ReadText(path);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);
  for (const char* key : {"\"frame\"", "\"time_s\"", "\"hands\"", "\"joint_rotations\"", "\"joint_radii\"",
                          "\"gestures\"", "\"events\"", "\"timing_ms\"", "\"confidence\"", "\"tracked\""})
    EXPECT_NE(text.find(key), std::string::npos) << key;
}

TEST(Poses, UnclosedWriterLeavesOldFileAlone) {
  TempFolder tmp;
  const std::string path = tmp / "poses.jsonl";
  ASSERT_TRUE(WritePosesJsonl(path, {MakeRecord(0)}).ok());
  const std::string before = ReadText(path);
  {
    PosesWriter writer;
    ASSERT_TRUE(writer.Open(path).ok());
    ASSERT_TRUE(writer.Append(MakeRecord(0)).ok());
    ASSERT_TRUE(writer.Append(MakeRecord(1)).ok());
  }  // destroyed without Close(): an interrupted run
  EXPECT_EQ(ReadText(path), before);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(Poses, WriterRejectsNan) {
  TempFolder tmp;
  PosesWriter writer;
  ASSERT_TRUE(writer.Open(tmp / "p.jsonl").ok());
  PoseRecord r = MakeRecord(0);
  r.hands[0].joints[7].x() = std::nan("");
  ExpectErrorMentions(writer.Append(r), {"p.jsonl", "joints[7]", "finite"});
}

TEST(Poses, MinimalLineUsesDefaults) {
  PoseRecord r;
  std::string line = R"({"frame": 5, "hands": [{"joints": [)";
  for (int k = 0; k < kNumJoints; ++k) line += std::string(k ? "," : "") + "[0, 0, 0.5]";
  line += "]}]}";
  const Status s = ParsePoseRecord(line, "x:1", &r);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(r.frame, 5);
  ASSERT_EQ(r.hands.size(), 1u);
  EXPECT_TRUE(r.hands[0].tracked);
  EXPECT_EQ(r.hands[0].handedness, "right");
  EXPECT_EQ(r.hands[0].joints[25].z(), 0.5);
}

TEST(Poses, MalformedLinesNameLineAndField) {
  TempFolder tmp;
  const std::string path = tmp / "poses.jsonl";
  std::string good;
  ASSERT_TRUE(FormatPoseRecord(MakeRecord(0), &good).ok());
  std::string second;
  ASSERT_TRUE(FormatPoseRecord(MakeRecord(1), &second).ok());
  std::vector<PoseRecord> records;
  auto check = [&](const std::string& from, const std::string& to, const std::vector<std::string>& parts) {
    std::string bad = second;
    const size_t pos = bad.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    bad.replace(pos, from.size(), to);
    WriteText(path, good + "\n" + bad + "\n");
    std::vector<std::string> all = {path + ":2"};
    all.insert(all.end(), parts.begin(), parts.end());
    ExpectErrorMentions(ReadPosesJsonl(path, &records), all);
  };
  check("\"joints\":[[", "\"joints\":[[0,0,0],[", {"hands[0].joints", "must have 26 entries"});
  check("\"frame\":1", "\"frame\":0", {"frame", "greater"});
  check("\"frame\":1,", "", {"frame", "missing"});
  check("\"hands\":[", "\"hands\":3,\"x\":[", {"hands", "must be an array"});
  check("\"tracked\":true", "\"tracked\":1", {"hands[0].tracked"});
  check("\"confidence\":0.93", "\"confidence\":NaN", {"invalid JSON"});
  check("\"dofs\":[", "\"dofs\":[1,", {"hands[0].dofs", "26 entries"});
  check("\"joint_rotations\":[[", "\"joint_rotations\":[[2,", {"hands[0].joint_rotations[0]"});
  check("\"handedness\":\"left\"", "\"handedness\":\"both\"", {"hands[0].handedness"});
  check("\"total\":2.1", "\"total\":\"fast\"", {"timing_ms.total"});
  check("\"similarity\":0.61", "\"similarity\":\"high\"", {"hands[0].confidence_cues.similarity"});
  check("\"confidence_cues\":{", "\"confidence_cues\":3,\"x\":{", {"hands[0].confidence_cues", "must be an object"});
  WriteText(path, good.substr(0, good.size() / 2) + "\n");
  ExpectErrorMentions(ReadPosesJsonl(path, &records), {path + ":1", "invalid JSON"});
  ExpectErrorMentions(ReadPosesJsonl(tmp / "missing.jsonl", &records), {"missing.jsonl", "not found"});
}

TEST(TrackSummary, RoundTripAndStatistics) {
  TempFolder tmp;
  const TrackSummary s = SummarizeFrameTimes({4.0, 2.0, 10.0, 4.0});
  EXPECT_EQ(s.frames, 4);
  EXPECT_DOUBLE_EQ(s.mean_ms_per_frame, 5.0);
  EXPECT_DOUBLE_EQ(s.median_ms_per_frame, 4.0);
  EXPECT_DOUBLE_EQ(s.fps, 200.0);
  ASSERT_TRUE(WriteTrackSummary(tmp / "summary.json", s).ok());
  TrackSummary back;
  ASSERT_TRUE(ReadTrackSummary(tmp / "summary.json", &back).ok());
  EXPECT_EQ(back.frames, 4);
  EXPECT_EQ(back.fps, 200.0);
  EXPECT_EQ(back.mean_ms_per_frame, 5.0);
  EXPECT_EQ(back.median_ms_per_frame, 4.0);
  WriteText(tmp / "summary.json", R"({"frames": 4, "fps": 1})");
  ExpectErrorMentions(ReadTrackSummary(tmp / "summary.json", &back), {"summary.json", "mean_ms_per_frame", "missing"});
}

}  // namespace
}  // namespace gausshand

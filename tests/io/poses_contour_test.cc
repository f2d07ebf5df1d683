// poses.jsonl hands without a skeleton (the classical contour mode: "skeleton": false,
// "palm", "fingertips"; ../shared/FORMATS.md "Tracker output") and the optional palm and
// fingertips of a skeleton hand: round trips, the model hand's line unchanged, malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gausshand/io/poses.h"
#include "io_test_util.h"

namespace gausshand {
namespace {

PoseRecord ContourRecord(int frame, int tips) {
  PoseRecord r;
  r.frame = frame;
  r.time_s = frame / 30.0;
  TrackedHand hand;
  hand.id = 0;
  hand.handedness = "left";
  hand.confidence = 1.0;
  hand.skeleton = false;
  hand.palm = Eigen::Vector3d(0.01, 0.02, 0.45);
  for (int k = 0; k < tips; ++k) hand.fingertips.emplace_back(0.01 * k, -0.08, 0.44 + 0.001 * k);
  hand.gestures = {{"count_3", 0.8, true}, {"open", 0.0, false}};
  r.hands.push_back(hand);
  r.events.push_back({"gesture_start", "count_3", 0, 0.29});
  r.timing_ms = {{"total", 0.4}};
  return r;
}

void ExpectSameContour(const TrackedHand& a, const TrackedHand& b) {
  EXPECT_EQ(a.skeleton, b.skeleton);
  ASSERT_EQ(a.palm.has_value(), b.palm.has_value());
  if (a.palm) {
    EXPECT_EQ(*a.palm, *b.palm);
  }
  ASSERT_EQ(a.fingertips.size(), b.fingertips.size());
  for (size_t k = 0; k < a.fingertips.size(); ++k) EXPECT_EQ(a.fingertips[k], b.fingertips[k]);
  EXPECT_EQ(a.handedness, b.handedness);
  EXPECT_EQ(a.gestures.size(), b.gestures.size());
}

TEST(PosesContour, RoundTripWithoutASkeleton) {
  TempFolder tmp;
  const std::string path = tmp / "poses.jsonl";
  const std::vector<PoseRecord> records = {ContourRecord(0, 3), ContourRecord(1, 0),
                                           ContourRecord(2, 5)};
  ASSERT_TRUE(WritePosesJsonl(path, records).ok());
  const std::string text = ReadText(path);
  EXPECT_NE(text.find("\"skeleton\":false,\"palm\":[0.01,0.02,0.45],\"fingertips\":[["),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\"fingertips\":[]"), std::string::npos);
  for (const char* key : {"\"joints\"", "\"dofs\"", "\"joint_rotations\"", "\"joint_radii\""})
    EXPECT_EQ(text.find(key), std::string::npos) << key;
  std::vector<PoseRecord> back;
  const Status s = ReadPosesJsonl(path, &back);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(back.size(), 3u);
  for (size_t i = 0; i < back.size(); ++i) ExpectSameContour(back[i].hands[0], records[i].hands[0]);
  EXPECT_EQ(HandFingertips(back[0].hands[0]).size(), 3u);
  EXPECT_EQ(HandPalm(back[0].hands[0]), Eigen::Vector3d(0.01, 0.02, 0.45));
}

TEST(PosesContour, ASkeletonHandKeepsItsLineAndMayCarryPalmAndFingertips) {
  PoseRecord r;
  TrackedHand hand;
  for (int k = 0; k < kNumJoints; ++k) hand.joints[k] = Eigen::Vector3d(0.001 * k, 0.0, 0.5);
  r.hands.push_back(hand);
  std::string line;
  ASSERT_TRUE(FormatPoseRecord(r, &line).ok());
  // Without palm: no new key (the model method's output is unchanged).
  EXPECT_EQ(line.find("\"skeleton\""), std::string::npos);
  EXPECT_EQ(line.find("\"palm\""), std::string::npos);
  EXPECT_EQ(line.find("\"fingertips\""), std::string::npos);
  EXPECT_EQ(HandFingertips(hand).size(), 5u);
  EXPECT_EQ(HandFingertips(hand)[0], hand.joints[kThumbTip]);
  EXPECT_EQ(HandPalm(hand), hand.joints[kPalm]);
  // With palm and five fingertips: written and read back.
  r.hands[0].palm = hand.joints[kPalm];
  for (int j : FingertipJoints()) r.hands[0].fingertips.push_back(hand.joints[j]);
  ASSERT_TRUE(FormatPoseRecord(r, &line).ok());
  PoseRecord back;
  const Status s = ParsePoseRecord(line, "p:1", &back);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_TRUE(back.hands[0].skeleton);
  ExpectSameContour(back.hands[0], r.hands[0]);
  EXPECT_EQ(back.hands[0].joints[3], hand.joints[3]);
  // A skeleton hand with other than five fingertips is refused on writing.
  r.hands[0].fingertips.pop_back();
  ExpectErrorMentions(FormatPoseRecord(r, &line), {"hands[0].fingertips", "5 entries"});
}

TEST(PosesContour, WriterRefusesIncompleteHands) {
  std::string line;
  PoseRecord r = ContourRecord(4, 2);
  r.hands[0].palm.reset();
  ExpectErrorMentions(FormatPoseRecord(r, &line), {"frame 4", "hands[0].palm", "missing"});
  r = ContourRecord(4, 2);
  r.hands[0].fingertips[1].y() = std::nan("");
  ExpectErrorMentions(FormatPoseRecord(r, &line), {"hands[0].fingertips", "not finite"});
  r = ContourRecord(4, 6);
  ExpectErrorMentions(FormatPoseRecord(r, &line), {"hands[0].fingertips", "more than 5"});
}

TEST(PosesContour, MalformedHandsNameTheField) {
  std::string good;
  ASSERT_TRUE(FormatPoseRecord(ContourRecord(0, 2), &good).ok());
  auto check = [&](const std::string& from, const std::string& to,
                   const std::vector<std::string>& parts) {
    std::string bad = good;
    const size_t pos = bad.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    bad.replace(pos, from.size(), to);
    PoseRecord r;
    std::vector<std::string> all = {"poses.jsonl:7"};
    all.insert(all.end(), parts.begin(), parts.end());
    ExpectErrorMentions(ParsePoseRecord(bad, "poses.jsonl:7", &r), all);
  };
  check("\"palm\":[0.01,0.02,0.45],", "", {"hands[0].palm", "missing"});
  check("\"palm\":[0.01,0.02,0.45]", "\"palm\":[0.01,0.02]", {"hands[0].palm", "3 entries"});
  check("\"palm\":[0.01,", "\"palm\":[\"a\",", {"hands[0].palm[0]"});
  check("\"fingertips\":[[", "\"fingertips\":3,\"x\":[[",
        {"hands[0].fingertips", "must be an array"});
  check("\"fingertips\":[[", "\"fingertips\":[[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[",
        {"hands[0].fingertips", "at most 5"});
  check("\"fingertips\":[[0.0,", "\"fingertips\":[[", {"hands[0].fingertips[0]", "3 entries"});
  check("\"fingertips\":[[0.0,", "\"fingertips\":[[NaN,", {"invalid JSON"});
  check("\"skeleton\":false", "\"skeleton\":\"no\"", {"hands[0].skeleton"});
  check("\"skeleton\":false", "\"skeleton\":false,\"joints\":[]",
        {"hands[0].joints", "not allowed"});
  check("\"skeleton\":false", "\"skeleton\":true", {"hands[0].joints", "missing"});
  // A whole file: the line number and field.
  TempFolder tmp;
  const std::string path = tmp / "poses.jsonl";
  std::string bad = good;
  bad.replace(bad.find("\"fingertips\":[["), 15, "\"fingertips\":[\"x\",[");
  WriteText(path, bad + "\n");
  std::vector<PoseRecord> records;
  ExpectErrorMentions(ReadPosesJsonl(path, &records), {path + ":1", "hands[0].fingertips[0]"});
}

TEST(PosesContour, SetContourHandMovesIntoTheWorldFrame) {
  Camera camera;
  camera.world_from_camera =
      Eigen::Translation3d(0.1, 0, 0) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY());
  TrackedHand hand;
  const Eigen::Vector3d palm(0, 0, 0.5), tip(0.02, -0.08, 0.48);
  SetContourHand(palm, {tip}, camera, &hand);
  EXPECT_FALSE(hand.skeleton);
  ASSERT_TRUE(hand.palm.has_value());
  EXPECT_LT((*hand.palm - camera.world_from_camera * palm).norm(), 1e-12);
  ASSERT_EQ(hand.fingertips.size(), 1u);
  EXPECT_LT((hand.fingertips[0] - camera.world_from_camera * tip).norm(), 1e-12);
}

}  // namespace
}  // namespace gausshand

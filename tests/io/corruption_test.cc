// Random corruption of valid files: every parser must return ok or an error naming the
// file, never crash or throw. (The libFuzzer harnesses in tests/fuzz go further.)
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "gausshand/io/groundtruth.h"
#include "gausshand/io/png.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "io_test_util.h"

namespace gausshand {
namespace {

std::string Corrupt(const std::string& text, std::mt19937* rng) {
  std::string out = text;
  std::uniform_int_distribution<int> kind(0, 3);
  const int edits = 1 + static_cast<int>((*rng)() % 4);
  for (int e = 0; e < edits && !out.empty(); ++e) {
    const size_t at = (*rng)() % out.size();
    switch (kind(*rng)) {
      case 0: out[at] = static_cast<char>((*rng)() % 256); break;          // flip a byte
      case 1: out.erase(at, 1 + (*rng)() % 8); break;                       // delete
      case 2: out.insert(at, 1, "{}[],:\"0-9eE.n\\"[(*rng)() % 16]); break;  // insert syntax
      default: out.resize(at); break;                                       // truncate
    }
  }
  return out;
}

TEST(Corruption, ParsersNeverCrash) {
  TempFolder tmp;
  // Valid originals.
  SequenceInfo info;
  info.frame_count = 1;
  std::string sequence_json;
  ASSERT_TRUE(FormatSequenceInfo(info, &sequence_json).ok());
  std::filesystem::create_directories(tmp / "seq/depth");
  ASSERT_TRUE(WriteDepthPng(tmp / "seq/depth/000000.png", DepthImage(320, 240, 0.5f), 0.001).ok());
  GroundTruthFrame gt;
  gt.hands.resize(1);
  gt.hands[0].has_dofs = true;
  gt.gesture = "open";
  std::string gt_line;
  ASSERT_TRUE(FormatGroundTruthLine(gt, &gt_line).ok());
  PoseRecord record;
  record.hands.resize(1);
  record.hands[0].gestures = {{"open", 0.5, true}};
  record.events = {{"gesture_start", "open", 0, 0.4}};
  record.timing_ms["total"] = 1.0;
  std::string pose_line;
  ASSERT_TRUE(FormatPoseRecord(record, &pose_line).ok());
  DepthImage small(16, 12, 0.4f);
  small.at(3, 3) = 0.0f;
  std::string png;
  ASSERT_TRUE(EncodeDepthPng(small, 0.001, &png).ok());

  std::mt19937 rng(12345);
  int errors = 0;
  // A failed read is counted and must name `source`; true when the read succeeded.
  auto read_ok = [&errors](const Status& s, const std::string& source) {
    if (s.ok()) return true;
    ++errors;
    EXPECT_NE(s.message().find(source), std::string::npos) << s.message();
    return false;
  };
  for (int trial = 0; trial < 150; ++trial) {
    WriteText(tmp / "seq/sequence.json", Corrupt(sequence_json, &rng));
    SequenceReader reader;
    read_ok(reader.Open(tmp / "seq"), tmp / "seq");
    WriteText(tmp / "gt.jsonl", Corrupt(gt_line, &rng) + "\n");
    std::vector<GroundTruthFrame> frames;
    read_ok(ReadGroundTruthJsonl(tmp / "gt.jsonl", &frames), "gt.jsonl");
    WriteText(tmp / "poses.jsonl", Corrupt(pose_line, &rng) + "\n");
    std::vector<PoseRecord> records;
    read_ok(ReadPosesJsonl(tmp / "poses.jsonl", &records), "poses.jsonl");
    WriteText(tmp / "d.png", Corrupt(png, &rng));
    DepthImage depth;
    if (read_ok(ReadDepthPng(tmp / "d.png", 0.001, &depth), "d.png")) {
      EXPECT_EQ(depth.data.size(), static_cast<size_t>(depth.width) * depth.height);
    }
  }
  EXPECT_GT(errors, 300);  // most corruptions are caught
}

TEST(Corruption, InvalidUtf8NamesAreWrittenSafely) {
  PoseRecord record;
  record.hands.resize(1);
  record.hands[0].gestures = {{std::string("op\xff\xfe" "en"), 0.5, true}};
  std::string line;
  ASSERT_TRUE(FormatPoseRecord(record, &line).ok());
  PoseRecord back;
  const Status s = ParsePoseRecord(line, "x:1", &back);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(back.hands[0].gestures[0].name.substr(0, 2), "op");
}

}  // namespace
}  // namespace gausshand

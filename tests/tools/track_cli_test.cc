// `gausshand track` end to end on a short synthetic sequence: poses.jsonl carries, per hand,
// the state of every shipped static gesture (docs/gestures.md "Use") unless --gestures off,
// summary.json is written, and a bad --gestures value fails with a message; `gausshand eval
// --fit-quality` scores the tracked poses without ground truth.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "gausshand/core/file_util.h"
#include "gausshand/io/poses.h"
#include "support/test_paths.h"
#include "tools/cli_test_util.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

TEST(TrackCli, WritesGesturesUnlessOff) {
  const fs::path dir = EmptyTempFolder("gausshand_track_cli");
  const std::string seq = (dir / "seq").string();
  std::string out;
  ASSERT_TRUE(
      CliSucceeds("synth --out " + seq + " --motion gestures --frames 12 --seed 3 --quiet", &out));
  ASSERT_TRUE(CliSucceeds("track " + seq + " --out " + (dir / "on").string() + " --quiet", &out));
  ASSERT_TRUE(CliSucceeds(
      "track " + seq + " --out " + (dir / "off").string() + " --quiet --gestures off", &out));
  std::vector<PoseRecord> on, off;
  ASSERT_TRUE(ReadPosesJsonl((dir / "on" / "poses.jsonl").string(), &on).ok());
  ASSERT_TRUE(ReadPosesJsonl((dir / "off" / "poses.jsonl").string(), &off).ok());
  ASSERT_EQ(on.size(), 12u);
  ASSERT_EQ(off.size(), 12u);
  EXPECT_TRUE(fs::exists(dir / "on" / "summary.json"));
  int hands = 0;
  for (size_t i = 0; i < on.size(); ++i) {
    ASSERT_EQ(on[i].hands.size(), off[i].hands.size());
    for (size_t h = 0; h < on[i].hands.size(); ++h) {
      ++hands;
      EXPECT_GE(on[i].hands[h].gestures.size(), 13u) << "frame " << i;  // the shipped rules
      for (const GestureScore& g : on[i].hands[h].gestures) {
        EXPECT_FALSE(g.name.empty());
        EXPECT_GE(g.score, 0.0);
        EXPECT_LE(g.score, 1.0);
      }
      EXPECT_TRUE(off[i].hands[h].gestures.empty());
      // Same poses either way.
      EXPECT_EQ(on[i].hands[h].dofs, off[i].hands[h].dofs);
    }
    EXPECT_TRUE(off[i].events.empty());
  }
  EXPECT_GT(hands, 0);
  EXPECT_NE(RunCli("track " + seq + " --out " + (dir / "bad").string() + " --gestures maybe", &out),
            0);
  EXPECT_NE(out.find("--gestures"), std::string::npos) << out;
  fs::remove_all(dir);
}

// Issue 20 end to end: clutter-only frames (a near box at the border, a head and torso)
// have "hands": [] in the ground truth, no hand is reported on them, eval counts none, and
// --candidates writes a picture per frame; with --hand-finding off the nearest blob (the
// box) is reported as a hand on every frame.
TEST(TrackCli, NoHandFramesReportNoHand) {
  const fs::path dir = EmptyTempFolder("gausshand_track_cli_no_hand");
  const std::string seq = (dir / "seq").string();
  std::string out;
  ASSERT_TRUE(CliSucceeds("synth --out " + seq +
                              " --motion random --frames 3 --seed 5 --noise kinect1 --clutter "
                              "near-box,head --no-hand --quiet",
                          &out));
  for (const char* mode : {"on", "off"}) {
    const std::string track = (dir / mode).string();
    ASSERT_TRUE(CliSucceeds(
        "track " + seq + " --out " + track + " --candidates --hand-finding " + mode + " --quiet",
        &out));
    ASSERT_TRUE(CliSucceeds("eval --gt " + seq + " --pred " + track + "/poses.jsonl --out " +
                                track + "/report.json --quiet",
                            &out));
    std::string text;
    ASSERT_TRUE(ReadFile(track + "/report.json", &text).ok());
    const nlohmann::json report = nlohmann::json::parse(text);
    EXPECT_EQ(report["frames"], 0);
    EXPECT_EQ(report["frames_without_hand"], 3);
    // Hand finding finds no hand; without it the box is fitted, and the confidence rejects
    // the pose (reported, not tracked).
    EXPECT_EQ(report["false_hand_frames"], 0) << mode;
    ASSERT_TRUE(ReadFile(track + "/poses.jsonl", &text).ok());
    int poses = 0, tracked = 0;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      const nlohmann::json record = nlohmann::json::parse(line);
      for (const auto& hand : record["hands"]) {
        ++poses;
        tracked += hand["tracked"].get<bool>() ? 1 : 0;
      }
    }
    EXPECT_EQ(poses, std::string(mode) == "on" ? 0 : 3) << mode;
    EXPECT_EQ(tracked, 0) << mode;
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(fs::exists(track + "/candidates/00000" + std::to_string(i) + ".png"));
  }
}

TEST(TrackCli, RocPoolsSequencesFitsAndRejectsBadOptions) {
  const fs::path dir = EmptyTempFolder("gausshand_roc_cli");
  const std::string hand = (dir / "hand").string(), box = (dir / "box").string();
  std::string out;
  ASSERT_TRUE(CliSucceeds(
      "synth --out " + hand + " --motion fingerwave --frames 6 --seed 2 --quiet", &out));
  ASSERT_TRUE(CliSucceeds(
      "synth --out " + box + " --frames 3 --seed 5 --clutter near-box,head --no-hand --quiet",
      &out));
  ASSERT_TRUE(CliSucceeds("track " + hand + " --out " + hand + ".track --quiet", &out));
  // Without hand finding the box is fitted: poses on frames without a hand.
  ASSERT_TRUE(
      CliSucceeds("track " + box + " --out " + box + ".track --hand-finding off --quiet", &out));
  ASSERT_TRUE(CliSucceeds("eval --roc --gt " + hand + " --pred " + hand + ".track", &out));
  EXPECT_NE(out.find("6 frames from 1 sequences"), std::string::npos) << out;
  const std::string list = (dir / "list.txt").string();
  ASSERT_TRUE(WriteFileAtomically(list, "# hand and box\n" + hand + " " + hand + ".track/poses.jsonl\n" + box + " " +
                                            box + ".track\n")
                  .ok());
  const std::string json = (dir / "roc.json").string(), png = (dir / "roc.png").string();
  ASSERT_TRUE(CliSucceeds(
      "eval --roc --roc-list " + list + " --out " + json + " --plot " + png + " --fit-confidence",
      &out));
  EXPECT_NE(out.find("logistic fit on 9 poses"), std::string::npos) << out;
  EXPECT_NE(out.find("good hand pose / rest"), std::string::npos) << out;
  std::string text;
  ASSERT_TRUE(ReadFile(json, &text).ok());
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["frames"].get<int>(), 9);
  EXPECT_EQ(j["scores"].size(), 3u);  // similarity, confidence, refitted
  EXPECT_TRUE(fs::exists(png));
  // Bad input names the problem.
  EXPECT_NE(RunCli("eval --roc", &out), 0);
  EXPECT_NE(out.find("--roc needs"), std::string::npos) << out;
  EXPECT_NE(RunCli("eval --roc --roc-list " + list + " --min-tpr 1.5", &out), 0);
  EXPECT_NE(out.find("--min-tpr"), std::string::npos) << out;
  ASSERT_TRUE(WriteFileAtomically(list, hand + " " + hand + ".track extra\n").ok());
  EXPECT_NE(RunCli("eval --roc --roc-list " + list, &out), 0);
  EXPECT_NE(out.find("list.txt:1"), std::string::npos) << out;
}

TEST(TrackCli, FitQualityScoresTrackedPosesWithoutGroundTruth) {
  const fs::path dir = EmptyTempFolder("gausshand_fit_quality_cli");
  const std::string seq = (dir / "seq").string(), track = (dir / "track").string();
  const std::string report = (dir / "fit.json").string();
  std::string out;
  ASSERT_TRUE(
      CliSucceeds("synth --out " + seq + " --motion fingerwave --frames 6 --seed 2 --quiet", &out));
  ASSERT_TRUE(CliSucceeds("track " + seq + " --out " + track + " --quiet", &out));
  ASSERT_TRUE(CliSucceeds(
      "eval --fit-quality --seq " + seq + " --pred " + track + " --out " + report, &out));
  EXPECT_NE(out.find("scored 6/6 frames"), std::string::npos) << out;
  std::string text;
  ASSERT_TRUE(ReadFile(report, &text).ok());
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["frames"].get<int>(), 6);
  EXPECT_EQ(j["scored_frames"].get<int>(), 6);
  EXPECT_GT(j["e3d_mm"].get<double>(), 0.0);
  EXPECT_LT(j["e3d_mm"].get<double>(), 10.0) << "a tracked synthetic hand explains its depth";
  EXPECT_LT(j["e2d"]["disagreement"].get<double>(), 0.5);
  // Bad input: no --seq, a missing sequence, broken poses; the earlier report is kept.
  EXPECT_NE(RunCli("eval --fit-quality --pred " + track + " --out " + report, &out), 0);
  EXPECT_NE(out.find("--seq"), std::string::npos) << out;
  EXPECT_NE(RunCli("eval --fit-quality --seq " + (dir / "nowhere").string() + " --pred " + track +
                       " --out " + report,
                   &out),
            0);
  EXPECT_NE(out.find("nowhere"), std::string::npos) << out;
  ASSERT_TRUE(WriteFileAtomically((dir / "bad.jsonl").string(), "{\"frame\": 0, \"hands\": [{}]}\n").ok());
  EXPECT_NE(RunCli("eval --fit-quality --seq " + seq + " --pred " + (dir / "bad.jsonl").string() +
                       " --out " + report,
                   &out),
            0);
  EXPECT_NE(out.find("bad.jsonl"), std::string::npos) << out;
  std::string after;
  ASSERT_TRUE(ReadFile(report, &after).ok());
  EXPECT_EQ(after, text) << "a failed run must not touch the earlier report";
  fs::remove_all(dir);
}

// --independent starts every frame afresh: a sequence whose two frames are the same image
// gives the same pose twice (the tracker is deterministic), while tracking it as a sequence
// starts frame 1 from frame 0's pose (a temporal hypothesis and E_smo) and moves it.
TEST(TrackCli, IndependentFramesStartAfresh) {
  const fs::path dir = EmptyTempFolder("gausshand_track_independent");
  const fs::path seq = dir / "seq";
  std::string out;
  ASSERT_TRUE(CliSucceeds(
      "synth --out " + seq.string() + " --motion random --frames 2 --seed 4 --quiet", &out));
  fs::copy_file(seq / "depth" / "000000.png", seq / "depth" / "000001.png", fs::copy_options::overwrite_existing);
  auto dofs_of = [&](const std::string& flags, const std::string& name) {
    std::vector<std::vector<double>> dofs;
    const std::string track = (dir / name).string();
    EXPECT_TRUE(
        CliSucceeds("track " + seq.string() + " --out " + track + " --quiet" + flags, &out));
    std::string text;
    EXPECT_TRUE(ReadFile(track + "/poses.jsonl", &text).ok());
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) dofs.push_back(nlohmann::json::parse(line)["hands"][0]["dofs"].get<std::vector<double>>());
    return dofs;
  };
  const auto independent = dofs_of(" --independent", "independent");
  ASSERT_EQ(independent.size(), 2u);
  EXPECT_EQ(independent[0], independent[1]);
  const auto sequence = dofs_of("", "sequence");
  ASSERT_EQ(sequence.size(), 2u);
  EXPECT_EQ(sequence[0], independent[0]);
  EXPECT_NE(sequence[1], sequence[0]) << "as a sequence, frame 1 starts from frame 0's pose";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

// The command-line contract on bad input (docs/sequences.md "The command-line contract"): a
// failing subcommand exits non-zero with ONE line naming the file and the problem, and
// leaves the outputs of an earlier good run byte for byte intact (no half-written file, no
// leftover temporary file).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gausshand/core/file_util.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "support/run_command.h"
#include "support/test_folder.h"
#include "support/test_paths.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

CliRun RunCli(const std::string& args) {
  CliRun r;
  r.exit_code = testing_support::RunCommand(testing_support::CliPath() + " " + args, &r.output);
  return r;
}

std::string Slurp(const std::string& path) {
  std::string s;
  (void)ReadFile(path, &s);
  return s;
}

std::vector<std::string> TempFiles(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp") != std::string::npos) out.push_back(name);
  }
  return out;
}

class CliContract : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing_support::FreshTestFolder("reliability_cli");
    // A three-frame sequence of the test model, with ground truth.
    const HandModel model = testing::MakeTestSogModel();
    SequenceInfo info;
    SequenceWriter writer;
    ASSERT_TRUE(writer.Create(dir_ + "/seq", info).ok());
    std::vector<GroundTruthFrame> gt;
    for (int i = 0; i < 3; ++i) {
      const Dofs d = testing::FacingPose(model.skeleton, Eigen::Vector3d(0.002 * i, 0.06, 0.45));
      ASSERT_TRUE(writer.WriteFrame(i, testing::RenderModelDepth(model, d, info.cameras[0], 1.3, true),
                                    nullptr, {})
                      .ok());
      GroundTruthFrame f;
      f.frame = i;
      GroundTruthHand h;
      const Skeleton sk(model.skeleton);
      PoseKinematics kin;
      sk.Compute(d, &kin);
      h.joints = ComputeJoints(sk, kin, model.joint_radii).positions;
      f.hands.push_back(h);
      gt.push_back(f);
    }
    ASSERT_TRUE(writer.Finish(gt).ok());
    seq_ = dir_ + "/seq";
    out_ = dir_ + "/out";
  }
  // One line, naming `file`.
  void ExpectOneLineNaming(const CliRun& r, const std::string& file) {
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << "does not name " << file << ": " << r.output;
    std::string text = r.output;
    while (!text.empty() && text.back() == '\n') text.pop_back();
    EXPECT_EQ(text.find('\n'), std::string::npos) << "more than one line: " << r.output;
  }
  std::string dir_, seq_, out_;
};

TEST_F(CliContract, TrackFailureKeepsTheEarlierGoodOutput) {
  CliRun r = RunCli("track " + seq_ + " --out " + out_ + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string poses = Slurp(out_ + "/poses.jsonl"), summary = Slurp(out_ + "/summary.json");
  ASSERT_FALSE(poses.empty());
  ASSERT_FALSE(summary.empty());

  // A truncated depth frame in the middle of the sequence.
  const std::string frame1 = seq_ + "/depth/000001.png";
  const std::string png = Slurp(frame1);
  ASSERT_TRUE(WriteFileAtomically(frame1, png.substr(0, png.size() / 2)).ok());
  r = RunCli("track " + seq_ + " --out " + out_ + " --quiet");
  ExpectOneLineNaming(r, "000001.png");
  EXPECT_EQ(Slurp(out_ + "/poses.jsonl"), poses);
  EXPECT_EQ(Slurp(out_ + "/summary.json"), summary);
  EXPECT_TRUE(TempFiles(out_).empty());
  ASSERT_TRUE(WriteFileAtomically(frame1, png).ok());

  // A broken model file.
  const std::string bad_model = dir_ + "/broken_model.json";
  ASSERT_TRUE(WriteFileAtomically(bad_model, "{\"format\": \"gausshand.hand_model\", \"version\": 1").ok());
  r = RunCli("track " + seq_ + " --out " + out_ + " --quiet --model " + bad_model);
  ExpectOneLineNaming(r, "broken_model.json");
  EXPECT_EQ(Slurp(out_ + "/poses.jsonl"), poses);

  // A broken sequence.json, and a missing sequence.
  const std::string seq_json = Slurp(seq_ + "/sequence.json");
  ASSERT_TRUE(WriteFileAtomically(seq_ + "/sequence.json", "{\"fps\": \"thirty\"}").ok());
  r = RunCli("track " + seq_ + " --out " + out_ + " --quiet");
  ExpectOneLineNaming(r, "sequence.json");
  EXPECT_EQ(Slurp(out_ + "/poses.jsonl"), poses);
  ASSERT_TRUE(WriteFileAtomically(seq_ + "/sequence.json", seq_json).ok());
  r = RunCli("track " + dir_ + "/no_such_sequence --out " + out_ + " --quiet");
  ExpectOneLineNaming(r, "no_such_sequence");
  EXPECT_EQ(Slurp(out_ + "/poses.jsonl"), poses);
  EXPECT_TRUE(TempFiles(out_).empty());
}

TEST_F(CliContract, EvalFailureKeepsTheEarlierReport) {
  // From the ground-truth pose: the test model's rendered hand (fingers together, the
  // forearm 2 cm off the wrist) has too little evidence for hand finding to start on.
  CliRun r = RunCli("track " + seq_ + " --out " + out_ + " --init-pose-from-gt --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string report = dir_ + "/report.json";
  r = RunCli("eval --gt " + seq_ + " --pred " + out_ + "/poses.jsonl --out " + report + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string good = Slurp(report);
  ASSERT_FALSE(good.empty());
  // Predictions with a NaN, with a truncated last line, and ground truth with 25 joints.
  const std::string poses = Slurp(out_ + "/poses.jsonl");
  const std::string bad_pred = dir_ + "/bad_poses.jsonl";
  ASSERT_TRUE(WriteFileAtomically(bad_pred, poses.substr(0, poses.size() - 40)).ok());
  r = RunCli("eval --gt " + seq_ + " --pred " + bad_pred + " --out " + report + " --quiet");
  ExpectOneLineNaming(r, "bad_poses.jsonl");
  EXPECT_EQ(Slurp(report), good);
  std::string with_nan = poses;
  const size_t at = with_nan.find("\"confidence\":");
  ASSERT_NE(at, std::string::npos);
  with_nan.replace(at, 13, "\"confidence\":NaN,\"x\":");
  ASSERT_TRUE(WriteFileAtomically(bad_pred, with_nan).ok());
  r = RunCli("eval --gt " + seq_ + " --pred " + bad_pred + " --out " + report + " --quiet");
  ExpectOneLineNaming(r, "bad_poses.jsonl");
  EXPECT_EQ(Slurp(report), good);
  const std::string gt = Slurp(seq_ + "/groundtruth.jsonl");
  std::string short_gt = gt;
  const size_t j = short_gt.find("],[");
  ASSERT_NE(j, std::string::npos);
  const size_t k = short_gt.find("],[", j + 3);
  short_gt.erase(j, k - j);  // one joint fewer in frame 0
  ASSERT_TRUE(WriteFileAtomically(seq_ + "/groundtruth.jsonl", short_gt).ok());
  r = RunCli("eval --gt " + seq_ + " --pred " + out_ + "/poses.jsonl --out " + report + " --quiet");
  ExpectOneLineNaming(r, "groundtruth.jsonl");
  EXPECT_EQ(Slurp(report), good);
  EXPECT_TRUE(TempFiles(dir_).empty());
}

TEST_F(CliContract, InfoOnBadModelsNamesTheFile) {
  const std::string nan_model = dir_ + "/nan_model.json";
  std::string text = Slurp(testing_support::ModelsDir() + "/hand_sog.json");
  const size_t at = text.find("\"sigma\":");
  ASSERT_NE(at, std::string::npos);
  const size_t end = text.find_first_of(",}", at);
  text.replace(at, end - at, "\"sigma\": NaN");
  ASSERT_TRUE(WriteFileAtomically(nan_model, text).ok());
  ExpectOneLineNaming(RunCli("info " + nan_model), "nan_model.json");
  ExpectOneLineNaming(RunCli("info " + dir_ + "/missing_model.json"), "missing_model.json");
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/empty_model.json", "").ok());
  ExpectOneLineNaming(RunCli("info " + dir_ + "/empty_model.json"), "empty_model.json");
}

}  // namespace
}  // namespace gausshand

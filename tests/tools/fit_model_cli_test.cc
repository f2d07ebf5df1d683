// `gausshand fit-model` end to end: a 0.85-scaled synthetic hand fitted by the command's
// defaults (the cost on the skin, the tracker started by itself with detection guidance)
// gives a model with the hand's proportions; bad input fails with a message naming the
// problem and leaves an existing output file as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gausshand/fitting/model_fitting.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/synth/hand_scene.h"
#include "support/test_paths.h"
#include "tools/cli_test_util.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every bone length of `fitted` within 3 mm of `truth`'s.
void ExpectBonesWithin3Mm(const HandModel& fitted, const SkeletonDefinition& truth,
                          const std::string& side) {
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int b = LengthBone(i);
    EXPECT_LT(std::abs(BoneLength(fitted.skeleton, b) - BoneLength(truth, b)), 0.003)
        << side << " " << BoneNames()[b];
  }
}

TEST(FitModelCli, FitsASmallHandOfEitherSide) {
  const fs::path dir = EmptyTempFolder("gausshand_fit_model_cli");
  const std::string seq = (dir / "seq").string();
  const std::string model = (dir / "fitted.json").string();
  std::string out;
  ASSERT_TRUE(CliSucceeds(
      "synth --out " + seq + " --motion flexex1 --frames 24 --seed 3 --hand-scale 0.85 --quiet",
      &out));
  const std::string poses = (dir / "fitted_poses.jsonl").string();
  ASSERT_TRUE(CliSucceeds(
      "fit-model " + seq + " --out " + model + " --frames 8 --poses-out " + poses + " --quiet",
      &out));
  // The fit's poses (every second frame), with the fitted model's joints near the truth's.
  std::vector<PoseRecord> records;
  ASSERT_TRUE(ReadPosesJsonl(poses, &records).ok());
  std::vector<GroundTruthFrame> gt;
  ASSERT_TRUE(ReadGroundTruthJsonl(seq + "/groundtruth.jsonl", &gt).ok());
  ASSERT_EQ(records.size(), 8u);
  for (size_t k = 0; k < records.size(); ++k) {
    ASSERT_EQ(records[k].frame, static_cast<int>(2 * k));
    ASSERT_EQ(records[k].hands.size(), 1u);
    double error_m = 0.0;
    for (int j = 0; j < kNumJoints; ++j)
      error_m += (records[k].hands[0].joints[j] - gt[2 * k].hands[0].joints[j]).norm() / kNumJoints;
    EXPECT_LT(error_m, 0.01) << "frame " << records[k].frame;
  }
  HandModel fitted, base;
  ASSERT_TRUE(LoadHandModel(model, &fitted).ok());
  ASSERT_TRUE(LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &base).ok());
  const SkeletonDefinition truth =
      RetargetDefinition(DefaultRightHandDefinition(), 0.85, {1, 1, 1, 1, 1});
  ExpectBonesWithin3Mm(fitted, truth, "right");

  // A left hand is fitted with the mirrored model and mesh: a left model of the same
  // proportions.
  const std::string left_seq = (dir / "left").string();
  const std::string left_model = (dir / "left.json").string();
  ASSERT_TRUE(CliSucceeds(
      "synth --out " + left_seq +
          " --motion flexex1 --frames 24 --seed 3 --hand-scale 0.85 --hand left --quiet",
      &out));
  ASSERT_TRUE(
      CliSucceeds("fit-model " + left_seq + " --out " + left_model + " --frames 8 --quiet", &out));
  HandModel left;
  ASSERT_TRUE(LoadHandModel(left_model, &left).ok());
  EXPECT_EQ(left.skeleton.handedness, Handedness::kLeft);
  ExpectBonesWithin3Mm(left, truth, "left");

  fs::remove_all(dir);
}

// Bad input is refused before any fitting, naming the option or file, and the model file
// already written stays as it was (fast enough for the sanitizer stage, unlike the fits).
TEST(FitModelCli, RefusesBadInputAndKeepsTheOldModel) {
  const fs::path dir = EmptyTempFolder("gausshand_fit_model_cli_bad");
  fs::create_directories(dir);
  const std::string seq = (dir / "seq").string();
  const std::string model = (dir / "fitted.json").string();
  std::string out;
  ASSERT_TRUE(
      CliSucceeds("synth --out " + seq + " --motion flexex1 --frames 2 --seed 3 --quiet", &out));
  fs::copy_file(testing_support::ModelsDir() + "/hand_sog.json", model);
  // Bad input: the file already written stays as it was.
  const std::string before = ReadAll(model);
  EXPECT_NE(
      RunCli("fit-model " + seq + " --out " + model + " --mesh " + (dir / "missing.glb").string(),
             &out),
      0);
  EXPECT_NE(out.find("missing.glb"), std::string::npos) << out;
  EXPECT_NE(RunCli("fit-model " + seq + " --out " + model + " --guidance maybe", &out), 0);
  EXPECT_NE(out.find("--guidance"), std::string::npos) << out;
  EXPECT_NE(RunCli("fit-model " + seq + " --out " + model + " --curl-prior -1", &out), 0);
  EXPECT_NE(out.find("--curl-prior"), std::string::npos) << out;
  EXPECT_NE(RunCli("fit-model " + (dir / "nothing").string() + " --out " + model, &out), 0);
  EXPECT_NE(out.find("nothing"), std::string::npos) << out;
  EXPECT_EQ(ReadAll(model), before);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

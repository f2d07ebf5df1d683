// `gausshand fit-model` end to end: a 0.85-scaled synthetic hand fitted by the command's
// defaults (the cost on the skin, the tracker started by itself with detection guidance)
// gives a model with the hand's proportions; bad input fails with a message naming the
// problem and leaves an existing output file as it was.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "gausshand/fitting/model_fitting.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/synth/hand_scene.h"
#include "support/run_command.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

using testing_support::RunCommand;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(FitModelCli, FitsASmallHandAndRefusesBadInput) {
  const fs::path dir = fs::path(::testing::TempDir()) / "gausshand_fit_model_cli";
  fs::remove_all(dir);
  const std::string cli = GAUSSHAND_CLI;
  const std::string seq = (dir / "seq").string();
  const std::string model = (dir / "fitted.json").string();
  std::string out;
  ASSERT_EQ(RunCommand(cli + " synth --out " + seq +
                           " --motion flexex1 --frames 24 --seed 3 --hand-scale 0.85 --quiet",
                       &out),
            0)
      << out;
  ASSERT_EQ(RunCommand(cli + " fit-model " + seq + " --out " + model + " --frames 8 --quiet", &out), 0)
      << out;
  HandModel fitted, base;
  ASSERT_TRUE(LoadHandModel(model, &fitted).ok());
  ASSERT_TRUE(LoadHandModel(std::string(GAUSSHAND_MODELS_DIR) + "/hand_sog.json", &base).ok());
  const SkeletonDefinition truth =
      RetargetDefinition(DefaultRightHandDefinition(), 0.85, {1, 1, 1, 1, 1});
  for (int i = 0; i < kNumLengthBones; ++i) {
    const int b = LengthBone(i);
    EXPECT_LT(std::abs(BoneLength(fitted.skeleton, b) - BoneLength(truth, b)), 0.003)
        << BoneNames()[b];
  }

  // Bad input: the file already written stays as it was.
  const std::string before = ReadAll(model);
  EXPECT_NE(RunCommand(cli + " fit-model " + seq + " --out " + model + " --mesh " +
                           (dir / "missing.glb").string(),
                       &out),
            0);
  EXPECT_NE(out.find("missing.glb"), std::string::npos) << out;
  EXPECT_NE(RunCommand(cli + " fit-model " + seq + " --out " + model + " --guidance maybe", &out), 0);
  EXPECT_NE(out.find("--guidance"), std::string::npos) << out;
  EXPECT_NE(RunCommand(cli + " fit-model " + (dir / "nothing").string() + " --out " + model, &out), 0);
  EXPECT_NE(out.find("nothing"), std::string::npos) << out;
  EXPECT_EQ(ReadAll(model), before);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

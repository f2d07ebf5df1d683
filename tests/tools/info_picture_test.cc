// `gausshand info --picture`: the model picture (Gaussians over the mesh) and the skeleton
// picture (--skeleton) are written as 600x400 RGB PNGs that differ; a bad pose name and an
// unwritable path fail with a message naming the problem, and leave no file behind.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "gausshand/io/png.h"
#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

using testing_support::RunCommand;

class InfoPicture : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this fixture as parallel processes, and
    // a shared folder removed by one test's SetUp took the other's pictures away.
    dir_ = fs::path(::testing::TempDir()) /
           ("gausshand_info_picture_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(InfoPicture, GaussiansAndSkeletonPictures) {
  const std::string model = testing_support::ModelsDir() + "/hand_sog.json";
  const std::string gauss = (dir_ / "gaussians.png").string();
  const std::string skel = (dir_ / "skeleton.png").string();
  std::string out;
  ASSERT_EQ(
      RunCommand(testing_support::CliPath() + " info " + model + " --quiet --picture " + gauss,
                 &out),
      0)
      << out;
  ASSERT_EQ(RunCommand(testing_support::CliPath() + " info " + model +
                           " --quiet --skeleton --pose fist --picture " + skel,
                       &out),
            0)
      << out;
  ColorImage a, b;
  ASSERT_TRUE(ReadColorPng(gauss, &a).ok());
  ASSERT_TRUE(ReadColorPng(skel, &b).ok());
  EXPECT_EQ(a.width, 600);
  EXPECT_EQ(a.height, 400);
  EXPECT_EQ(b.width, a.width);
  EXPECT_EQ(b.height, a.height);
  size_t differing = 0;
  for (size_t i = 0; i < a.data.size(); ++i)
    differing += a.data[i].r != b.data[i].r || a.data[i].g != b.data[i].g || a.data[i].b != b.data[i].b;
  EXPECT_GT(differing, a.data.size() / 20);
}

TEST_F(InfoPicture, BadPoseAndUnwritablePathFail) {
  std::string out;
  const std::string png = (dir_ / "x.png").string();
  EXPECT_NE(
      RunCommand(testing_support::CliPath() + " info --quiet --pose wave --picture " + png, &out),
      0);
  EXPECT_NE(out.find("wave"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(png));
  const std::string bad = (dir_ / "no_such_dir" / "x.png").string();
  EXPECT_NE(
      RunCommand(testing_support::CliPath() + " info --quiet --skeleton --picture " + bad, &out),
      0);
  EXPECT_NE(out.find("no_such_dir"), std::string::npos) << out;
}

}  // namespace
}  // namespace gausshand

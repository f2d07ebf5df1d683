// `gausshand export-gltf` end to end: writes poses.jsonl, exports .glb and .gltf (mesh,
// Gaussians, skeleton-only, a left hand, two hands in one file), checks the files with the Khronos glTF-Validator
// (tools/validate_gltf.sh: 0 errors, 0 warnings) and reads them back. The validator is
// required: tools/setup.sh installs it, so a missing validator is a failure, not a skip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "gausshand/io/gltf_export.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/io/poses.h"
#include "gausshand/model/hand_model.h"
#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

using testing_support::RunCommand;

HandModel Model(Handedness handedness) {
  HandModel model;
  model.name = "validator_test";
  model.skeleton = DefaultRightHandDefinition();
  for (int b = 0; b < kNumBones; ++b) {
    for (int k = 0; k < 2; ++k) {
      ModelGaussian g;
      g.bone = b;
      g.offset = Eigen::Vector3d(0, 0, b == 0 ? 0.02 * k : -0.008 - 0.008 * k);
      g.sigma = b == 0 ? 0.02 : 0.007;
      g.part = 2;
      model.gaussians.push_back(g);
    }
  }
  return handedness == Handedness::kRight ? model : MirrorModel(model);
}

// A closing-and-opening, turning hand: 40 frames at 30 fps, frames 10-12 untracked.
std::vector<PoseRecord> Motion(const HandModel& model) {
  const Skeleton skeleton(model.skeleton);
  std::vector<PoseRecord> records;
  for (int i = 0; i < 40; ++i) {
    const double t = i / 39.0;
    const double close = 0.5 - 0.5 * std::cos(2 * M_PI * t);
    Dofs d = Dofs::Zero();
    d.head<3>() = Eigen::Vector3d(0.03 * std::sin(2 * M_PI * t), 0.0, 0.45);
    d.segment<3>(3) = Eigen::Vector3d(M_PI / 2, 0.0, 0.0) + Eigen::Vector3d(0, 0.6 * t, 0);
    for (int f = 1; f < kNumFingers; ++f) {
      d[6 + 4 * f] = 1.2 * close;
      d[6 + 4 * f + 2] = 1.5 * close;
      d[6 + 4 * f + 3] = 1.0 * close;
    }
    d[6] = 0.5 * close;
    d[8] = 0.6 * close;
    d[9] = 0.7 * close;
    const HandJoints joints = ComputeJoints(skeleton, d);
    PoseRecord r;
    r.frame = i;
    r.time_s = i / 30.0;
    TrackedHand h;
    h.handedness = HandednessName(model.skeleton.handedness);
    h.tracked = !(i >= 10 && i <= 12);
    h.confidence = 0.9;
    h.dofs = d;
    for (int j = 0; j < kNumJoints; ++j) {
      h.joints[j] = joints.positions[j];
      h.joint_rotations[j] = joints.orientations[j];
      h.joint_radii[j] = model.joint_radii[j];
    }
    r.hands.push_back(h);
    records.push_back(r);
  }
  return records;
}

TEST(GltfValidator, ExportedFilesPassKhronosValidator) {
  const fs::path dir = fs::temp_directory_path() / ("gausshand_gltf_validator_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<std::string> files;
  for (Handedness hand : {Handedness::kRight, Handedness::kLeft}) {
    const HandModel model = Model(hand);
    const std::string tag = HandednessName(hand);
    const std::string model_path = (dir / (tag + "_model.json")).string();
    ASSERT_TRUE(SaveHandModel(model_path, model).ok());
    const std::vector<PoseRecord> records = Motion(model);
    const std::string poses_path = (dir / (tag + "_poses.jsonl")).string();
    ASSERT_TRUE(WritePosesJsonl(poses_path, records).ok());
    const std::string base = testing_support::CliPath() + " export-gltf " + poses_path +
                             " --model " + model_path + " --quiet --out ";
    struct Case {
      std::string file, flags;
    };
    const std::vector<Case> cases = {{tag + "_mesh.glb", ""},
                                     {tag + "_mesh.gltf", ""},
                                     {tag + "_gaussians.glb", " --surface gaussians"},
                                     {tag + "_gaussians.gltf", " --surface gaussians"},
                                     {tag + "_skeleton.glb", " --skeleton-only"},
                                     {tag + "_skeleton.gltf", " --skeleton-only"}};
    for (const Case& c : cases) {
      const std::string out = (dir / c.file).string();
      std::string log;
      ASSERT_EQ(RunCommand(base + out + c.flags, &log), 0) << log;
      files.push_back(out);
      // Read back: every frame's joints within 0.1 mm (untracked frames hold frame 9).
      GltfHandAnimation a;
      const Status s = ReadGltfHandAnimation(out, &a);
      ASSERT_TRUE(s.ok()) << s.message();
      ASSERT_EQ(a.times_s.size(), records.size());
      double worst = 0;
      for (size_t k = 0; k < records.size(); ++k) {
        const size_t src = (k >= 10 && k <= 12) ? 9 : k;
        const auto p = a.JointPositions(static_cast<int>(k));
        for (int j = 0; j < kNumJoints; ++j)
          worst = std::max(worst, (p[j] - records[src].hands[0].joints[j]).norm());
      }
      EXPECT_LT(worst, 1e-4) << c.file;
      std::printf("%s: max joint error after read-back %.3g mm\n", c.file.c_str(), worst * 1e3);
    }
  }
  // Two hands in one file (the default of export-gltf for a poses.jsonl with two hand ids):
  // the right hand as above (id 0) and the left one 20 cm to its right (id 1), untracked on
  // frames 20-25, each exported with the model and mesh of its handedness.
  {
    const HandModel right = Model(Handedness::kRight);
    const std::string model_path = (dir / "two_model.json").string();
    ASSERT_TRUE(SaveHandModel(model_path, right).ok());
    std::vector<PoseRecord> records = Motion(right);
    const std::vector<PoseRecord> left = Motion(Model(Handedness::kLeft));
    for (size_t k = 0; k < records.size(); ++k) {
      TrackedHand h = left[k].hands[0];
      h.id = 1;
      h.tracked = !(k >= 20 && k <= 25);
      for (Eigen::Vector3d& p : h.joints) p.x() += 0.2;
      h.dofs[0] += 0.2;
      records[k].hands.push_back(h);
    }
    const std::string poses_path = (dir / "two_poses.jsonl").string();
    ASSERT_TRUE(WritePosesJsonl(poses_path, records).ok());
    for (const std::string& flags : {"--out " + (dir / "two_mesh.glb").string(),
                                    "--out " + (dir / "two_skeleton.gltf").string() + " --skeleton-only"}) {
      std::string log;
      ASSERT_EQ(RunCommand(testing_support::CliPath() + " export-gltf " + poses_path + " --model " +
                               model_path + " --quiet " + flags,
                           &log),
                0)
          << log;
    }
    for (const char* name : {"two_mesh.glb", "two_skeleton.gltf"}) {
      const std::string out = (dir / name).string();
      files.push_back(out);
      std::vector<GltfHandAnimation> hands;
      const Status s = ReadGltfHandAnimations(out, &hands);
      ASSERT_TRUE(s.ok()) << s.message();
      ASSERT_EQ(hands.size(), 2u) << name;
      EXPECT_EQ(hands[1].handedness, "left");
      double worst = 0;
      for (size_t k = 0; k < records.size(); ++k) {
        for (int h = 0; h < 2; ++h) {
          const bool tracked = records[k].hands[h].tracked;
          EXPECT_EQ(hands[h].visible[k], tracked) << name << " hand " << h << " key " << k;
          if (!tracked) continue;
          const auto p = hands[h].JointPositions(static_cast<int>(k));
          for (int j = 0; j < kNumJoints; ++j)
            worst = std::max(worst, (p[j] - records[k].hands[h].joints[j]).norm());
        }
      }
      EXPECT_LT(worst, 1e-4) << name;
      std::printf("%s: 2 hands, max joint error after read-back %.3g mm\n", name, worst * 1e3);
    }
  }
  std::string command = testing_support::SourceDir() + "/tools/validate_gltf.sh";
  for (const std::string& f : files) command += " " + f;
  std::string report;
  const int code = RunCommand(command, &report);
  std::printf("%s", report.c_str());
  ASSERT_NE(code, 2) << "the Khronos glTF-Validator could not run (node or the npm package "
                        "gltf-validator is missing; tools/setup.sh installs it into tools/node/):\n"
                     << report;
  EXPECT_EQ(code, 0) << "glTF-Validator found errors or warnings:\n" << report;
  // Every file reported, with zero errors and zero warnings.
  size_t clean = 0;
  for (size_t at = report.find(": 0 errors, 0 warnings, 0 infos"); at != std::string::npos;
       at = report.find(": 0 errors, 0 warnings, 0 infos", at + 1))
    ++clean;
  EXPECT_EQ(clean, files.size()) << report;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

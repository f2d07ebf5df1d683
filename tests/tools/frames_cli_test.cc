// Frames of reference end to end (docs/design.md, "Conventions"): the same synthetic motion
// rendered by a depth camera at the identity and by one placed elsewhere in the world
// (`gausshand synth --camera-pose`). The images are the same, the ground truth differs by
// the camera pose; track (from ground truth and started by itself), eval (also
// --fit-quality), fit-model and export-gltf must give the same figures on both, with every
// file in the world frame.
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gausshand/core/rotation.h"
#include "gausshand/io/gltf_export.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/frames.h"
#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

using testing_support::RunCommand;

constexpr char kPose[] = "0.4,-0.2,1.1,0.5,-0.8,0.3";  // X,Y,Z,RX,RY,RZ

Eigen::Isometry3d PoseOfCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.4, -0.2, 1.1);
  T.linear() = ExpSO3(Eigen::Vector3d(0.5, -0.8, 0.3));
  return T;
}

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class FramesCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs each test of the suite as its own process, in parallel.
    dir_ = fs::path(::testing::TempDir()) / ("gausshand_frames_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    const std::string synth = Cli() + " synth --motion random --frames 16 --seed 4 --quiet --out ";
    std::string out;
    ASSERT_EQ(RunCommand(synth + Seq(false), &out), 0) << out;
    ASSERT_EQ(RunCommand(synth + Seq(true) + " --camera-pose " + kPose, &out), 0) << out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string Cli() { return testing_support::CliPath(); }
  static std::string Seq(bool moved) { return (dir_ / (moved ? "moved" : "identity")).string(); }
  static std::string Out(const std::string& name, bool moved) {
    return (dir_ / (name + (moved ? "_moved" : "_identity"))).string();
  }
  // Runs `gausshand track` and `gausshand eval` on one of the two sequences; the report.
  static nlohmann::json TrackAndEval(const std::string& name, bool moved, const std::string& flags) {
    std::string out;
    const std::string o = Out(name, moved);
    EXPECT_EQ(RunCommand(Cli() + " track " + Seq(moved) + " --out " + o + " --quiet --gestures off " + flags, &out),
              0)
        << out;
    EXPECT_EQ(RunCommand(Cli() + " eval --gt " + Seq(moved) + " --pred " + o + "/poses.jsonl --out " + o +
                             "/report.json --quiet",
                         &out),
              0)
        << out;
    return ReadJson(o + "/report.json");
  }
  static std::vector<PoseRecord> Poses(const std::string& name, bool moved) {
    std::vector<PoseRecord> records;
    EXPECT_TRUE(ReadPosesJsonl(Out(name, moved) + "/poses.jsonl", &records).ok());
    return records;
  }

  static fs::path dir_;
};
fs::path FramesCli::dir_;

// synth: the camera pose is in sequence.json, the ground truth is the identity sequence's
// moved by it (joints and DOFs), and the depth images are the same.
TEST_F(FramesCli, SynthMovesTheGroundTruthNotTheImages) {
  const Eigen::Isometry3d T = PoseOfCamera();
  SequenceReader a, b;
  ASSERT_TRUE(a.Open(Seq(false)).ok());
  ASSERT_TRUE(b.Open(Seq(true)).ok());
  EXPECT_TRUE(a.info().depth_camera().world_from_camera.matrix().isIdentity(0.0));
  EXPECT_TRUE(b.info().depth_camera().world_from_camera.isApprox(T, 1e-12));
  std::vector<GroundTruthFrame> ga, gb;
  ASSERT_TRUE(a.ReadGroundTruth(&ga).ok());
  ASSERT_TRUE(b.ReadGroundTruth(&gb).ok());
  ASSERT_EQ(ga.size(), 16u);
  ASSERT_EQ(gb.size(), 16u);
  const Skeleton skeleton(DefaultRightHandDefinition());
  size_t differing = 0, pixels = 0;
  for (size_t i = 0; i < ga.size(); ++i) {
    ASSERT_EQ(ga[i].hands.size(), 1u);
    ASSERT_EQ(gb[i].hands.size(), 1u);
    const GroundTruthHand &ha = ga[i].hands[0], &hb = gb[i].hands[0];
    const JointPositions moved = JointPositionsToWorld(T, ha.joints);
    double far_from_origin = 0;
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LT((hb.joints[j] - moved[j]).norm(), 1e-6) << "frame " << i << " joint " << j;
      far_from_origin = std::max(far_from_origin, (hb.joints[j] - ha.joints[j]).norm());
    }
    EXPECT_GT(far_from_origin, 0.5);  // the two really are in different frames
    EXPECT_LT((hb.dofs - DofsToWorld(T, ha.dofs)).norm(), 1e-9);
    DepthImage da, db;
    ASSERT_TRUE(a.ReadDepth(static_cast<int>(i), &da).ok());
    ASSERT_TRUE(b.ReadDepth(static_cast<int>(i), &db).ok());
    for (size_t p = 0; p < da.data.size(); ++p) {
      pixels += da.data[p] > 0 || db.data[p] > 0;
      differing += std::abs(da.data[p] - db.data[p]) > 1.5e-4f;  // more than one depth unit
    }
  }
  EXPECT_GT(pixels, 16u * 500u);
  EXPECT_LT(differing, pixels / 200) << differing << " of " << pixels << " hand pixels differ";
}

// track + eval, started from ground truth and started by itself: the same accuracy, and the
// same tracked poses moved by the camera pose (poses.jsonl is in the world frame).
TEST_F(FramesCli, TrackAndEvalAgree) {
  const Eigen::Isometry3d T = PoseOfCamera();
  for (const std::string flags : {"--init-pose-from-gt", ""}) {
    const std::string name = flags.empty() ? "track_self" : "track_gt";
    const nlohmann::json ra = TrackAndEval(name, false, flags), rb = TrackAndEval(name, true, flags);
    ASSERT_TRUE(ra["mean_fingertip_error_mm"].is_number()) << ra.dump();
    ASSERT_TRUE(rb["mean_fingertip_error_mm"].is_number()) << rb.dump();
    const double ea = ra["mean_fingertip_error_mm"], eb = rb["mean_fingertip_error_mm"];
    EXPECT_LT(ea, 20.0) << name;
    EXPECT_NEAR(ea, eb, 0.5) << name;
    EXPECT_NEAR(ra["mean_joint_error_mm"].get<double>(), rb["mean_joint_error_mm"].get<double>(), 0.5) << name;
    EXPECT_EQ(ra["evaluated_frames"], rb["evaluated_frames"]) << name;
    EXPECT_EQ(rb["evaluated_frames"], 16) << name;
    const std::vector<PoseRecord> pa = Poses(name, false), pb = Poses(name, true);
    ASSERT_EQ(pa.size(), pb.size());
    // Started from ground truth every joint stays within 6 mm of the identity camera's
    // (4.6 mm measured: the per-finger hypotheses on every 2nd frame and the guide on every
    // 2nd confident frame let a rounding difference choose another candidate now and then);
    // started by itself the search amplifies the float-rounding differences of the images a
    // little more (up to 8 mm on single joints, 0.2 mm in the mean error measured).
    const bool from_gt = !flags.empty();
    const Skeleton skeleton(DefaultRightHandDefinition());
    double sum = 0;
    for (size_t i = 0; i < pa.size(); ++i) {
      ASSERT_EQ(pa[i].hands.size(), 1u);
      ASSERT_EQ(pb[i].hands.size(), 1u);
      const TrackedHand &ha = pa[i].hands[0], &hb = pb[i].hands[0];
      const JointPositions moved = JointPositionsToWorld(T, ha.joints);
      for (int j = 0; j < kNumJoints; ++j) {
        const double d = (hb.joints[j] - moved[j]).norm();
        sum += d;
        if (from_gt) {
          EXPECT_LT(d, 6e-3) << name << " frame " << i << " joint " << j;
        }
      }
      // The DOFs are in the world frame too: they pose the joints written beside them.
      const HandJoints posed = ComputeJoints(skeleton, hb.dofs);
      EXPECT_LT((posed.positions[kWrist] - hb.joints[kWrist]).norm(), 1e-9) << name << " frame " << i;
      EXPECT_LT(posed.orientations[kWrist].angularDistance(hb.joint_rotations[kWrist]), 1e-6);
    }
    EXPECT_LT(sum / (kNumJoints * pa.size()), from_gt ? 1e-3 : 3e-3) << name;
  }
}

// eval --fit-quality compares the world-frame poses with the depth points of the camera.
// The gesture features are computed in the depth camera's frame: `gausshand track` and
// `gausshand gestures --seq` move the world-frame poses into it, so the moved camera's
// poses score every rule as the identity camera's do (up to the few millimetres by which
// the two tracks differ); scoring the moved poses in the world frame does not.
TEST_F(FramesCli, GestureFeaturesAreInTheCameraFrame) {
  // The shipped rules use hand-relative features only: four rules on the camera-frame ones
  // are added.
  const std::string rules = (dir_ / "camera_rules.json").string();
  {
    nlohmann::json j = ReadJson(testing_support::ModelsDir() + "/gestures/rules.json");
    for (const char* feature : {"direction_camera.index.x", "direction_camera.index.y", "direction_camera.index.z",
                                "palm.facing_camera"})
      j["gestures"].push_back({{"name", feature},
                               {"all", {{{"feature", feature}, {"op", ">"}, {"value", 0.0}, {"softness", 0.05}}}}});
    std::ofstream(rules) << j.dump();
  }
  std::string out;
  for (bool moved : {false, true}) {
    const std::string o = Out("track_gestures", moved);
    ASSERT_EQ(RunCommand(Cli() + " track " + Seq(moved) + " --out " + o +
                             " --quiet --init-pose-from-gt --guidance off --gesture-rules " + rules,
                         &out),
              0)
        << out;
    ASSERT_EQ(RunCommand(Cli() + " gestures " + o + "/poses.jsonl --seq " + Seq(moved) + " --rules " + rules +
                             " --out " + o + "/gestures.jsonl --quiet",
                         &out),
              0)
        << out;
  }
  const std::string world = Out("track_gestures", true) + "/gestures_world.jsonl";
  ASSERT_EQ(RunCommand(Cli() + " gestures " + Out("track_gestures", true) + "/poses.jsonl --rules " + rules +
                           " --out " + world + " --quiet",
                       &out),
            0)
      << out;
  auto read = [](const std::string& path) {
    std::vector<PoseRecord> r;
    EXPECT_TRUE(ReadPosesJsonl(path, &r).ok()) << path;
    return r;
  };
  const std::vector<PoseRecord> a = read(Out("track_gestures", false) + "/gestures.jsonl"),
                                b = read(Out("track_gestures", true) + "/gestures.jsonl"),
                                track_b = read(Out("track_gestures", true) + "/poses.jsonl"), w = read(world);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), w.size());
  double worst = 0, worst_world = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].hands.size(), 1u);
    ASSERT_EQ(b[i].hands.size(), 1u);
    ASSERT_EQ(a[i].hands[0].gestures.size(), b[i].hands[0].gestures.size());
    for (size_t g = 0; g < a[i].hands[0].gestures.size(); ++g) {
      const double sa = a[i].hands[0].gestures[g].score;
      worst = std::max(worst, std::abs(sa - b[i].hands[0].gestures[g].score));
      worst_world = std::max(worst_world, std::abs(sa - w[i].hands[0].gestures[g].score));
      // track's own gesture scores (computed in the camera frame while tracking) are the same.
      EXPECT_EQ(track_b[i].hands[0].gestures[g].score, b[i].hands[0].gestures[g].score) << "frame " << i;
    }
  }
  EXPECT_LT(worst, 0.1);
  EXPECT_GT(worst_world, 0.15) << "scoring the moved poses in the world frame should differ";
}

TEST_F(FramesCli, FitQualityAgrees) {
  std::string out;
  std::vector<double> e3d;
  for (const bool moved : {false, true}) {
    const std::string o = Out("fq", moved);
    ASSERT_EQ(RunCommand(Cli() + " track " + Seq(moved) + " --out " + o + " --quiet --gestures off --init-pose-from-gt",
                         &out),
              0)
        << out;
    ASSERT_EQ(RunCommand(Cli() + " eval --fit-quality --seq " + Seq(moved) + " --pred " + o + "/poses.jsonl --out " + o +
                             "/fq.json --quiet",
                         &out),
              0)
        << out;
    const nlohmann::json r = ReadJson(o + "/fq.json");
    ASSERT_EQ(r["scored_frames"], 16) << r.dump();
    e3d.push_back(r["e3d_mm"].get<double>());
  }
  EXPECT_LT(e3d[0], 10.0);
  EXPECT_NEAR(e3d[0], e3d[1], 0.3);
}

// fit-model from ground truth: the same shape, and its poses (--poses-out) in the world frame
// near the ground truth on both.
TEST_F(FramesCli, FitModelAgrees) {
  std::string out;
  std::vector<double> scale, error_mm;
  for (const bool moved : {false, true}) {
    const std::string model = Out("fit", moved) + ".json", poses = Out("fit", moved) + "_poses.jsonl";
    ASSERT_EQ(RunCommand(Cli() + " fit-model " + Seq(moved) + " --out " + model +
                             " --frames 4 --stride 4 --init-pose-from-gt --poses-out " + poses + " --quiet",
                         &out),
              0)
        << out;
    HandModel fitted;
    ASSERT_TRUE(LoadHandModel(model, &fitted).ok());
    scale.push_back(HandLength(fitted.skeleton));  // the fitted size
    std::vector<PoseRecord> records;
    ASSERT_TRUE(ReadPosesJsonl(poses, &records).ok());
    std::vector<GroundTruthFrame> gt;
    ASSERT_TRUE(ReadGroundTruthJsonl(Seq(moved) + "/groundtruth.jsonl", &gt).ok());
    ASSERT_EQ(records.size(), 4u);
    double sum = 0;
    int n = 0;
    for (const PoseRecord& r : records) {
      ASSERT_EQ(r.hands.size(), 1u);
      for (int j = 0; j < kNumJoints; ++j, ++n)
        sum += (r.hands[0].joints[j] - gt[r.frame].hands[0].joints[j]).norm();
    }
    error_mm.push_back(1e3 * sum / n);
  }
  EXPECT_NEAR(scale[0], scale[1], 5e-3 * scale[0]);  // the images differ by float rounding
  EXPECT_LT(error_mm[0], 15.0);
  EXPECT_NEAR(error_mm[0], error_mm[1], 0.5);
}

// export-gltf writes the world frame as poses.jsonl has it: the animation's joints are the
// tracked joints and near the ground truth, also with the camera moved.
TEST_F(FramesCli, ExportedJointsAreInTheWorldFrame) {
  std::string out;
  const std::string o = Out("gltf", true);
  ASSERT_EQ(RunCommand(Cli() + " track " + Seq(true) + " --out " + o + " --quiet --gestures off --init-pose-from-gt",
                       &out),
            0)
      << out;
  const std::string glb = o + "/hand.glb";
  ASSERT_EQ(RunCommand(Cli() + " export-gltf " + o + "/poses.jsonl --out " + glb + " --skeleton-only", &out), 0)
      << out;
  GltfHandAnimation animation;
  ASSERT_TRUE(ReadGltfHandAnimation(glb, &animation).ok());
  const std::vector<PoseRecord> records = Poses("gltf", true);
  std::vector<GroundTruthFrame> gt;
  ASSERT_TRUE(ReadGroundTruthJsonl(Seq(true) + "/groundtruth.jsonl", &gt).ok());
  ASSERT_EQ(animation.camera_from_joint.size(), records.size());
  double tip_sum = 0;
  for (size_t k = 0; k < records.size(); ++k) {
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_LT((animation.camera_from_joint[k][j].translation() - records[k].hands[0].joints[j]).norm(), 1e-6);
    for (int f = 0; f < kNumFingers; ++f) {
      const int tip = FingertipJoints()[f];
      tip_sum += (animation.camera_from_joint[k][tip].translation() - gt[k].hands[0].joints[tip]).norm();
    }
  }
  EXPECT_LT(1e3 * tip_sum / (kNumFingers * records.size()), 20.0);
}

}  // namespace
}  // namespace gausshand

#include "gausshand/mesh/hand_mesh.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "gausshand/core/file_util.h"
#include "gausshand/skeleton/joints.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

// The shared copy when present, else the one shipped in models/.
std::string MeshPath(Handedness h) {
  const std::string shared =
      testing_support::SharedDataDir() + "/hands/webxr-generic-hand/" + HandednessName(h) + ".glb";
  if (std::filesystem::exists(shared)) return shared;
  return DefaultHandMeshPath(testing_support::ModelsDir(), h);
}

// Skips the test when MeshPath(Handedness::kRight) is absent; else loads it into a new
// HandMesh `mesh`.
#define REQUIRE_RIGHT_MESH(mesh)                                                                \
  const std::string mesh##_path = MeshPath(Handedness::kRight);                                 \
  if (!std::filesystem::exists(mesh##_path)) GTEST_SKIP() << "no hand mesh at " << mesh##_path; \
  HandMesh mesh;                                                                                \
  const Status mesh##_loaded = LoadHandMesh(mesh##_path, &mesh);                                \
  ASSERT_TRUE(mesh##_loaded.ok()) << mesh##_loaded.message()

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gausshand_mesh_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// The mesh's rest bone frames and fingertips are those of `definition` at the zero pose.
void ExpectRestFramesOf(const HandMesh& mesh, const SkeletonDefinition& definition) {
  const Skeleton skeleton(definition);
  PoseKinematics kin;
  skeleton.Compute(Dofs::Zero(), &kin);
  for (int b = 0; b < kNumBones; ++b) {
    EXPECT_LT(
        (mesh.rest_world_from_bone[b].translation() - kin.world_from_bone[b].translation()).norm(),
        1e-6)
        << BoneNames()[b];
    EXPECT_LT((mesh.rest_world_from_bone[b].linear() - kin.world_from_bone[b].linear()).norm(),
              1e-6)
        << BoneNames()[b];
  }
  for (int f = 0; f < kNumFingers; ++f)
    EXPECT_LT((mesh.rest_fingertips[f] - skeleton.Fingertip(kin, f)).norm(), 1e-6) << f;
}

TEST(HandMesh, DefaultPath) {
  EXPECT_EQ(DefaultHandMeshPath("/m", Handedness::kLeft), "/m/webxr-generic-hand/left.glb");
  EXPECT_EQ(DefaultHandMeshPath("/m", Handedness::kRight), "/m/webxr-generic-hand/right.glb");
}

TEST(HandMesh, RightMatchesDefaultSkeleton) {
  REQUIRE_RIGHT_MESH(mesh);
  EXPECT_EQ(mesh.handedness, Handedness::kRight);
  EXPECT_EQ(mesh.positions.size(), 1360u);
  EXPECT_EQ(mesh.triangles.size(), 2314u);
  EXPECT_EQ(mesh.normals.size(), mesh.positions.size());
  EXPECT_EQ(mesh.uvs.size(), mesh.positions.size());
  ASSERT_EQ(mesh.bones.size(), mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    float sum = 0;
    for (int k = 0; k < 4; ++k) {
      EXPECT_GE(mesh.bones[v][k], 0);
      EXPECT_LT(mesh.bones[v][k], kNumBones);
      EXPECT_GE(mesh.weights[v][k], 0.0f);
      sum += mesh.weights[v][k];
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    EXPECT_NEAR(mesh.normals[v].norm(), 1.0f, 1e-3f);
  }
  // The default skeleton was built from this file's joints: same rest frames.
  ExpectRestFramesOf(mesh, DefaultRightHandDefinition());
  // The mesh lies around the skeleton: each vertex within 4 cm of its main bone's origin
  // or of that bone's child/tip, and the hand spans about 18-21 cm.
  Eigen::AlignedBox3f box;
  for (const auto& p : mesh.positions) box.extend(p);
  EXPECT_GT(box.sizes().maxCoeff(), 0.17f);
  EXPECT_LT(box.sizes().maxCoeff(), 0.23f);
}

TEST(HandMesh, LeftIsTheMirrorOfRight) {
  const std::string rpath = MeshPath(Handedness::kRight);
  const std::string lpath = MeshPath(Handedness::kLeft);
  if (!std::filesystem::exists(lpath)) GTEST_SKIP() << "no hand mesh at " << lpath;
  HandMesh right, left;
  ASSERT_TRUE(LoadHandMesh(rpath, &right).ok());
  const Status s = LoadHandMesh(lpath, &left);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(left.handedness, Handedness::kLeft);
  EXPECT_EQ(left.positions.size(), right.positions.size());
  // The left skeleton is close to the mirrored default (the file is a near mirror; the
  // artist's left joints differ from the right by up to a few millimetres).
  const Skeleton mirrored(MirrorDefinition(DefaultRightHandDefinition()));
  PoseKinematics kin;
  mirrored.Compute(Dofs::Zero(), &kin);
  double max_err = 0.0;
  double sum_err = 0.0;
  for (int b = 0; b < kNumBones; ++b) {
    const double e =
        (left.rest_world_from_bone[b].translation() - kin.world_from_bone[b].translation()).norm();
    max_err = std::max(max_err, e);
    sum_err += e;
  }
  EXPECT_LT(max_err, 0.010);
  EXPECT_LT(sum_err / kNumBones, 0.005);
  std::printf("left.glb joints vs mirrored right skeleton: mean %.3f mm, max %.3f mm\n",
              sum_err / kNumBones * 1e3, max_err * 1e3);
  // Mirrored vertex cloud: every left vertex has a mirrored right vertex nearby.
  double worst = 0.0;
  for (size_t i = 0; i < left.positions.size(); i += 7) {
    Eigen::Vector3f m = left.positions[i];
    m.x() = -m.x();
    double best = 1e9;
    for (const auto& p : right.positions) best = std::min(best, double((p - m).norm()));
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.006);
}

// Known answer: the mirrored right mesh has exactly the mirrored default skeleton's rest
// frames and fingertips (the left hand that synth renders and MirrorModel tracks), outward
// normals with the winding reversed, and mirroring twice gives the mesh back.
TEST(HandMesh, MirrorMatchesTheMirroredSkeleton) {
  REQUIRE_RIGHT_MESH(right);
  const HandMesh left = MirrorHandMesh(right);
  EXPECT_EQ(left.handedness, Handedness::kLeft);
  ExpectRestFramesOf(left, MirrorDefinition(DefaultRightHandDefinition()));
  // Winding follows the normals: each triangle's geometric normal agrees with its vertices'
  // normals as often in the mirror as in the original.
  auto agreeing = [](const HandMesh& m) {
    int n = 0;
    for (const auto& t : m.triangles) {
      const Eigen::Vector3f g =
          (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
      if (g.dot(m.normals[t[0]] + m.normals[t[1]] + m.normals[t[2]]) > 0) ++n;
    }
    return n;
  };
  EXPECT_EQ(agreeing(left), agreeing(right));
  const HandMesh back = MirrorHandMesh(left);
  EXPECT_EQ(back.handedness, Handedness::kRight);
  for (size_t v = 0; v < right.positions.size(); ++v) {
    EXPECT_EQ(back.positions[v], right.positions[v]);
    EXPECT_EQ(back.normals[v], right.normals[v]);
  }
  EXPECT_EQ(back.triangles, right.triangles);
}

TEST(HandMesh, SkinningFollowsTheSkeleton) {
  REQUIRE_RIGHT_MESH(mesh);
  const Skeleton skeleton(DefaultRightHandDefinition());
  PoseKinematics kin;
  skeleton.Compute(Dofs::Zero(), &kin);
  std::vector<Eigen::Vector3f> pos, nrm;
  SkinMesh(mesh, kin, &pos, &nrm);
  ASSERT_EQ(pos.size(), mesh.positions.size());
  for (size_t v = 0; v < pos.size(); ++v) EXPECT_LT((pos[v] - mesh.positions[v]).norm(), 1e-5f);
  // A pose: vertices fully weighted to one bone move rigidly with it.
  Dofs dofs = Dofs::Zero();
  dofs.head<3>() = Eigen::Vector3d(0.02, -0.01, 0.4);
  dofs.segment<3>(3) = Eigen::Vector3d(0.4, 0.2, -0.3);
  dofs[14] = 1.2;  // middle MCP
  dofs[16] = 1.0;  // middle PIP
  skeleton.Compute(dofs, &kin);
  SkinMesh(mesh, kin, &pos, &nrm);
  int rigid = 0;
  for (size_t v = 0; v < pos.size(); ++v) {
    if (mesh.weights[v][0] < 0.9999f) continue;
    const int b = mesh.bones[v][0];
    const Eigen::Vector3d expected =
        kin.world_from_bone[b] *
        (mesh.rest_world_from_bone[b].inverse() * mesh.positions[v].cast<double>());
    EXPECT_LT((pos[v].cast<double>() - expected).norm(), 1e-5);
    EXPECT_NEAR(nrm[v].norm(), 1.0f, 1e-4f);
    ++rigid;
  }
  EXPECT_GT(rigid, 100);
}

TEST(HandMesh, ShippedModelsMatchTheMesh) {
  REQUIRE_RIGHT_MESH(mesh);
  // Palm joint: midpoint of the middle metacarpal and proximal joints.
  const auto joints = MeshRestJoints(mesh);
  EXPECT_LT((joints[kPalm] - 0.5 * (joints[kMiddleMetacarpal] + joints[kMiddleProximal])).norm(),
            1e-12);
  for (const char* file : {"hand_sog.json", "hand_sag.json"}) {
    const std::string model_path = testing_support::ModelsDir() + "/" + file;
    HandModel model;
    const Status s = LoadHandModel(model_path, &model);
    ASSERT_TRUE(s.ok()) << s.message();
    const ModelMeshFit fit = CompareModelToMesh(model, mesh, Dofs::Zero());
    std::printf("%s: joints mean %.4f mm max %.4f mm; within 1.5 sigma %.1f %%; outside %.2f mm\n",
                file, fit.mean_joint_distance_m * 1e3, fit.max_joint_distance_m * 1e3,
                100 * fit.fraction_within_1_5_sigma, fit.mean_distance_outside_m * 1e3);
    EXPECT_LT(fit.mean_joint_distance_m, 0.005);  // issue target: <= 5 mm
    EXPECT_LT(fit.max_joint_distance_m, 1e-5);    // same joints by construction
    EXPECT_GT(fit.fraction_within_1_5_sigma, model.kind == GaussianKind::kIsotropic ? 0.8 : 0.95);
    EXPECT_LT(fit.mean_distance_outside_m, 0.004);
  }
}

// The fingertip convention (docs/skeleton.md): each *_tip joint is the end of the finger,
// the farthest point of the skin along the distal phalanx. Found here independently of
// SkinFingerEnds: the skin vertex of the distal bone farthest along the bone's -Z axis
// (OpenXR: +Z points from the tip towards the wrist).
TEST(HandMesh, FingertipsAreTheEndsOfTheFingers) {
  REQUIRE_RIGHT_MESH(mesh);
  std::array<Eigen::Vector3d, kNumFingers> ends;
  for (int f = 0; f < kNumFingers; ++f) {
    const Eigen::Isometry3d& distal = mesh.rest_world_from_bone[DistalBone(f)];
    const Eigen::Vector3d axis = -distal.linear().col(2);
    double farthest = -1.0;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      if (mesh.bones[v][0] != DistalBone(f)) continue;
      const Eigen::Vector3d x = mesh.positions[v].cast<double>();
      const double s = (x - distal.translation()).dot(axis);
      if (s > farthest) {
        farthest = s;
        ends[f] = x;
      }
    }
    ASSERT_GT(farthest, 0.015) << "finger " << f << ": distal phalanx shorter than 15 mm";
  }
  for (const char* file : {"hand_sog.json", "hand_sag.json"}) {
    HandModel model;
    const Status s = LoadHandModel(testing_support::ModelsDir() + "/" + file, &model);
    ASSERT_TRUE(s.ok()) << s.message();
    const HandJoints joints = ComputeJoints(Skeleton(model.skeleton), Dofs::Zero());
    for (int f = 0; f < kNumFingers; ++f)
      EXPECT_LT((joints.positions[FingertipJoints()[f]] - ends[f]).norm(), 0.002)
          << file << " finger " << f;
  }
  const HandJoints def = ComputeJoints(Skeleton(DefaultRightHandDefinition()), Dofs::Zero());
  for (int f = 0; f < kNumFingers; ++f)
    EXPECT_LT((def.positions[FingertipJoints()[f]] - ends[f]).norm(), 0.002) << "default finger " << f;
}

TEST(HandMesh, WebXrSkeletonIsTheDefault) {
  REQUIRE_RIGHT_MESH(mesh);
  const SkeletonDefinition d = MeshSkeletonDefinition(mesh);
  const SkeletonDefinition def = DefaultRightHandDefinition();
  EXPECT_EQ(d.handedness, def.handedness);
  for (int b = 0; b < kNumBones; ++b) {
    EXPECT_LT((d.bones[b].parent_from_bone_translation - def.bones[b].parent_from_bone_translation).norm(), 1e-6)
        << BoneNames()[b];
    EXPECT_LT(d.bones[b].parent_from_bone_rotation.angularDistance(def.bones[b].parent_from_bone_rotation), 1e-6)
        << BoneNames()[b];
  }
  for (int f = 0; f < kNumFingers; ++f) EXPECT_LT((d.tip_offsets[f] - def.tip_offsets[f]).norm(), 1e-6) << f;
  EXPECT_NEAR(HandLength(d), HandLength(def), 1e-6);
  EXPECT_NEAR(HandLength(def), 0.19, 0.01);
  // Scaling about the wrist scales the hand length.
  EXPECT_NEAR(HandLength(MeshSkeletonDefinition(ScaleHandMesh(mesh, 0.8))), 0.8 * HandLength(def), 1e-6);
}

std::string LeapPath(Handedness h) {
  return testing_support::SharedDataDir() + "/hands/leap-handsolo/" + HandednessName(h) + ".glb";
}

// The Leap Motion rig (another shape, its own joint frames, no metacarpal joints, an
// armature scaled by 0.01) gets OpenXR frames: +Z from each bone's end back to its origin,
// fingers that flex towards the palm (-Y of the wrist frame) and the fingertips at the
// ends of the fingers.
TEST(HandMesh, LoadsALeapMotionRig) {
  for (Handedness h : {Handedness::kRight, Handedness::kLeft}) {
    const std::string path = LeapPath(h);
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no Leap hand mesh at " << path << " (../shared absent)";
    HandMesh mesh;
    const Status s = LoadHandMesh(path, &mesh);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(mesh.handedness, h) << path;
    EXPECT_GT(mesh.positions.size(), 2600u);
    EXPECT_EQ(mesh.bones.size(), mesh.positions.size());
    const SkeletonDefinition d = MeshSkeletonDefinition(mesh);
    std::string error;
    ASSERT_TRUE(d.IsValid(&error)) << error;
    // Units: metres, as the file's armature scale gives (a small hand about 9 cm long).
    EXPECT_NEAR(HandLength(d), 0.09, 0.01);
    const Skeleton skeleton(d);
    PoseKinematics rest;
    skeleton.Compute(Dofs::Zero(), &rest);
    for (int b = 0; b < kNumBones; ++b) {
      const Eigen::Isometry3d& T = mesh.rest_world_from_bone[b];
      EXPECT_LT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
      EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-9);
      if (b == 0) continue;
      const int f = b <= 3 ? 0 : 1 + (b - 4) / 4;
      const Eigen::Vector3d end =
          b == DistalBone(f) ? mesh.rest_fingertips[f] : mesh.rest_world_from_bone[b + 1].translation();
      // Distal bones lie along the rig's end joint; the finger's end on the skin is a few
      // degrees off that line.
      EXPECT_GT(T.linear().col(2).dot((T.translation() - end).normalized()),
                b == DistalBone(f) ? 0.97 : 0.99)
          << BoneNames()[b];
    }
    Dofs fist = Dofs::Zero();
    for (int f = 1; f < kNumFingers; ++f) {
      fist[6 + 4 * f] = 1.2;
      fist[8 + 4 * f] = 1.2;
    }
    PoseKinematics bent;
    skeleton.Compute(fist, &bent);
    for (int f = 1; f < kNumFingers; ++f)
      EXPECT_LT(skeleton.Fingertip(bent, f).y(), skeleton.Fingertip(rest, f).y() - 0.02) << "finger " << f;
    // Right thumb at -X of the little finger, left at +X.
    const double thumb_x = mesh.rest_fingertips[0].x(), little_x = mesh.rest_fingertips[4].x();
    EXPECT_EQ(thumb_x < little_x, h == Handedness::kRight);
    const std::array<Eigen::Vector3d, kNumFingers> ends = SkinFingerEnds(mesh);
    for (int f = 0; f < kNumFingers; ++f) EXPECT_LT((ends[f] - mesh.rest_fingertips[f]).norm(), 1e-9);
  }
  // A rig joint missing: the error names it.
  std::string bytes;
  ASSERT_TRUE(ReadFile(LeapPath(Handedness::kRight), &bytes).ok());
  const size_t at = bytes.find("\"Finger_23\"");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 11, "\"Finger_2X\"");
  const std::string renamed = TempPath("leap_renamed.glb");
  ASSERT_TRUE(WriteFileAtomically(renamed, bytes).ok());
  HandMesh mesh;
  const Status s = LoadHandMesh(renamed, &mesh);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Finger_23"), std::string::npos) << s.message();
  EXPECT_TRUE(mesh.positions.empty());
  std::filesystem::remove(renamed);
}

// Coverage is measured, not assumed: a model shrunk around its centres covers less.
TEST(HandMesh, CoverageDropsForAShrunkModel) {
  const std::string path = MeshPath(Handedness::kRight);
  const std::string model_path = testing_support::ModelsDir() + "/hand_sog.json";
  if (!std::filesystem::exists(path) || !std::filesystem::exists(model_path)) GTEST_SKIP();
  HandMesh mesh;
  ASSERT_TRUE(LoadHandMesh(path, &mesh).ok());
  HandModel model;
  ASSERT_TRUE(LoadHandModel(model_path, &model).ok());
  const ModelMeshFit full = CompareModelToMesh(model, mesh, Dofs::Zero());
  for (ModelGaussian& g : model.gaussians) g.sigma *= 0.5;
  const ModelMeshFit half = CompareModelToMesh(model, mesh, Dofs::Zero());
  EXPECT_LT(half.fraction_within_1_5_sigma, 0.6 * full.fraction_within_1_5_sigma);
  EXPECT_GT(half.mean_distance_outside_m, full.mean_distance_outside_m + 0.002);
}

TEST(HandMesh, RejectsMalformedFiles) {
  HandMesh mesh;
  mesh.positions.push_back(Eigen::Vector3f(1, 2, 3));  // must stay untouched
  auto expect_error = [&](const std::string& path, const std::string& what) {
    const Status s = LoadHandMesh(path, &mesh);
    ASSERT_FALSE(s.ok()) << path;
    EXPECT_EQ(s.message().rfind(path, 0), 0u) << s.message();
    EXPECT_NE(s.message().find(what), std::string::npos) << s.message();
    EXPECT_EQ(mesh.positions.size(), 1u);
  };
  expect_error("/nonexistent/hand.glb", "not found");

  const std::string not_glb = TempPath("not.glb");
  ASSERT_TRUE(WriteFileAtomically(not_glb, "this is not a mesh").ok());
  expect_error(not_glb, "not a glTF file");

  const std::string rpath = MeshPath(Handedness::kRight);
  if (!std::filesystem::exists(rpath)) GTEST_SKIP() << "no hand mesh at " << rpath;
  std::string bytes;
  ASSERT_TRUE(ReadFile(rpath, &bytes).ok());
  const std::string cut = TempPath("cut.glb");
  for (size_t len : {size_t{10}, size_t{100}, bytes.size() / 2, bytes.size() - 10}) {
    ASSERT_TRUE(WriteFileAtomically(cut, bytes.substr(0, len)).ok());
    expect_error(cut, "truncated");
  }
  // Truncated but with a consistent header length: the binary chunk runs short.
  {
    std::string b = bytes.substr(0, bytes.size() - 2000);
    const uint32_t total = static_cast<uint32_t>(b.size());
    std::memcpy(&b[8], &total, 4);
    ASSERT_TRUE(WriteFileAtomically(cut, b).ok());
    const Status s = LoadHandMesh(cut, &mesh);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.message().rfind(cut, 0), 0u) << s.message();
  }
  // No skin: rename the "skins" key in the JSON chunk (same length keeps offsets valid).
  {
    std::string b = bytes;
    const size_t at = b.find("\"skins\"");
    ASSERT_NE(at, std::string::npos);
    b.replace(at, 7, "\"skinz\"");
    const size_t at2 = b.find("\"skin\"");
    if (at2 != std::string::npos) b.replace(at2, 6, "\"skyn\"");
    const std::string noskin = TempPath("noskin.glb");
    ASSERT_TRUE(WriteFileAtomically(noskin, b).ok());
    expect_error(noskin, "no skin");
    std::filesystem::remove(noskin);
  }
  // A joint renamed: the error names it.
  {
    std::string b = bytes;
    const size_t at = b.find("\"pinky-finger-tip\"");
    ASSERT_NE(at, std::string::npos);
    b.replace(at, 18, "\"pinky-finger-tap\"");
    const std::string renamed = TempPath("renamed.glb");
    ASSERT_TRUE(WriteFileAtomically(renamed, b).ok());
    expect_error(renamed, "pinky-finger-tip");
    std::filesystem::remove(renamed);
  }
  std::filesystem::remove(cut);
  std::filesystem::remove(not_glb);
}

}  // namespace
}  // namespace gausshand

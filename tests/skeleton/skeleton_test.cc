#include "gausshand/skeleton/skeleton.h"

#include <random>
#include <string>

#include <gtest/gtest.h>

#include "gausshand/core/rotation.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {
namespace {

Dofs RandomPose(const DofLimits& limits, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Dofs d;
  for (int k = 0; k < 3; ++k) d[k] = -0.2 + 0.4 * u(*rng);
  d[2] += 0.5;
  Eigen::Vector3d axis(u(*rng) - 0.5, u(*rng) - 0.5, u(*rng) - 0.5);
  d.segment<3>(3) = axis.normalized() * (M_PI - 1e-3) * u(*rng);
  for (int k = 6; k < kNumDofs; ++k)
    d[k] = limits.lower[k] + (limits.upper[k] - limits.lower[k]) * u(*rng);
  return d;
}

// Central differences of a point attached to `bone` at local offset `offset`.
Eigen::Matrix<double, 3, kNumDofs> NumericJacobian(const Skeleton& s, const Dofs& d, int bone,
                                                   const Eigen::Vector3d& offset) {
  const double h = 1e-6;
  Eigen::Matrix<double, 3, kNumDofs> J;
  for (int k = 0; k < kNumDofs; ++k) {
    Dofs step = Dofs::Zero();
    step[k] = h;
    PoseKinematics kp, km;
    s.Compute(ApplyStep(d, step), &kp);
    s.Compute(ApplyStep(d, -step), &km);
    J.col(k) = (kp.world_from_bone[bone] * offset - km.world_from_bone[bone] * offset) / (2 * h);
  }
  return J;
}

class SkeletonBothHands : public ::testing::TestWithParam<Handedness> {
 protected:
  SkeletonDefinition Definition() const {
    const SkeletonDefinition right = DefaultRightHandDefinition();
    return GetParam() == Handedness::kRight ? right : MirrorDefinition(right);
  }
};

TEST_P(SkeletonBothHands, PointJacobianMatchesCentralDifferencesOver1000Poses) {
  const Skeleton s(Definition());
  std::mt19937 rng(GetParam() == Handedness::kRight ? 1 : 2);
  std::uniform_int_distribution<int> bone_dist(0, kNumBones - 1);
  std::uniform_real_distribution<double> off(-0.02, 0.02);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Dofs d = RandomPose(s.definition().limits, &rng);
    const int bone = bone_dist(rng);
    const Eigen::Vector3d offset(off(rng), off(rng), off(rng));
    PoseKinematics kin;
    s.Compute(d, &kin);
    Eigen::Matrix<double, 3, kNumDofs> J;
    s.PointJacobian(kin, bone, kin.world_from_bone[bone] * offset, &J);
    const auto Jn = NumericJacobian(s, d, bone, offset);
    const double rel = (J - Jn).norm() / std::max(1.0, Jn.norm());
    worst = std::max(worst, rel);
    ASSERT_LE(rel, 1e-6) << "pose " << i << " bone " << BoneNames()[bone];
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST_P(SkeletonBothHands, JointJacobiansMatchCentralDifferences) {
  const Skeleton s(Definition());
  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Dofs d = RandomPose(s.definition().limits, &rng);
    PoseKinematics kin;
    s.Compute(d, &kin);
    for (int j = 0; j < kNumJoints; ++j) {
      Eigen::Matrix<double, 3, kNumDofs> J, Jn;
      JointJacobian(s, kin, j, &J);
      const double h = 1e-6;
      for (int k = 0; k < kNumDofs; ++k) {
        Dofs step = Dofs::Zero();
        step[k] = h;
        Jn.col(k) = (ComputeJoints(s, ApplyStep(d, step)).positions[j] -
                     ComputeJoints(s, ApplyStep(d, -step)).positions[j]) / (2 * h);
      }
      ASSERT_LE((J - Jn).norm() / std::max(1.0, Jn.norm()), 1e-6) << JointNames()[j];
    }
  }
}

TEST_P(SkeletonBothHands, RestPoseReproducesDefinitionAndBoneFramesAreRotations) {
  const Skeleton s(Definition());
  PoseKinematics kin;
  s.Compute(Dofs::Zero(), &kin);
  EXPECT_TRUE(kin.world_from_bone[0].isApprox(Eigen::Isometry3d::Identity()));
  for (int b = 1; b < kNumBones; ++b) {
    const auto& def = s.definition().bones[b];
    const Eigen::Isometry3d parent = kin.world_from_bone[BoneParent(b)];
    const Eigen::Isometry3d rel = parent.inverse() * kin.world_from_bone[b];
    EXPECT_LT((rel.translation() - def.parent_from_bone_translation).norm(), 1e-12);
    EXPECT_NEAR(rel.linear().determinant(), 1.0, 1e-12);
  }
}

TEST_P(SkeletonBothHands, FlexionCurlsTowardsPalmAndAxesFollowOpenXr) {
  const Skeleton s(Definition());
  PoseKinematics kin;
  s.Compute(Dofs::Zero(), &kin);
  // +Z of each phalanx points from its child towards the wrist (within 35 degrees).
  for (int f = 1; f < kNumFingers; ++f) {
    const int proximal = 5 + 4 * (f - 1);
    const Eigen::Vector3d dir = (kin.world_from_bone[proximal].translation() -
                                 kin.world_from_bone[proximal + 1].translation())
                                    .normalized();
    EXPECT_GT(dir.dot(kin.world_from_bone[proximal].linear().col(2)), std::cos(35 * M_PI / 180));
  }
  // Flexing the index MCP moves the tip towards the palm side (-Y of the wrist frame).
  Dofs d = Dofs::Zero();
  const Eigen::Vector3d tip0 = s.Fingertip(kin, 1);
  d[10] = 1.0;
  s.Compute(d, &kin);
  EXPECT_LT(s.Fingertip(kin, 1).y() - tip0.y(), -0.03);
}

TEST_P(SkeletonBothHands, ClampAndLimitViolation) {
  const Skeleton s(Definition());
  Dofs d = Dofs::Zero();
  d[12] = 3.0;    // index PIP beyond 110 degrees
  d[11] = -1.0;   // index abduction below -20 degrees
  d[0] = 100.0;   // translation is unlimited
  const Dofs c = s.Clamp(d);
  EXPECT_DOUBLE_EQ(c[12], s.definition().limits.upper[12]);
  EXPECT_DOUBLE_EQ(c[11], s.definition().limits.lower[11]);
  EXPECT_DOUBLE_EQ(c[0], 100.0);
  Dofs g;
  const double e = s.LimitViolation(d, &g);
  const double v1 = 3.0 - s.definition().limits.upper[12];
  const double v2 = -1.0 - s.definition().limits.lower[11];
  EXPECT_NEAR(e, v1 * v1 + v2 * v2, 1e-12);
  EXPECT_NEAR(g[12], 2 * v1, 1e-12);
  EXPECT_NEAR(g[11], 2 * v2, 1e-12);
  EXPECT_DOUBLE_EQ(s.LimitViolation(c, nullptr), 0.0);
  // Gradient against central differences.
  for (int k = 6; k < kNumDofs; ++k) {
    Dofs p = d, m = d;
    p[k] += 1e-6;
    m[k] -= 1e-6;
    EXPECT_NEAR(g[k], (s.LimitViolation(p, nullptr) - s.LimitViolation(m, nullptr)) / 2e-6, 1e-5);
  }
}

INSTANTIATE_TEST_SUITE_P(Hands, SkeletonBothHands,
                         ::testing::Values(Handedness::kRight, Handedness::kLeft),
                         [](const auto& info) { return std::string(HandednessName(info.param)); });

TEST(SkeletonTest, LeftIsMirrorOfRightForEveryPose) {
  const Skeleton right(DefaultRightHandDefinition());
  const Skeleton left(MirrorDefinition(DefaultRightHandDefinition()));
  EXPECT_EQ(left.handedness(), Handedness::kLeft);
  std::mt19937 rng(5);
  const Eigen::Matrix3d S = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  for (int i = 0; i < 100; ++i) {
    Dofs d = RandomPose(right.definition().limits, &rng);
    d.head<6>().setZero();  // mirror in the wrist frame
    const HandJoints jr = ComputeJoints(right, d);
    const HandJoints jl = ComputeJoints(left, d);
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LT((jl.positions[j] - S * jr.positions[j]).norm(), 1e-12) << JointNames()[j];
      // +Y and +Z mirror; X follows from right-handedness.
      const Eigen::Matrix3d Rr = jr.orientations[j].toRotationMatrix();
      const Eigen::Matrix3d Rl = jl.orientations[j].toRotationMatrix();
      EXPECT_LT((Rl.col(1) - S * Rr.col(1)).norm(), 1e-9);
      EXPECT_LT((Rl.col(2) - S * Rr.col(2)).norm(), 1e-9);
      EXPECT_NEAR(Rl.determinant(), 1.0, 1e-9);
    }
  }
}

TEST(SkeletonTest, DefaultHandIsAdultSized) {
  const Skeleton s(DefaultRightHandDefinition());
  const HandJoints j = ComputeJoints(s, Dofs::Zero());
  const double len = (j.positions[kMiddleTip] - j.positions[kWrist]).norm();
  EXPECT_GT(len, 0.17);
  EXPECT_LT(len, 0.21);
}

TEST(SkeletonTest, ScaleDefinitionScalesJoints) {
  const Skeleton a(DefaultRightHandDefinition());
  const Skeleton b(ScaleDefinition(DefaultRightHandDefinition(), 1.15));
  const HandJoints ja = ComputeJoints(a, Dofs::Zero()), jb = ComputeJoints(b, Dofs::Zero());
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_LT((jb.positions[j] - 1.15 * ja.positions[j]).norm(), 1e-12);
}

TEST(SkeletonTest, InvalidDefinitionIsRejected) {
  SkeletonDefinition d = DefaultRightHandDefinition();
  std::string error;
  EXPECT_TRUE(d.IsValid(&error)) << error;
  d.bones[5].parent_from_bone_translation.x() = std::nan("");
  EXPECT_FALSE(d.IsValid(&error));
  EXPECT_NE(error.find("index_proximal"), std::string::npos);
  d = DefaultRightHandDefinition();
  d.limits.lower[12] = 2.0;
  d.limits.upper[12] = 1.0;
  EXPECT_FALSE(d.IsValid(&error));
  EXPECT_NE(error.find("index_pip_flexion"), std::string::npos);
}

TEST(SkeletonTest, ApplyStepComposesRotationOnTheLeft) {
  Dofs d = Dofs::Zero();
  d.segment<3>(3) = Eigen::Vector3d(0.4, -0.3, 0.2);
  Dofs step = Dofs::Zero();
  step.segment<3>(3) = Eigen::Vector3d(0.1, 0.0, -0.05);
  step[10] = 0.2;
  const Dofs out = ApplyStep(d, step);
  EXPECT_LT((ExpSO3(out.segment<3>(3)) - ExpSO3(step.segment<3>(3)) * ExpSO3(d.segment<3>(3))).norm(),
            1e-12);
  EXPECT_DOUBLE_EQ(out[10], 0.2);
}

// The index helpers agree with the names of the DOFs and bones.
const char* const kFingerNames[kNumFingers] = {"thumb", "index", "middle", "ring", "little"};

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(SkeletonIndexTest, FingerDofNamesTheFingersDofs) {
  EXPECT_EQ(FingerDof(0), 6);
  EXPECT_EQ(FingerDof(4, 3), kNumDofs - 1);
  const char* const kThumb[4] = {"cmc_flexion", "cmc_abduction", "mcp_flexion", "ip_flexion"};
  const char* const kFinger[4] = {"mcp_flexion", "mcp_abduction", "pip_flexion", "dip_flexion"};
  for (int f = 0; f < kNumFingers; ++f)
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(DofNames()[FingerDof(f, k)],
                std::string(kFingerNames[f]) + "_" + (f == 0 ? kThumb[k] : kFinger[k]));
      EXPECT_EQ(FingerOfBone(BoneOfDof(FingerDof(f, k))), f);
    }
}

TEST(SkeletonIndexTest, FingerOfBoneAndFirstBoneFollowTheBoneNames) {
  EXPECT_EQ(FingerOfBone(0), -1);
  for (int b = 1; b < kNumBones; ++b) {
    const int f = FingerOfBone(b);
    ASSERT_GE(f, 0) << b;
    ASSERT_LT(f, kNumFingers) << b;
    EXPECT_TRUE(StartsWith(BoneNames()[b], kFingerNames[f])) << BoneNames()[b];
  }
  for (int f = 0; f < kNumFingers; ++f) {
    EXPECT_EQ(BoneNames()[FirstBoneOfFinger(f)], std::string(kFingerNames[f]) + "_metacarpal");
    EXPECT_EQ(FingerOfBone(FirstBoneOfFinger(f)), f);
    EXPECT_EQ(FingerOfBone(DistalBone(f)), f);
    EXPECT_EQ(BoneParent(FirstBoneOfFinger(f)), 0);
  }
}

TEST(SkeletonIndexTest, MetacarpalsAndPhalanges) {
  int metacarpals = 0, phalanges = 0;
  for (int b = 0; b < kNumBones; ++b) {
    const std::string& name = BoneNames()[b];
    const bool metacarpal = name.find("metacarpal") != std::string::npos;
    EXPECT_EQ(IsFingerMetacarpal(b), metacarpal && b != 1) << name;  // thumb's is not rigid
    EXPECT_EQ(IsPhalanxBone(b), b != 0 && !metacarpal) << name;
    metacarpals += IsFingerMetacarpal(b);
    phalanges += IsPhalanxBone(b);
  }
  EXPECT_EQ(metacarpals, 4);
  EXPECT_EQ(phalanges, 2 + 4 * 3);
  EXPECT_FALSE(IsFingerMetacarpal(-1));
  EXPECT_FALSE(IsFingerMetacarpal(kNumBones));
}

}  // namespace
}  // namespace gausshand

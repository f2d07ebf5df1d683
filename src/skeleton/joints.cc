#include "gausshand/skeleton/joints.h"

#include "gausshand/core/status.h"

namespace gausshand {
namespace {

// For joint j: the bone it rides on, and whether it is that bone's origin (else a tip, or
// the palm).
struct JointSource {
  int bone;
  enum Kind { kOrigin, kTip, kPalmMid } kind;
  int finger;  // for tips
};

std::array<JointSource, kNumJoints> MakeJointSources() {
  std::array<JointSource, kNumJoints> s{};
  s[kPalm] = {8, JointSource::kPalmMid, -1};
  s[kWrist] = {0, JointSource::kOrigin, -1};
  for (int i = 0; i < 3; ++i) s[kThumbMetacarpal + i] = {1 + i, JointSource::kOrigin, -1};
  s[kThumbTip] = {3, JointSource::kTip, 0};
  for (int f = 1; f < kNumFingers; ++f) {
    const int j0 = kIndexMetacarpal + 5 * (f - 1);
    const int b0 = FirstBoneOfFinger(f);
    for (int i = 0; i < 4; ++i) s[j0 + i] = {b0 + i, JointSource::kOrigin, -1};
    s[j0 + 4] = {b0 + 3, JointSource::kTip, f};
  }
  return s;
}
const std::array<JointSource, kNumJoints> kJointSources = MakeJointSources();

Eigen::Vector3d JointPosition(const Skeleton& skeleton, const PoseKinematics& kin, int j) {
  const JointSource& s = kJointSources[j];
  switch (s.kind) {
    case JointSource::kOrigin:
      return kin.world_from_bone[s.bone].translation();
    case JointSource::kTip:
      return skeleton.Fingertip(kin, s.finger);
    case JointSource::kPalmMid:
      return 0.5 * (kin.world_from_bone[8].translation() + kin.world_from_bone[9].translation());
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace

const std::array<std::string, kNumJoints>& JointNames() {
  static const std::array<std::string, kNumJoints> names = {
      "palm", "wrist",
      "thumb_metacarpal", "thumb_proximal", "thumb_distal", "thumb_tip",
      "index_metacarpal", "index_proximal", "index_intermediate", "index_distal", "index_tip",
      "middle_metacarpal", "middle_proximal", "middle_intermediate", "middle_distal", "middle_tip",
      "ring_metacarpal", "ring_proximal", "ring_intermediate", "ring_distal", "ring_tip",
      "little_metacarpal", "little_proximal", "little_intermediate", "little_distal", "little_tip"};
  return names;
}

const std::array<int, kNumFingers>& FingertipJoints() {
  static const std::array<int, kNumFingers> tips = {kThumbTip, kIndexTip, kMiddleTip, kRingTip,
                                                    kLittleTip};
  return tips;
}

std::array<double, kNumJoints> DefaultJointRadii() {
  // Approximate half-thicknesses of an adult hand (metres), OpenXR's `radius`.
  std::array<double, kNumJoints> r{};
  r[kPalm] = 0.025;
  r[kWrist] = 0.022;
  const double thumb[4] = {0.017, 0.011, 0.0095, 0.008};
  for (int i = 0; i < 4; ++i) r[kThumbMetacarpal + i] = thumb[i];
  const double finger[4][5] = {{0.020, 0.0095, 0.0082, 0.0072, 0.0065},
                               {0.020, 0.0100, 0.0085, 0.0075, 0.0068},
                               {0.019, 0.0092, 0.0080, 0.0070, 0.0062},
                               {0.018, 0.0082, 0.0070, 0.0062, 0.0056}};
  for (int f = 0; f < 4; ++f)
    for (int i = 0; i < 5; ++i) r[kIndexMetacarpal + 5 * f + i] = finger[f][i];
  return r;
}

int BoneOfJoint(int joint) {
  GH_CHECK(joint >= 0 && joint < kNumJoints, "joint index out of range");
  return kJointSources[joint].bone;
}

int JointOfBone(int bone) {
  GH_CHECK(bone >= 0 && bone < kNumBones, "bone index out of range");
  if (bone == 0) return kWrist;
  if (bone <= 3) return kThumbMetacarpal + bone - 1;
  const int f = FingerOfBone(bone);
  return kIndexMetacarpal + 5 * (f - 1) + (bone - FirstBoneOfFinger(f));
}

HandJoints ComputeJoints(const Skeleton& skeleton, const PoseKinematics& kin,
                         const std::array<double, kNumJoints>& radii) {
  HandJoints out;
  for (int j = 0; j < kNumJoints; ++j) {
    out.positions[j] = JointPosition(skeleton, kin, j);
    out.orientations[j] = Eigen::Quaterniond(kin.world_from_bone[kJointSources[j].bone].linear());
    out.orientations[j].normalize();
    out.radii[j] = radii[j];
  }
  return out;
}

HandJoints ComputeJoints(const Skeleton& skeleton, const Dofs& dofs) {
  PoseKinematics kin;
  skeleton.Compute(dofs, &kin);
  return ComputeJoints(skeleton, kin, DefaultJointRadii());
}

void JointJacobian(const Skeleton& skeleton, const PoseKinematics& kin, int joint,
                   Eigen::Matrix<double, 3, kNumDofs>* jacobian) {
  skeleton.PointJacobian(kin, BoneOfJoint(joint), JointPosition(skeleton, kin, joint), jacobian);
}

const std::vector<int>& WebXrFromOpenXr() {
  static const std::vector<int> m = [] {
    std::vector<int> v;
    for (int j = 1; j < kNumJoints; ++j) v.push_back(j);
    return v;
  }();
  return m;
}

const std::vector<std::string>& WebXrJointNames() {
  static const std::vector<std::string> names = {
      "wrist", "thumb-metacarpal", "thumb-phalanx-proximal", "thumb-phalanx-distal", "thumb-tip",
      "index-finger-metacarpal", "index-finger-phalanx-proximal",
      "index-finger-phalanx-intermediate", "index-finger-phalanx-distal", "index-finger-tip",
      "middle-finger-metacarpal", "middle-finger-phalanx-proximal",
      "middle-finger-phalanx-intermediate", "middle-finger-phalanx-distal", "middle-finger-tip",
      "ring-finger-metacarpal", "ring-finger-phalanx-proximal",
      "ring-finger-phalanx-intermediate", "ring-finger-phalanx-distal", "ring-finger-tip",
      "pinky-finger-metacarpal", "pinky-finger-phalanx-proximal",
      "pinky-finger-phalanx-intermediate", "pinky-finger-phalanx-distal", "pinky-finger-tip"};
  return names;
}

const std::vector<int>& MediaPipeFromOpenXr() {
  static const std::vector<int> m = {kWrist,          kThumbMetacarpal,   kThumbProximal,
                                     kThumbDistal,    kThumbTip,          kIndexProximal,
                                     kIndexIntermediate, kIndexDistal,    kIndexTip,
                                     kMiddleProximal, kMiddleIntermediate, kMiddleDistal,
                                     kMiddleTip,      kRingProximal,      kRingIntermediate,
                                     kRingDistal,     kRingTip,           kLittleProximal,
                                     kLittleIntermediate, kLittleDistal,  kLittleTip};
  return m;
}

const std::vector<int>& Mano21FromOpenXr() {
  static const std::vector<int> m = {
      kWrist,
      kIndexProximal,  kIndexIntermediate,  kIndexDistal,
      kMiddleProximal, kMiddleIntermediate, kMiddleDistal,
      kLittleProximal, kLittleIntermediate, kLittleDistal,
      kRingProximal,   kRingIntermediate,   kRingDistal,
      kThumbMetacarpal, kThumbProximal,     kThumbDistal,
      kThumbTip, kIndexTip, kMiddleTip, kRingTip, kLittleTip};
  return m;
}

const std::vector<int>& UnityXrHandsFromOpenXr() {
  static const std::vector<int> m = [] {
    std::vector<int> v = {kWrist, kPalm};
    for (int j = kThumbMetacarpal; j < kNumJoints; ++j) v.push_back(j);
    return v;
  }();
  return m;
}

std::vector<Eigen::Vector3d> ConvertJoints(const std::array<Eigen::Vector3d, kNumJoints>& positions,
                                           const std::vector<int>& target_from_openxr) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(target_from_openxr.size());
  for (int j : target_from_openxr) {
    GH_CHECK(j >= 0 && j < kNumJoints, "joint index out of range");
    out.push_back(positions[j]);
  }
  return out;
}

}  // namespace gausshand

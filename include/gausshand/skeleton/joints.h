// The 26 hand joints of OpenXR XR_EXT_hand_tracking computed from a pose, and fixed index
// conversions to other joint sets (WebXR, MediaPipe, MANO, Unity XR Hands).
//
// Order (docs/skeleton.md): 0 palm, 1 wrist, 2-5 thumb metacarpal/proximal/distal/tip,
// 6-10 index metacarpal/proximal/intermediate/distal/tip, 11-15 middle, 16-20 ring,
// 21-25 little. Orientation (OpenXR): +Z along the bone from the fingertip towards the
// wrist, +Y out of the back of the hand, +X completing a right-handed frame. The palm is
// at the middle of the middle metacarpal with the metacarpal's orientation.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

constexpr int kNumJoints = 26;

enum JointId : int {
  kPalm = 0, kWrist = 1,
  kThumbMetacarpal = 2, kThumbProximal = 3, kThumbDistal = 4, kThumbTip = 5,
  kIndexMetacarpal = 6, kIndexProximal = 7, kIndexIntermediate = 8, kIndexDistal = 9,
  kIndexTip = 10,
  kMiddleMetacarpal = 11, kMiddleProximal = 12, kMiddleIntermediate = 13, kMiddleDistal = 14,
  kMiddleTip = 15,
  kRingMetacarpal = 16, kRingProximal = 17, kRingIntermediate = 18, kRingDistal = 19,
  kRingTip = 20,
  kLittleMetacarpal = 21, kLittleProximal = 22, kLittleIntermediate = 23, kLittleDistal = 24,
  kLittleTip = 25,
};

// Lower-case OpenXR names without prefix: "palm", "wrist", "thumb_metacarpal", ...
const std::array<std::string, kNumJoints>& JointNames();
// Joint indices of the five fingertips, thumb first.
const std::array<int, kNumFingers>& FingertipJoints();

struct HandJoints {
  // In the frame of the pose they were computed from (skeleton.h, DOFs 0-2): the depth
  // camera's for the tracker; skeleton/frames.h moves them to the world frame of the files.
  std::array<Eigen::Vector3d, kNumJoints> positions;       // metres
  std::array<Eigen::Quaterniond, kNumJoints> orientations;  // OpenXR axes
  std::array<double, kNumJoints> radii{};                   // metres
};

// Default joint radii (metres) of an adult hand, used when a model gives none.
std::array<double, kNumJoints> DefaultJointRadii();

// Joints of a pose (radii copied from `radii`).
HandJoints ComputeJoints(const Skeleton& skeleton, const PoseKinematics& kinematics,
                         const std::array<double, kNumJoints>& radii);
HandJoints ComputeJoints(const Skeleton& skeleton, const Dofs& dofs);

// Jacobian (3 x 26) of joint j's position; the bone it rides on follows the layout above.
void JointJacobian(const Skeleton& skeleton, const PoseKinematics& kinematics, int joint,
                   Eigen::Matrix<double, 3, kNumDofs>* jacobian);
// Bone that joint j is attached to (palm: middle metacarpal; tips: distal bones).
int BoneOfJoint(int joint);
// The joint at bone b's origin (the OpenXR joint of the same name): BoneOfJoint(JointOfBone(b))
// == b. Precondition: 0 <= bone < kNumBones.
int JointOfBone(int bone);

// Index conversions. Each returns, for every entry of the target set in its own order, the
// OpenXR joint index it takes its position from.
// WebXR XRHand (25): OpenXR without the palm, WebXR index i = OpenXR index i + 1.
const std::vector<int>& WebXrFromOpenXr();
const std::vector<std::string>& WebXrJointNames();
// MediaPipe Hands (21): wrist, thumb CMC/MCP/IP/tip, then MCP/PIP/DIP/tip per finger.
const std::vector<int>& MediaPipeFromOpenXr();
// MANO-21: MANO's 16 kinematic joints in its own order (wrist, index 1-3, middle 1-3,
// little 1-3, ring 1-3, thumb 1-3; pinky before ring) with the five tips appended in the
// order thumb, index, middle, ring, little.
const std::vector<int>& Mano21FromOpenXr();
// Unity XR Hands XRHandJointID order (26, Wrist first then Palm, then per finger
// metacarpal..tip; the thumb has no intermediate).
const std::vector<int>& UnityXrHandsFromOpenXr();

// Picks the entries of `positions` (26, OpenXR order) in a target order from above.
std::vector<Eigen::Vector3d> ConvertJoints(const std::array<Eigen::Vector3d, kNumJoints>& positions,
                                           const std::vector<int>& target_from_openxr);

}  // namespace gausshand

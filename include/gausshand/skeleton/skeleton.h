// The 26-DOF kinematic hand skeleton: DOF layout and limits, forward kinematics and
// analytic Jacobians of points attached to bones.
//
// Pose vector `dofs` (26 entries; docs/skeleton.md, "26 degrees of freedom"):
//   0-2  wrist translation (metres) in the frame of the pose: the depth camera's for the
//        tracker and everything computed from a depth frame, the sequence's world frame in
//        groundtruth.jsonl and poses.jsonl (skeleton/frames.h converts)
//   3-5  global rotation as a rotation vector (axis * angle, radians). Solvers step it with
//        a left-multiplied increment R <- exp(delta) R; Jacobians are with respect to delta.
//   6-9  thumb: CMC flexion, CMC abduction, MCP flexion, IP flexion
//   10-13 index: MCP flexion, MCP abduction, PIP flexion, DIP flexion
//   14-17 middle, 18-21 ring, 22-25 little: as index.
// Flexion (positive curls the finger towards the palm) is a rotation about the bone's local
// -X axis; abduction is a rotation about the local +Y axis (OpenXR axes: +Z along the bone
// from tip to wrist, +Y out of the back of the hand). A joint's rotation is
// rest * R_y(abduction) * R_x(-flexion). All-zero finger DOFs give the rest pose of the
// skeleton definition (for the default, the WebXR generic hand's rest pose).
//
// Bones (20, fixed order): 0 wrist (root), 1-3 thumb metacarpal/proximal/distal, then for
// index, middle, ring, little: metacarpal, proximal, intermediate, distal (4 each). The
// metacarpals of the four fingers are rigid in the palm; the thumb metacarpal carries the
// two CMC DOFs. Bone b's origin is the OpenXR joint of the same name; fingertips are points
// on the distal bones at `tip_offsets`: the ends of the fingers, the farthest point of the
// skin along the distal phalanx, where a touch lands (OpenXR's "tip of the finger").
//
// Left hands are the mirror image (x -> -x in the wrist frame) of a right-hand definition:
// MirrorDefinition() maps one to the other and the same DOF values give mirrored poses.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gausshand {

constexpr int kNumDofs = 26;
constexpr int kNumBones = 20;
constexpr int kNumFingers = 5;

enum class Handedness { kRight, kLeft };
const char* HandednessName(Handedness h);  // "right" / "left"

using Dofs = Eigen::Matrix<double, kNumDofs, 1>;

// Names of the 26 DOFs ("tx", "ty", "tz", "rx", "ry", "rz", "thumb_cmc_flexion", ...).
const std::array<std::string, kNumDofs>& DofNames();
// Names of the 20 bones ("wrist", "thumb_metacarpal", ..., "little_distal").
const std::array<std::string, kNumBones>& BoneNames();
// Parent of each bone (-1 for the root).
int BoneParent(int bone);
// The bone whose local rotation DOF `dof` (>= 6) drives; -1 for global DOFs 0-5.
int BoneOfDof(int dof);
// Distal bone of finger f (0 thumb .. 4 little).
int DistalBone(int finger);

// Index helpers of the DOF and bone layout above (finger f: 0 thumb .. 4 little). Use these
// rather than writing the arithmetic out.
// DOF k (0..3) of finger f: 6 + 4 f + k (thumb: CMC flexion, CMC abduction, MCP flexion, IP
// flexion; fingers: MCP flexion, MCP abduction, PIP flexion, DIP flexion).
constexpr int FingerDof(int finger, int k = 0) { return 6 + 4 * finger + k; }
// Finger of bone b: -1 for the wrist (0), 0 for the thumb's bones 1-3, f for the finger's
// bones 4 f .. 4 f + 3 (f = 1 index .. 4 little).
constexpr int FingerOfBone(int bone) { return bone == 0 ? -1 : bone <= 3 ? 0 : 1 + (bone - 4) / 4; }
// First bone of finger f: the thumb metacarpal (1), else the finger's metacarpal, 4 f.
constexpr int FirstBoneOfFinger(int finger) { return finger == 0 ? 1 : 4 * finger; }
// True for the metacarpals of index .. little (bones 4, 8, 12, 16), rigid in the palm.
constexpr bool IsFingerMetacarpal(int bone) {
  return bone >= 4 && bone < kNumBones && (bone - 4) % 4 == 0;
}
// True for a phalanx: thumb proximal and distal, and every finger bone but the metacarpal.
// Precondition: 0 <= bone < kNumBones.
bool IsPhalanxBone(int bone);

struct DofLimits {
  Dofs lower;  // radians (global DOFs: -inf)
  Dofs upper;  // radians (global DOFs: +inf)
};

// Anatomical limits (degrees converted to radians), see docs/skeleton.md for sources.
DofLimits DefaultDofLimits();

struct BoneDefinition {
  // Transform of the bone frame in its parent's frame at rest (all DOFs zero).
  Eigen::Vector3d parent_from_bone_translation = Eigen::Vector3d::Zero();  // metres
  Eigen::Quaterniond parent_from_bone_rotation = Eigen::Quaterniond::Identity();
};

// Everything that defines a skeleton's geometry. Stored in hand model files.
struct SkeletonDefinition {
  Handedness handedness = Handedness::kRight;
  std::array<BoneDefinition, kNumBones> bones;
  // Fingertip (the end of the finger's skin) in the distal bone's frame, about
  // (0, 0, -length of the distal phalanx including its skin), metres.
  std::array<Eigen::Vector3d, kNumFingers> tip_offsets;
  DofLimits limits = DefaultDofLimits();

  // Checks finiteness, unit quaternions, positive lengths and lower <= upper.
  bool IsValid(std::string* error) const;
};

// The right hand of the WebXR generic hand mesh (MIT, (c) 2019 Amazon), its rest pose.
SkeletonDefinition DefaultRightHandDefinition();
// Mirror image (x -> -x in the wrist frame), flipping handedness.
SkeletonDefinition MirrorDefinition(const SkeletonDefinition& definition);
// Scales all translations and tip offsets by `scale`.
SkeletonDefinition ScaleDefinition(const SkeletonDefinition& definition, double scale);
// Length of the hand (metres): from the wrist to the middle fingertip along the middle
// finger's bones (about 0.19 m for the default hand).
double HandLength(const SkeletonDefinition& definition);

// Forward kinematics of one pose: world_from_bone for every bone and, for each rotational
// DOF, its world axis and pivot, from which point Jacobians follow in O(chain length).
struct PoseKinematics {
  std::array<Eigen::Isometry3d, kNumBones> world_from_bone;
  // For DOF k >= 3: the unit world axis about which a positive change of DOF k (or, for
  // k = 3..5, the increment delta_k) rotates the bone chain, and the pivot point on it.
  std::array<Eigen::Vector3d, kNumDofs> axis_world;
  std::array<Eigen::Vector3d, kNumDofs> pivot_world;
};

class Skeleton {
 public:
  explicit Skeleton(const SkeletonDefinition& definition);

  const SkeletonDefinition& definition() const { return definition_; }
  Handedness handedness() const { return definition_.handedness; }

  // Forward kinematics. `dofs` need not be within limits.
  void Compute(const Dofs& dofs, PoseKinematics* kinematics) const;

  // Jacobian (3 x 26) of a world point rigidly attached to `bone`, currently at `x_world`,
  // with respect to the DOFs (columns 3-5: the left-multiplied global rotation increment).
  // Columns of DOFs that do not move the bone are zero.
  void PointJacobian(const PoseKinematics& kinematics, int bone, const Eigen::Vector3d& x_world,
                     Eigen::Matrix<double, 3, kNumDofs>* jacobian) const;

  // Fingertip of finger f in the world.
  Eigen::Vector3d Fingertip(const PoseKinematics& kinematics, int finger) const;

  // Clamps the finger DOFs into the limits; returns the clamped pose.
  Dofs Clamp(const Dofs& dofs) const;
  // Sum of squared limit violations (radians^2) and its gradient (26).
  double LimitViolation(const Dofs& dofs, Dofs* gradient) const;

 private:
  SkeletonDefinition definition_;
  double abduction_sign_;  // +1 right, -1 left (mirror of a rotation about Y)
  std::array<Eigen::Isometry3d, kNumBones> parent_from_bone_rest_;
};

// Applies a solver step: translation and finger DOFs add, the rotation (3-5) composes as
// exp(step[3..5]) * R.
Dofs ApplyStep(const Dofs& dofs, const Dofs& step);

// True when every entry is finite.
bool AllFinite(const Dofs& dofs);

}  // namespace gausshand

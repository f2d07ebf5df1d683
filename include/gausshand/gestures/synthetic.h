// Synthetic hand poses and performances for the gesture layer: anatomically typical finger
// DOFs of the static gestures, a hand placement that faces the camera, and generated
// performances of the five robot commands (dynamic gestures) with random speeds,
// durations, hand scales, jitter and placement. They train and test the HMMs and test the
// rules without a tracker. Built on the skeleton only (Skeleton, ComputeJoints).
//
// Directions (camera frame, docs/design.md "Conventions": +x right, +y down, +z forward
// into the scene): "forward" is towards the camera (-z, the hand pushes towards the screen
// the camera sits on), "right" is +x (image right), "left" is -x.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

using FingerDofs = Eigen::Matrix<double, 20, 1>;  // DOFs 6..25, radians

// Poses with a table entry: "open", "fist", "point", "v_sign", "three", "four", "pinch",
// "thumbs_up", "ok".
const std::vector<std::string>& SyntheticPoseNames();
// Finger DOFs of a named pose (degrees in the source table, returned in radians); GH_CHECKs
// that the name is known.
FingerDofs SyntheticPoseFingerDofs(const std::string& name);
// Global rotation (rotation vector) that puts the palm towards the camera with the fingers
// up (-y) for a right hand of the default definition.
Eigen::Vector3d PalmTowardsCameraRotation();
// Full pose vector from a wrist position (metres), a global rotation vector and finger DOFs.
Dofs MakeHandDofs(const Eigen::Vector3d& wrist_m, const Eigen::Vector3d& rotation,
                  const FingerDofs& fingers);

// The five robot commands of the source system, in this order: "closed_open_forward",
// "closed_open_right", "closed_open_left", "open_closed_right", "open_closed_left".
const std::vector<std::string>& RobotCommandNames();

struct PerformanceOptions {
  uint32_t seed = 1;
  double fps = 30.0;
  double speed = 1.0;              // tempo multiplier (2 = twice as fast)
  double hand_scale = 1.0;         // ScaleDefinition factor
  // Noise model: a model-based tracker's output is a skeleton pose, so most of its error is
  // in DOF space; a little i.i.d. joint noise is added on top.
  double joint_jitter_m = 0.001;   // i.i.d. Gaussian noise on each joint position
  double dof_jitter_rad = 0.05;    // i.i.d. Gaussian noise on each finger DOF per frame
  double move_distance_m = 0.15;   // path length of the motion (randomized +/-30 %)
  Handedness handedness = Handedness::kRight;

  bool IsValid(std::string* error) const;
};

struct SyntheticPerformance {
  std::string label;
  std::vector<HandJoints> joints;  // one per frame
  std::vector<double> time_s;
  int motion_start_frame = 0;  // first frame of the shape change / motion
  int motion_end_frame = 0;    // last frame of it
};

// One performance: rest in the start shape (random 0.5-1 s), change shape while the wrist
// moves along the command's direction (random 0.5-0.9 s / speed, the shape change starting
// with random delay), rest in the end shape (random 0.5-1 s); random placement within the
// camera's view, random small hand rotation, random finger variation around the table.
SyntheticPerformance MakeRobotCommandPerformance(const std::string& command,
                                                 const PerformanceOptions& options);

// A static-gesture sequence: each named pose held for `hold_frames` frames, with
// `transition_frames` of interpolation between holds, jitter as in options. `labels`
// receives, per frame, the held pose's name or "" during transitions.
void MakeStaticGestureSequence(const std::vector<std::string>& poses, int hold_frames,
                               int transition_frames, const PerformanceOptions& options,
                               std::vector<HandJoints>* joints, std::vector<std::string>* labels);

}  // namespace gausshand

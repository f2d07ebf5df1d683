// Frames of reference of poses and joints, and the one place where a camera's
// `world_from_camera` is applied to them (docs/design.md, "Conventions").
//
// The rule: the tracker, the energy, the projection of the depth view and every pose,
// joint and fingertip the library computes from a depth frame (TrackResult, the detection
// fits, model fitting) are in the DEPTH CAMERA's frame. Files are in the sequence's WORLD
// frame: groundtruth.jsonl and poses.jsonl (joints, joint rotations and DOFs). The depth
// camera's `world_from_camera` (image/camera.h, from sequence.json) relates the two:
//   x_in_world = world_from_camera * x_in_camera.
// Every conversion between them goes through the functions below; nothing else applies
// `world_from_camera` to a pose or a joint. For the identity (every sequence gausshand synth
// writes without --camera-pose) they return their input unchanged, bit for bit.
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

using JointPositions = std::array<Eigen::Vector3d, kNumJoints>;

// The 26 joint positions moved by `world_from_camera` (to the world) or by its inverse (to
// the camera). Metres.
JointPositions JointPositionsToWorld(const Eigen::Isometry3d& world_from_camera,
                                     const JointPositions& positions_in_camera);
JointPositions JointPositionsToCamera(const Eigen::Isometry3d& world_from_camera,
                                      const JointPositions& positions_in_world);

// Positions and orientations moved the same way; radii are copied.
HandJoints HandJointsToWorld(const Eigen::Isometry3d& world_from_camera, const HandJoints& in_camera);
HandJoints HandJointsToCamera(const Eigen::Isometry3d& world_from_camera, const HandJoints& in_world);

// The pose moved by its root: with the wrist at t and rotation R = exp(r) (DOFs 0-2, 3-5),
// the world pose has t_w = world_from_camera * t and r_w = log(R_wc R); the finger DOFs
// are frame-free. So ComputeJoints(skeleton, DofsToWorld(T, d)) equals
// HandJointsToWorld(T, ComputeJoints(skeleton, d)) for every skeleton. DofsToCamera is the
// inverse.
Dofs DofsToWorld(const Eigen::Isometry3d& world_from_camera, const Dofs& dofs_in_camera);
Dofs DofsToCamera(const Eigen::Isometry3d& world_from_camera, const Dofs& dofs_in_world);

}  // namespace gausshand

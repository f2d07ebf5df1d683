// The glTF hand animation convention of gausshand, and its reader.
//
// A hand animation file (written by ExportGltf, gausshand/io/gltf_export.h) has one node
// per OpenXR XR_EXT_hand_tracking joint, named by its XrHandJointEXT enumerant
// (GltfJointNodeNames), arranged as a tree under the wrist (GltfJointParent) and hung under
// one root node whose rotation turns camera (OpenCV) axes into glTF axes (GltfFromCamera).
// ReadGltfHandAnimation reads such a file back, through tinygltf like every glTF in the
// project, with errors that name the file and the field. See docs/gltf_export.md.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/core/status.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

// glTF node names of the 26 joints, OpenXR order: the XrHandJointEXT enumerant names
// ("XR_HAND_JOINT_PALM_EXT", "XR_HAND_JOINT_WRIST_EXT", ..., "XR_HAND_JOINT_LITTLE_TIP_EXT").
const std::array<std::string, kNumJoints>& GltfJointNodeNames();
// Parent joint of joint j in the exported tree: -1 for the wrist; palm and metacarpals hang
// from the wrist; every other joint from the previous joint of its finger.
int GltfJointParent(int joint);
// The fixed rotation from camera (OpenCV) axes to glTF axes: 180 degrees about x.
Eigen::Isometry3d GltfFromCamera();

// What ReadGltfHandAnimation recovers from a file written by ExportGltf (or any glTF whose
// joint nodes carry the names above and whose scene root holds the axis change).
struct GltfHandAnimation {
  // Files with several hands (BuildGltfHands): this hand's id, from its joint node names
  // "hand<ID>_XR_HAND_JOINT_..."; -1 in a one-hand file (plain names).
  int hand_id = -1;
  std::string handedness;  // the hand node's or asset's extras "handedness"; empty if none
  std::vector<double> times_s;  // animation key times
  // Per key: whether the hand is shown (its joints' scale is not 0; hidden keys are frames
  // where the hand was not tracked).
  std::vector<bool> visible;
  // Per key, per OpenXR joint: the joint's pose in the camera frame (scene transform with
  // the axis change undone: camera_from_joint = GltfFromCamera()^-1 * scene_from_joint).
  std::vector<std::array<Eigen::Isometry3d, kNumJoints>> camera_from_joint;
  std::array<double, kNumJoints> joint_radii{};  // from node extras, 0 when absent
  // Skinned surface (empty for skeleton-only files): bind-space vertices, skin joints as
  // OpenXR joint indices, inverse bind matrices per OpenXR joint.
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector3f> colors;  // per vertex, linear RGB (material colour if none)
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<int, 4>> skin_joints;
  std::vector<std::array<float, 4>> skin_weights;
  std::array<Eigen::Matrix4d, kNumJoints> inverse_bind;

  bool has_surface() const { return !triangles.empty(); }
  // Joint positions (camera frame, metres) at key k.
  std::array<Eigen::Vector3d, kNumJoints> JointPositions(int key) const;
  // Linear-blend-skinned vertices and normals at key k, camera frame.
  void SkinnedSurface(int key, std::vector<Eigen::Vector3f>* positions,
                      std::vector<Eigen::Vector3f>* normals) const;
};

// Reads a .glb or .gltf (buffers in the GLB BIN chunk, in data URIs or in files next to
// it), finds the 26 joint nodes by name,
// evaluates the animation at each of its key times (LINEAR/STEP samplers on translation,
// rotation and scale) and composes node transforms from the scene root. Errors name the
// file and the field ("hand.glb: accessors[4].count: 999 exceeds its buffer view (...)";
// docs/reliability.md, "glTF errors").
// A file with several hands gives its first hand (the lowest id).
Status ReadGltfHandAnimation(const std::string& path, GltfHandAnimation* animation);
// Every hand of a file, one-hand files included (one entry, hand_id -1), lowest id first:
// each hand's joints are found by their names' "hand<ID>_" prefix, its surface is the node
// whose skin holds its joints; each hand is evaluated at its wrist channel's key times (in
// an exported file the same for every hand).
Status ReadGltfHandAnimations(const std::string& path, std::vector<GltfHandAnimation>* hands);

}  // namespace gausshand

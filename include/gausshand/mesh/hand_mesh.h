// A skinned hand mesh read from glTF 2.0 (.glb/.gltf), e.g. the WebXR generic hand. Used
// by `gausshand synth` as the rendered surface, as the reference shape of the default hand
// models and by glTF export. Vertices are expressed in the mesh's wrist-joint frame
// (OpenXR axes), so that the default skeleton (whose rest pose is this mesh's) drives it
// directly by linear blend skinning.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/core/status.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct HandMesh {
  Handedness handedness = Handedness::kRight;
  std::vector<Eigen::Vector3f> positions;  // rest pose, metres, wrist frame
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::array<int, 3>> triangles;
  // Skinning: up to four (bone, weight) pairs per vertex; bones are gausshand skeleton bones
  // (0..19; a mesh's tip joints are folded into their distal bones). Weights sum to 1.
  std::vector<std::array<int, 4>> bones;
  std::vector<std::array<float, 4>> weights;
  // Rest world_from_bone of the mesh's own joints in the wrist frame, gausshand bone order,
  // and the five fingertips: the ends of the fingers on the skin (SkinFingerEnds), not the
  // skin's tip joints, which sit inside the finger. These define the mesh's skeleton.
  std::array<Eigen::Isometry3d, kNumBones> rest_world_from_bone;
  std::array<Eigen::Vector3d, kNumFingers> rest_fingertips;
};

// Loads a skinned hand mesh from glTF. Two rigs are understood: the 25 WebXR joints
// ("wrist", "thumb-metacarpal", ..., "pinky-finger-tip"), whose frames are OpenXR's, and the
// Leap Motion rig ("Wrist", "Finger_00" .. "Finger_43": per finger the MCP, PIP, DIP and end
// joints, for the thumb CMC, MCP, IP and end), whose frames, wrist and finger metacarpal
// joints are rebuilt from the default skeleton (docs/synth.md, "Other hand meshes").
// Errors name the file and the problem. Vertices are the skinned positions at the file's own
// pose, moved into the wrist joint's frame, in metres (one uniform armature scale, e.g.
// centimetres to metres, is applied); skin joints map onto the 20 bones (end joints fold
// into their distal bones) and weights are renormalised. Handedness comes from the joint
// geometry, not from the file name.
Status LoadHandMesh(const std::string& path, HandMesh* mesh);

// The end of each finger on the skin (wrist frame, metres): of the vertices skinned mostly
// to the finger's distal bone, the one farthest along the phalanx, measured from the distal
// joint towards mesh.rest_fingertips[f]. A finger without such vertices keeps its
// rest_fingertips entry. LoadHandMesh sets rest_fingertips to these points.
std::array<Eigen::Vector3d, kNumFingers> SkinFingerEnds(const HandMesh& mesh);

// The skeleton whose rest pose is the mesh's: bone frames from rest_world_from_bone, tips
// at rest_fingertips, default DOF limits. For the WebXR hand it equals
// DefaultRightHandDefinition() (to float precision).
SkeletonDefinition MeshSkeletonDefinition(const HandMesh& mesh);

// The mesh scaled by `factor` about its wrist: positions, joint translations, fingertips.
HandMesh ScaleHandMesh(const HandMesh& mesh, double factor);

// Mirror image of a mesh (right <-> left), as MirrorDefinition mirrors a skeleton: vertices,
// normals, rest joint translations and fingertips x -> -x, rest rotations R -> S R S with
// S = diag(-1, 1, 1), triangle winding reversed, handedness swapped. The mirrored right
// WebXR hand is the left hand gausshand synth renders (and MirrorModel's rest pose).
HandMesh MirrorHandMesh(const HandMesh& mesh);

// Linear blend skinning: vertex positions (and normals, when `normals` is not null) of the
// mesh in the pose `kinematics` of a skeleton whose rest pose is the mesh's:
// x = sum_k w_k world_from_bone[b_k] * rest_world_from_bone[b_k]^-1 * x_rest (metres).
// With the default skeleton and all-zero DOFs this returns the rest vertices (to ~1e-6 m).
void SkinMesh(const HandMesh& mesh, const PoseKinematics& kinematics,
              std::vector<Eigen::Vector3f>* positions, std::vector<Eigen::Vector3f>* normals);

// The mesh's own 26 OpenXR joints at rest (wrist frame, metres): joint origins of its skin,
// fingertips, and the palm at the midpoint of the middle metacarpal and proximal joints.
std::array<Eigen::Vector3d, kNumJoints> MeshRestJoints(const HandMesh& mesh);

// How well a hand model matches a mesh (docs/models.md).
struct ModelMeshFit {
  // Rest pose: distance between the model's 26 joints and the mesh's (metres).
  double mean_joint_distance_m = 0.0;
  double max_joint_distance_m = 0.0;
  // In the compared pose, over all mesh vertices (skinned by the model's skeleton):
  // fraction with Mahalanobis distance <= 1.5 to at least one model Gaussian,
  double fraction_within_1_5_sigma = 0.0;
  // mean distance (metres) outside the nearest 1-sigma ellipsoid (0 inside one), and
  double mean_distance_outside_m = 0.0;
  // mean unsigned distance (metres) to the nearest 1-sigma ellipsoid surface. Distances to
  // an ellipsoid are measured along the ray from its centre: |x - mu| * |1 - 1/m| with m
  // the Mahalanobis distance (exact for isotropic Gaussians).
  double mean_surface_distance_m = 0.0;
};

// Compares `model` with `mesh`: joints at rest, coverage of the vertices skinned by
// `dofs` (26; use Dofs::Zero() for the rest pose). Preconditions: model.IsValid(), the
// mesh and model have the same handedness.
ModelMeshFit CompareModelToMesh(const HandModel& model, const HandMesh& mesh, const Dofs& dofs);

// The shipped WebXR generic hand ("models/webxr-generic-hand/{right,left}.glb").
std::string DefaultHandMeshPath(const std::string& models_dir, Handedness handedness);

}  // namespace gausshand

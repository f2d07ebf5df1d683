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
  // and the five fingertip positions; these define the mesh's skeleton.
  std::array<Eigen::Isometry3d, kNumBones> rest_world_from_bone;
  std::array<Eigen::Vector3d, kNumFingers> rest_fingertips;
};

// Loads a skinned hand mesh whose skin names the 25 WebXR joints ("wrist",
// "thumb-metacarpal", ..., "pinky-finger-tip"). Errors name the file and the problem.
Status LoadHandMesh(const std::string& path, HandMesh* mesh);

// The shipped WebXR generic hand ("models/webxr-generic-hand/{right,left}.glb").
std::string DefaultHandMeshPath(const std::string& models_dir, Handedness handedness);

}  // namespace gausshand

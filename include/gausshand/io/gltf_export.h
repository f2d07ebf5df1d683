// glTF 2.0 export of tracked hand poses (read back with ReadGltfHandAnimation,
// gausshand/mesh/gltf_animation.h, which this header includes).
//
// ExportGltf writes one animated hand: a node per OpenXR XR_EXT_hand_tracking joint (26,
// named by their XrHandJointEXT enumerants, "XR_HAND_JOINT_PALM_EXT" ...), arranged as a
// tree under the wrist (GltfJointParent), a skin on those nodes with inverse bind matrices
// of the model's rest pose, a skinned surface (the WebXR hand mesh re-bound to the model's
// proportions, or the model's Gaussians as ellipsoids, or none for a skeleton-only file)
// and one animation with a LINEAR translation and a rotation sampler per joint node and one
// key per frame at the frame's time (seconds). Frames where the hand is not tracked hold
// the last tracked pose (before the first tracked frame: the first tracked pose).
//
// Axes. Joint data are in the frame of poses.jsonl, the sequence's world frame (the depth
// camera's, OpenCV: +x right, +y down, +z forward, when its world_from_camera is the
// identity; "camera" below means that frame). glTF is right-handed with +y up and +z towards the viewer, so the joint tree
// hangs under one root node, "gausshand_camera", whose rotation is 180 degrees about x
// (quaternion [1, 0, 0, 0]): scene = (x, -y, -z) of camera. Inside that node every
// transform is in camera coordinates, so the wrist node's local transform is the wrist's
// camera-frame pose. See docs/gltf_export.md.
//
// Several hands (BuildGltfHands): each hand its own subtree under "gausshand_camera": a
// node "gausshand_hand<ID>" whose children are that hand's 26 joint nodes, named
// "hand<ID>_XR_HAND_JOINT_..._EXT", its own skin ("hand<ID>_skin", skeleton = the hand
// node), its own mesh of its handedness and its own channels in the one animation. A key
// where a hand is not tracked holds its last tracked pose (before its first tracked key, its
// first tracked pose) and hides it: the hand node has a STEP scale channel, 1 on tracked
// keys and 0 on the others, which collapses the hand's joints and so its skinned mesh to a
// point. One hand gives exactly BuildGltf's file (no hand node, no scale channel).
//
// Containers: ".glb" (binary, one BIN chunk) or ".gltf" (JSON with the buffer embedded as
// a base64 data URI), chosen by the file extension. Output passes the Khronos
// glTF-Validator with no errors and no warnings (tests/tools/).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/core/status.h"
#include "gausshand/image/image.h"
#include "gausshand/mesh/gltf_animation.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/io/poses.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

// One frame to export: the 26 joints (positions and OpenXR orientations, camera frame) at
// a time. Untracked frames need no joints.
struct GltfPoseFrame {
  double time_s = 0.0;
  bool tracked = false;
  HandJoints joints;
};

enum class GltfSurface {
  kMesh,          // a skinned triangle mesh (HandMesh), re-bound to the model's rest pose
  kGaussians,     // each model Gaussian as an ellipsoid, rigidly skinned to its bone
  kSkeletonOnly,  // joint nodes and animation only
};

struct GltfExportOptions {
  GltfSurface surface = GltfSurface::kMesh;
  // kGaussians: ellipsoid semi-axes in standard deviations of the Gaussian.
  double gaussian_radius_sigmas = 1.0;
  // kGaussians: ellipsoid tessellation (longitude segments; latitude gets half, >= 6).
  int ellipsoid_segments = 16;
  std::string animation_name = "tracked_poses";
  // Base colour of the mesh material (linear RGB in [0, 1]).
  Eigen::Vector3d mesh_color = Eigen::Vector3d(0.80, 0.60, 0.50);

  bool IsValid(std::string* error) const;
};

struct GltfExportSummary {
  int frames = 0;          // animation keys written
  int tracked_frames = 0;  // frames with a tracked hand
  int held_frames = 0;     // untracked frames that hold a tracked pose
  int vertices = 0;        // surface vertices (0 for skeleton-only)
  int triangles = 0;
  double duration_s = 0.0;  // last key time - first key time
  int hands = 1;            // hands in the file
  size_t bytes = 0;         // file size
};

// Joint frames of the tracked hand `hand_id` in poses.jsonl records (docs/sequences.md): a frame
// is tracked when it holds that hand with "tracked": true. Joint positions and rotations
// are taken as written; a record without "joint_rotations" (all 26 identity) but with
// "dofs" gets its joints from the DOFs by forward kinematics of `model`'s skeleton (when
// `model` is not null). Errors when no frame is tracked.
Status GltfFramesFromPoses(const std::vector<PoseRecord>& records, int hand_id,
                           const HandModel* model, std::vector<GltfPoseFrame>* frames);

// Builds the glTF file bytes (binary GLB when `binary`, else JSON with an embedded buffer).
// `model` gives the rest (bind) pose, joint radii and, for kGaussians, the ellipsoids;
// `mesh` is required for kMesh (same handedness as the model) and ignored otherwise.
// Preconditions checked with an error: options valid, frames non-empty with strictly
// increasing, finite, non-negative times, at least one tracked frame, finite joints.
Status BuildGltf(const HandModel& model, const HandMesh* mesh,
                 const std::vector<GltfPoseFrame>& frames, const GltfExportOptions& options,
                 bool binary, std::string* bytes, GltfExportSummary* summary);

// BuildGltf + atomic write to `path` (".glb" or ".gltf"). Errors name the file.
Status ExportGltf(const std::string& path, const HandModel& model, const HandMesh* mesh,
                  const std::vector<GltfPoseFrame>& frames, const GltfExportOptions& options,
                  GltfExportSummary* summary);

// One hand of a file with several hands (BuildGltfHands).
struct GltfHandTrack {
  int id = 0;                         // the hand's id in poses.jsonl (names its nodes)
  const HandModel* model = nullptr;   // rest pose, radii, Gaussians; gives the handedness
  const HandMesh* mesh = nullptr;     // kMesh: same handedness as the model
  std::vector<GltfPoseFrame> frames;  // one per key; every hand has the same key times
};

// The ids of the hands that poses.jsonl records track (a hand "tracked": true at least
// once), ascending, and each one's handedness: its label on most of its tracked frames
// (ties: the first frame's). Empty when no hand is tracked.
void TrackedHandIds(const std::vector<PoseRecord>& records, std::vector<int>* ids,
                    std::vector<Handedness>* handedness);

// Builds one file with every hand of `hands` (ids distinct, at least one hand). One hand:
// BuildGltf's bytes exactly. Several: the layout of the header comment; `summary` counts
// keys once and tracked, held (hidden) frames, vertices and triangles over all hands.
// Preconditions checked with an error as BuildGltf's, per hand, and equal key times.
Status BuildGltfHands(const std::vector<GltfHandTrack>& hands, const GltfExportOptions& options,
                      bool binary, std::string* bytes, GltfExportSummary* summary);

// BuildGltfHands + atomic write to `path` (".glb" or ".gltf"). Errors name the file.
Status ExportGltfHands(const std::string& path, const std::vector<GltfHandTrack>& hands,
                       const GltfExportOptions& options, GltfExportSummary* summary);

// Renders key `key` of an animation as seen from the depth camera's position but zoomed to
// frame the hand (a pinhole with the image size of `*image`, which must be non-empty):
// z-buffered Lambert-shaded triangles, plus the joint tree drawn as lines and dots (always
// for skeleton-only files, when `draw_skeleton` otherwise). For pictures and checks.
void RenderGltfHandFrame(const GltfHandAnimation& animation, int key, bool draw_skeleton,
                         ColorImage* image);
// The same for every hand of a file (ReadGltfHandAnimations) in one view framing all of
// them, z-buffered together; hands hidden at that key (GltfHandAnimation::visible) are not
// drawn. All animations must have the key.
void RenderGltfHandsFrame(const std::vector<GltfHandAnimation>& hands, int key, bool draw_skeleton,
                          ColorImage* image);

}  // namespace gausshand

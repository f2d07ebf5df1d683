// The scene `gausshand synth` renders: a skinned hand mesh (e.g. the WebXR generic hand)
// driven by the 26-DOF skeleton through linear blend skinning, an optional forearm, and
// optional clutter (a wall or body plane behind the hand, a table below it, objects beside
// it, objects nearer than the hand, a head and torso). The surface is the mesh, not the
// tracker's Gaussians.
//
// Skinning (linear blend skinning): for a vertex with bones b_k and weights w_k,
//   v_posed = sum_k w_k * world_from_bone[b_k](dofs) * o_k,  o_k = s_k * rest_bone_from_mesh_k v_rest
// where o_k is the vertex in bone b_k's rest frame, scaled by that bone's retargeting
// factor s_k (hand scale, times the finger factor for phalanges), and world_from_bone comes
// from forward kinematics of the retargeted skeleton (RetargetDefinition). With unit scales
// and dofs = 0 (global pose included) the rest mesh is reproduced exactly.
//
// Part labels: each triangle takes the bone with the largest summed weight over its three
// vertices, mapped to core/parts.h: wrist and finger metacarpals -> palm, thumb metacarpal
// and proximal -> thumb base, other proximals -> base, intermediate/distal -> tip; forearm
// -> forearm (1); clutter -> background (0).
//
// Forearm: a tapered elliptic tube rigid to the wrist bone, from the wrist to
// `forearm_length_m` along +Z of the wrist frame (away from the fingers), closed at its far
// end. Clutter is static in the world (camera) frame and placed relative to `anchor_m`,
// the mean hand position of the sequence.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/mesh/rasterizer.h"

namespace gausshand {

struct ClutterOptions {
  bool wall = false;    // a plane behind the hand, facing the camera (body or wall)
  bool table = false;   // a horizontal plane below the hand
  bool object = false;  // a box and a sphere beside the hand
  // A 10 cm box whose front face is 0.30-0.34 m from the camera (nearer than the hand; not
  // nearer, so that kinect1 noise, blind below 0.3 m, still sees it), in the bottom-right
  // corner of the image and partly outside it.
  bool near_box = false;
  // A cup: an upright closed cylinder (radius 3.5-4.5 cm, 10-12 cm tall) whose axis is
  // 6-10 cm nearer than the hand, below it in the middle-lower part of the image.
  bool cup = false;
  // A head (sphere, radius 9-10 cm) and torso (a 36 x 50 x 20 cm box) 25-35 cm behind the
  // hand and beside it.
  bool head = false;
  bool any() const { return wall || table || object || near_box || cup || head; }
};
// Parses "none", "all" (wall, table, object), or a comma list of wall, table, object,
// near-box, cup, head.
Status ParseClutter(const std::string& text, ClutterOptions* clutter);

struct HandSceneOptions {
  Handedness handedness = Handedness::kRight;
  double hand_scale = 1.0;  // uniform scale of the whole hand (1 = the mesh's ~19 cm hand)
  // Length factors of each finger's phalanges (thumb, index, middle, ring, little): scale
  // the translations between the finger's phalanx joints and its tip offset, and the mesh
  // around those bones.
  std::array<double, kNumFingers> finger_scales = {1.0, 1.0, 1.0, 1.0, 1.0};
  bool forearm = true;
  double forearm_length_m = 0.22;
  ClutterOptions clutter;
  // false: the hand and the forearm are not drawn (clutter only, "no hand" frames); the
  // skeleton still gives ground-truth joints, which a no-hand sequence does not write.
  bool draw_hand = true;
  Eigen::Vector3d anchor_m = Eigen::Vector3d(0.0, 0.0, 0.45);  // clutter is placed around it
  uint64_t seed = 0;  // clutter colours and background texture

  bool IsValid(std::string* error) const;
};

// Skeleton definition retargeted to a hand scale and per-finger phalanx length factors
// (applied to `base`, e.g. DefaultRightHandDefinition()).
SkeletonDefinition RetargetDefinition(const SkeletonDefinition& base, double hand_scale,
                                      const std::array<double, kNumFingers>& finger_scales);

// Part id (core/parts.h) of skeleton bone b.
int PartOfBone(int bone);

// Geometry of one posed frame, in the frame of the DOFs it was posed with (clutter: the
// same frame; synth poses in the depth camera's frame and moves the scene into the world).
struct PosedScene {
  std::vector<Eigen::Vector3f> vertices;  // hand mesh, then forearm, then clutter
  std::vector<Eigen::Vector3f> normals;   // unit, same order
  HandJoints joints;                      // ground truth of the retargeted skeleton
};

// What a render produces for one camera.
struct RenderBuffers {
  RasterTarget raster;  // depth (metres, camera z), labels, shading, triangle ids
};

class HandScene {
 public:
  // Builds the scene from a RIGHT-hand mesh in its wrist frame (LoadHandMesh). For a left
  // hand the mesh is mirrored (x -> -x) and the skeleton is MirrorDefinition of the
  // retargeted right one, so the same DOFs give the mirrored pose.
  static Status Create(const HandMesh& right_hand_mesh, const HandSceneOptions& options,
                       HandScene* scene);

  const Skeleton& skeleton() const { return skeleton_; }
  const HandSceneOptions& options() const { return options_; }
  int num_hand_vertices() const { return num_hand_vertices_; }
  int num_hand_triangles() const { return num_hand_triangles_; }
  const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }
  const std::vector<uint8_t>& triangle_labels() const { return triangle_labels_; }

  // Poses hand and forearm by LBS / the wrist bone and appends the static clutter; also
  // computes the ground-truth joints. `with_normals` = false skips normals (depth only).
  void Pose(const Dofs& dofs, bool with_normals, PosedScene* posed) const;

  // Depth and part labels (and, when `shade_light_world` is non-null, a Lambert shading
  // attribute for that unit light direction, pointing towards the light) seen by `camera`
  // (world_from_camera = its pose). `buffers` is resized to the camera.
  void Render(const Camera& camera, const PosedScene& posed, const Eigen::Vector3f* shade_light_world,
              RenderBuffers* buffers) const;

  // Colour view: skin with Lambert shading from a light above the camera, textured clutter,
  // a textured background where nothing is drawn. Deterministic per options().seed.
  void RenderColor(const Camera& camera, const PosedScene& posed, ColorImage* image) const;

 private:
  struct Influence {
    int bone;
    float weight;
    Eigen::Vector3f offset;  // vertex in the bone's rest frame, retargeted (metres)
    Eigen::Vector3f normal;  // normal in the bone's rest frame
  };

  HandSceneOptions options_;
  Skeleton skeleton_{DefaultRightHandDefinition()};
  int num_hand_vertices_ = 0;
  int num_hand_triangles_ = 0;
  std::vector<int> influence_begin_;  // per hand vertex, into influences_ (size n + 1)
  std::vector<Influence> influences_;
  std::vector<Eigen::Vector3f> forearm_vertices_;  // wrist frame
  std::vector<Eigen::Vector3f> forearm_normals_;
  std::vector<Eigen::Vector3f> clutter_vertices_;  // world frame
  std::vector<Eigen::Vector3f> clutter_normals_;
  std::vector<std::array<int, 3>> triangles_;  // all geometry
  std::vector<uint8_t> triangle_labels_;
  std::vector<uint8_t> triangle_materials_;  // 0 skin, 1 wall, 2 table, 3 box, 4 sphere, 5 cup, 6 head

  // Create's steps, in order (options_ and skeleton_ set).
  Status AddSkin(const HandMesh& mesh, bool mirror);
  Status AddHandTriangles(const HandMesh& mesh, bool mirror);
  void AddForearm(bool mirror, int forearm_base);
  void AddClutter(int clutter_base);
  void DropHandTriangles();
};

}  // namespace gausshand

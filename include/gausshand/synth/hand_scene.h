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
  // Colour views (docs/synth.md, "Colour views"). Skin tone from light (0, Fitzpatrick I)
  // to dark (1, VI) along SkinToneColor; negative: a light tone drawn from the seed (the
  // colour views of earlier versions).
  double skin_tone = -1.0;
  // true: where nothing is drawn the colour views show a cluttered backdrop on a sphere of
  // 1.2 m about the anchor, patches of wood, orange and face colour (12 % of them, the
  // chromaticities of skin), beige, blue, green, grey, white, dark, red and yellow, flat,
  // grained or textured, and a face-coloured ellipse; false: a smooth colourful texture.
  // Colour only: depth sees nothing there.
  bool color_backdrop = false;

  bool IsValid(std::string* error) const;
};

// Skin albedo (8-bit RGB under white light) of tone t in [0, 1]: piecewise linear through
// six Fitzpatrick-like tones, (236, 196, 170) at 0 to (75, 48, 34) at 1.
Eigen::Vector3f SkinToneColor(double tone);

// The light of the colour views at one moment (HandScene::RenderColor).
struct ColorLighting {
  double intensity = 1.0;                          // multiplies every colour
  Eigen::Vector3d tint = Eigen::Vector3d::Ones();  // RGB gains of the light's colour
  // Unit direction towards the light, in the frame of the posed scene's vertices (the
  // world); zero: a light above-left of each camera, towards the scene (the default light).
  Eigen::Vector3d towards_light = Eigen::Vector3d::Zero();
};

// Lighting that changes over a sequence (`gausshand synth --lighting changing`).
struct LightingOptions {
  bool changing = false;  // false: ColorLighting() in every frame
  double intensity_min = 0.55, intensity_max = 1.4;
  double temperature_min_k = 3000.0, temperature_max_k = 7000.0;
  double period_s = 6.0;  // of the intensity; the temperature drifts at 1.7x, the light circles at 0.8x
  bool IsValid(std::string* error) const;
};

// Lighting at time t (seconds): intensity and colour temperature oscillate between their
// bounds, sinusoids of seeded phase; the light circles the viewing axis 50 degrees off it,
// in front of and above the hand.
ColorLighting LightingAt(const LightingOptions& options, uint64_t seed, double time_s);

// RGB gains of black-body light of `kelvin` relative to 6500 K (about white), scaled to unit
// luminance (0.30 R + 0.59 G + 0.11 B = 1); tabulated 2500-10000 K and interpolated.
Eigen::Vector3d ColorTemperatureTint(double kelvin);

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
  // The scene's frame (the DOFs', the depth camera's) in the vertices' frame: identity
  // unless the scene was moved into the world (synth's --camera-pose).
  Eigen::Isometry3f world_from_scene = Eigen::Isometry3f::Identity();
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
  // The same under `lighting`: every colour is albedo * shading * intensity * tint, with
  // the Lambert shading of Render (0.3 + 0.7 |n . l|) for the lighting's direction.
  void RenderColor(const Camera& camera, const PosedScene& posed, const ColorLighting& lighting,
                   ColorImage* image) const;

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

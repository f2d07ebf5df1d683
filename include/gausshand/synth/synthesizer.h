// Rendering whole synthetic sequences (`gausshand synth`): a motion drives the skinned
// hand scene, each frame is rasterized for the depth camera (and optional colour cameras),
// sensor noise is applied, and the frames, part labels and ground truth (26 OpenXR joints,
// 26 DOFs, the gesture for `gestures`) are written as a sequence folder (docs/sequences.md) with
// io/sequence.h's SequenceWriter.
//
// Frames: the motion is generated in front of the depth camera (its frame). The depth
// camera is placed in the world at `depth_camera.world_from_camera` (identity by default,
// then world = depth camera frame) and the posed scene moves with it, so the images do not
// depend on the camera pose (up to float rounding) while the ground truth, the colour
// cameras and sequence.json are in the world frame (docs/synth.md, "Camera pose").
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/synth/hand_scene.h"
#include "gausshand/synth/motion.h"
#include "gausshand/synth/sensor_noise.h"

namespace gausshand {

struct SynthOptions {
  std::string out_folder;             // sequence folder to write
  std::string mesh_path;              // right-hand mesh (DefaultHandMeshPath(models, kRight));
                                      // a left-hand mesh is mirrored to a right one
  // false: the mesh is scaled to the default hand's length (HandLength of
  // DefaultRightHandDefinition(), 0.19 m), so scene.hand_scale is relative to the default
  // hand whatever the file's units; true: the file's own size.
  bool mesh_native_size = false;
  std::string motion = "random";      // MotionNames()
  int frames = 100;
  uint64_t seed = 0;
  double fps = 30.0;
  // Defaults: 320x240, Dexter 1 intrinsics, identity pose. `world_from_camera` places the
  // camera (and the scene in front of it) in the world frame of the ground truth.
  Camera depth_camera;
  SensorNoiseOptions noise;
  HandSceneOptions scene;             // handedness, scales, forearm, clutter
  int color_cameras = 0;              // colour cameras on a ring around the hand
  // 2: a right and a left hand (synth/two_hands.h; scene.handedness is ignored), the left
  // one `left_hand_scale` (0: scene.hand_scale) and placed by TwoHandChoreography with
  // phases `two_hand_phase_s` long.
  int hands = 1;
  double left_hand_scale = 0.0;
  // With hands = 2, which of the pair is drawn (and in the ground truth): "both", or
  // "right" / "left" alone, moving exactly as in the pair (to measure a hand tracked alone).
  std::string draw_hands = "both";
  double two_hand_phase_s = 1.5;
  LightingOptions lighting;           // colour views: fixed or changing light
  ColorNoiseOptions color_noise;      // colour views: blur and noise
  double gesture_hold_min_s = 1.0;    // `gestures`: hold durations (seconds)
  double gesture_hold_max_s = 2.0;
  bool write_labels = true;
  // Folder with animbank.pose and model_hand.json for `poses`; empty or missing = the
  // joint-coupled prior (SynthSummary::pose_source says which).
  std::string pose_bank_dir;

  bool IsValid(std::string* error) const;
};

struct SynthSummary {
  int frames = 0;
  double seconds = 0.0;         // wall time of the whole run
  double render_seconds = 0.0;  // posing + rasterizing + noise (no file writing)
  std::string pose_source;      // for `poses`: "animbank (N poses)" or "prior (reason)"
  double mean_hand_pixels = 0.0;  // mean count of depth pixels labelled hand (2..12)
};

// Colour cameras on a ring of radius `radius_m` around `centre_m`, in front of the hand:
// azimuths spread over +-75 degrees about the depth camera's view direction, elevations
// alternating +15 / -10 degrees, each looking at the centre with image "down" close to the
// depth camera's +y. `centre_m` and the returned poses are in the depth camera's frame
// (SynthesizeSequence moves them into the world). Intrinsics copied from `like`; names
// "cam1", "cam2", ...
std::vector<Camera> ColorCameraRing(const Camera& like, int count, const Eigen::Vector3d& centre_m,
                                    double radius_m);

// One rendered frame, as handed to the observer of SynthesizeSequence (valid during the call).
struct SynthFrame {
  int index = 0;
  const Camera* depth_camera = nullptr;
  const DepthImage* depth = nullptr;    // after noise, metres
  const LabelImage* labels = nullptr;   // 0 where depth is invalid
  const std::vector<Camera>* color_cameras = nullptr;
  const std::vector<ColorImage>* colors = nullptr;
  const HandJoints* joints = nullptr;   // ground truth, world frame; null: no hand drawn
  const HandJoints* left_joints = nullptr;  // the left hand's with SynthOptions::hands = 2
  const MotionSample* sample = nullptr; // DOFs (depth camera frame) and gesture label
};

// The frame a tracker receives for `f` (index, time at `fps`, the depth camera and depth
// after noise, and the colour views), as reading the written sequence would give it.
Frame FrameFromSynth(const SynthFrame& f, double fps);

// Renders and writes the sequence. `on_frame` (may be empty) is called after each frame is
// written. Error names the file or option at fault; the folder is unfinished (no
// sequence.json) if writing fails midway.
Status SynthesizeSequence(const SynthOptions& options,
                          const std::function<void(const SynthFrame&)>& on_frame,
                          SynthSummary* summary);

// Preview helpers (docs and --preview): depth colourised between near_m and far_m (0 =
// black), labels in a fixed palette, and the ground-truth joints drawn as a skeleton.
ColorImage ColorizeDepth(const DepthImage& depth, double near_m, double far_m);
ColorImage ColorizeLabels(const LabelImage& labels);
// Draws the 26 joints (projected with `camera`, joints in the world frame) as bones and
// dots onto `image` (the camera's size).
void DrawJoints(const Camera& camera, const HandJoints& joints, ColorImage* image);
// Writes text at pixel (x, y) in white with a dark outline.
void DrawLabel(const std::string& text, int x, int y, ColorImage* image);
// Places images left to right (heights may differ; padded with black).
ColorImage TileHorizontally(const std::vector<ColorImage>& images);

}  // namespace gausshand

// Hand motions for synthetic sequences: the 26 DOFs as a smooth function of the frame
// index, deterministic per seed.
//
// Motions (MotionNames()):
//   adbadd      abduction-adduction of all fingers, fingers extended (Dexter 1)
//   fingercount counting 1-5 from a fist, one finger more each step (Dexter 1)
//   fingerwave  each finger flexes in turn, little to index, a travelling wave (Dexter 1)
//   flexex1     flexion-extension of all fingers together, open hand <-> fist (Dexter 1)
//   pinch       the thumb touches each fingertip in turn (Dexter 1)
//   random      random poses from the joint-coupled prior, smoothly interpolated (Dexter 1)
//   tigergrasp  open hand <-> "tiger claw" (MCP extended, PIP/DIP flexed) (Dexter 1)
//   fast        random finger motion under large, quick global translation and rotation
//   gestures    holds each static gesture (StaticGestureNames()) in turn for 1-2 s; the
//               sample carries the gesture name, transitions carry "" (JSON null)
//   poses       random realistic poses (Intel animbank retargeted, else the prior), a new
//               pose every 0.4 s with a widely varying global orientation
//
// Global pose: at dofs = 0 the wrist frame is the camera frame (fingers towards the camera).
// Every motion starts from BasePalmRotation(), which turns the palm to face the camera with
// the fingers pointing up in the image (Dexter-like), and places the middle of the palm at
// `centre_m`; Dexter-like motions add a slow drift (a few cm, about 10 degrees), `fast` a
// large quick one. The wrist translation is chosen so the global rotation turns the hand
// about the middle of the palm, not the wrist.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

// The ten motion names above, in that order.
const std::vector<std::string>& MotionNames();

// Static gestures of the gesture set: open, fist, point, v_sign, pinch, thumbs_up, ok,
// count_0 .. count_5.
const std::vector<std::string>& StaticGestureNames();

// Rotation (camera_from_wrist at rest) that turns the palm towards the camera with the
// fingers pointing up in the image: wrist -Z (fingers) -> camera -Y (up), wrist -Y (palm)
// -> camera -Z (towards the camera), wrist X -> camera -X.
Eigen::Matrix3d BasePalmRotation();

// Finger DOFs (entries 6..25; 0..5 are zero) of a static gesture for `skeleton`. Thumb
// contacts (pinch, ok, the thumb folded over fingers in fist/point/count poses) are solved
// by inverse kinematics on the given skeleton, so they hold for scaled hands too. Error for
// an unknown name. The table of finger angles is in docs/synth.md.
Status GestureDofs(const Skeleton& skeleton, const std::string& name, Dofs* dofs);

// A bank of finger poses (entries 6..25 used) read from the Intel hand_tracking_samples
// animbank (17 bones x position + quaternion per line), retargeted onto the gausshand DOFs:
// joint angles between consecutive bones, relative to each joint's frame, become flexion
// and abduction. `model_json_path` is the animbank's model_hand.json (joint frames).
Status LoadAnimbankPoses(const std::string& pose_path, const std::string& model_json_path,
                         std::vector<Dofs>* poses);

struct MotionOptions {
  std::string motion = "random";
  uint64_t seed = 0;
  double fps = 30.0;
  // Middle of the palm (OpenXR palm joint); 3 cm below the image centre at 0.45 m, so that
  // palm and fingers are centred.
  Eigen::Vector3d centre_m = Eigen::Vector3d(0.0, 0.03, 0.45);
  // `gestures`: each hold lasts uniformly between these (seconds).
  double gesture_hold_min_s = 1.0;
  double gesture_hold_max_s = 2.0;
  // Finger poses for `poses` (e.g. LoadAnimbankPoses); empty = the joint-coupled prior.
  std::vector<Dofs> pose_bank;

  bool IsValid(std::string* error) const;
};

struct MotionSample {
  Dofs dofs = Dofs::Zero();
  // Only for `gestures`: the gesture held, or "" during a transition; otherwise nullopt.
  std::optional<std::string> gesture;
};

class MotionGenerator {
 public:
  // Precomputes the motion's keyframes for `skeleton` (its proportions matter for contacts
  // and for centring the hand). Error on invalid options or an unknown motion name.
  static Status Create(const Skeleton& skeleton, const MotionOptions& options,
                       MotionGenerator* generator);

  // The pose at frame `frame` (>= 0): finite, finger DOFs within the skeleton's limits,
  // continuous in time. Depends only on (options, skeleton, frame).
  MotionSample Sample(int frame) const;

  const MotionOptions& options() const { return options_; }

 private:
  struct Key {
    double time_s = 0.0;      // start of the hold
    double hold_s = 0.0;      // the pose is held this long, then blends to the next key
    double blend_s = 0.5;
    Dofs fingers = Dofs::Zero();
    Eigen::Vector3d rotation = Eigen::Vector3d::Zero();  // extra global rotation (vector)
    Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // extra global translation
    std::string gesture;
  };
  void SampleKeys(double t, Dofs* fingers, Eigen::Vector3d* rotation, Eigen::Vector3d* offset,
                  std::string* gesture) const;

  MotionOptions options_;
  Skeleton skeleton_{DefaultRightHandDefinition()};
  int kind_ = 0;
  Eigen::Vector3d palm_in_wrist_ = Eigen::Vector3d::Zero();
  std::vector<Key> keys_;   // keyframed motions (looping)
  double loop_s_ = 0.0;
  Dofs open_ = Dofs::Zero(), fist_ = Dofs::Zero(), claw_ = Dofs::Zero();
  std::array<Dofs, 4> pinch_{};  // thumb to index .. little
  // Drift: per axis two sinusoids (amplitude, angular frequency, phase).
  struct Wave {
    double amplitude = 0.0, omega = 0.0, phase = 0.0;
  };
  std::array<std::array<Wave, 2>, 6> drift_{};
  double period_s_ = 2.0;
  double phase_ = 0.0;
};

}  // namespace gausshand

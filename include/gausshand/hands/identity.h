// Identities of hands over time (docs/two_hands.md, "Identities and left/right"): this
// frame's hands are assigned to the previous frames' by their 3D centroids, so that each hand
// keeps one id over a sequence, and each gets a left/right label.
//
// - Assignment: the one-to-one assignment of observations to tracks that minimises the sum
//   of distances between each observation's centroid and its track's predicted centroid
//   (last position + damped velocity), over pairs closer than `gate_m`; exact (all
//   assignments) for up to 6 observations and tracks, greedy by distance beyond.
// - Uncertainty counter: a track unseen for up to `keep_unseen_frames` frames keeps its id
//   and is matched again when the hand comes back near where it was; a new track becomes
//   `established` (reported) after `established_after` frames seen.
// - Left/right: over a track's first `label_frames` frames seen, it accumulates evidence,
//   log-odds of right over left: the fitted models' (AddModelEvidence, e.g. the confidences
//   of a right and a left model fitted to the hand) and rules on the hand's shape and place:
//   the direction the forearm leaves the hand in (`rule_weight`), and, with two hands in
//   view, which one is on which side (`rule_weight`). The rules assume a camera facing the
//   user (`camera_faces_user`: the user's right hand is on the image's left); false for a
//   camera looking over the user's shoulder. After that the label is kept, so that hands
//   that cross keep theirs. Two tracks in view at once are never given the same label: a
//   track still deciding takes the other label than an established one, and of two
//   established ones the weaker evidence gives way.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct HandIdentityOptions {
  double gate_m = 0.15;             // farther from a track's prediction: not that hand
  int keep_unseen_frames = 20;      // the uncertainty counter's limit
  int established_after = 3;        // frames seen before a new track is established
  double velocity_damping = 0.7;    // prediction = position + damping * last velocity
  int label_frames = 5;             // frames over which a track's label is decided
  double rule_weight = 0.3;         // log-odds a shape or place rule adds per frame
  bool camera_faces_user = true;

  bool IsValid(std::string* error) const;
};

// One hand found in this frame.
struct HandObservation {
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  // camera frame
  // This frame's evidence that it is a right hand, log-odds (positive: right); 0 = none.
  double right_log_odds = 0.0;
  // Unit direction from the wrist along the forearm (camera frame), zero = unknown (the
  // forearm was not seen). Used by the shape rule when right_log_odds is 0.
  Eigen::Vector3d forearm_direction = Eigen::Vector3d::Zero();
};

struct HandTrack {
  int id = 0;
  bool established = false;
  int frames_seen = 0;
  int frames_unseen = 0;   // since last seen (0: seen this frame)
  int observation = -1;    // index of this frame's observation, -1: not seen this frame
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // last seen centroid, camera frame
  Eigen::Vector3d velocity_m = Eigen::Vector3d::Zero();  // per frame
  double right_log_odds = 0.0;  // accumulated handedness evidence
  Handedness handedness = Handedness::kRight;  // the label reported (from right_log_odds)
};

class HandIdentityTracker {
 public:
  explicit HandIdentityTracker(const HandIdentityOptions& options = HandIdentityOptions());

  // Assigns this frame's observations to tracks (new tracks for the unassigned), updates
  // the counters and labels (HandObservation::right_log_odds and the rules), and drops
  // tracks unseen for more than keep_unseen_frames.
  void Update(const std::vector<HandObservation>& observations);
  // Adds `observations[i].right_log_odds` (model evidence found after Update, e.g. by
  // tracking the hands it identified) to the track observation i went to in the last
  // Update, while that track is deciding its label, and labels again. Same observations
  // (count and order) as the last Update.
  void AddModelEvidence(const std::vector<HandObservation>& observations);
  // The live tracks, oldest id first.
  const std::vector<HandTrack>& hands() const { return tracks_; }
  // The track observation `i` of the last Update went to (null when none: never happens
  // after Update, every observation gets a track).
  const HandTrack* TrackOf(int observation) const;
  void Reset();

 private:
  HandIdentityOptions options_;
  std::vector<HandTrack> tracks_;
  int next_id_ = 0;

  void Assign(const std::vector<HandObservation>& observations, std::vector<int>* track_of_observation) const;
  void ApplyRules(const std::vector<HandObservation>& observations);
  void Label();  // labels from the evidence, then the one-of-each rule
};

}  // namespace gausshand

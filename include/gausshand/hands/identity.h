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
//   that cross keep theirs. Two tracks in view at once are never shown with the same
//   label: a track still deciding is shown the other label than a decided one (its own
//   evidence goes on accumulating unchanged), and of two decided ones the weaker evidence
//   gives way.
// - Re-identification by label: a track unseen for more than `keep_unseen_frames` is no
//   longer matched by position, but its id and label are remembered for `remember_frames`
//   frames more. A decided track in view takes the remembered id of its label, or the id
//   of an older live track of its label that is not seen this frame (the
//   same hand, found again where the position did not match, e.g. after two hands that
//   crossed were lost together). While such an id exists, a new track is established only
//   once its label is decided, so that it is not reported under a new id first. With one
//   left and one right hand (two hands in view), each hand keeps its id over losses.
//   renamed() lists the id changes of the last Update, for the caller's per-id state.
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
  // Frames an established id and its label are remembered after its track is dropped, for
  // re-identification by label (0: forgotten at once).
  int remember_frames = 90;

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

// An id change of the identity tracker: the track that had id `from` has id `to` now.
struct IdRename {
  int from = 0, to = 0;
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
  // The live tracks, by id.
  const std::vector<HandTrack>& hands() const { return tracks_; }
  // The id changes of the last Update (re-identification by label), in order: a per-id
  // state of the caller moves from `from` to `to` (the state of `to`, if any, is stale).
  const std::vector<IdRename>& renamed() const { return renamed_; }
  // The track observation `i` of the last Update went to (null when none: never happens
  // after Update, every observation gets a track).
  const HandTrack* TrackOf(int observation) const;
  void Reset();

 private:
  HandIdentityOptions options_;
  std::vector<HandTrack> tracks_;
  // Dropped established tracks, remembered for re-identification (frames_unseen counts on).
  std::vector<HandTrack> remembered_;
  std::vector<IdRename> renamed_;
  int next_id_ = 0;

  void Assign(const std::vector<HandObservation>& observations, std::vector<int>* track_of_observation) const;
  void ApplyRules(const std::vector<HandObservation>& observations);
  void Label();  // labels from the evidence, then the one-of-each rule
  bool Deciding(const HandTrack& t) const { return t.frames_seen <= options_.label_frames; }
  void Reidentify(const std::vector<int>& decided_now);
};

}  // namespace gausshand

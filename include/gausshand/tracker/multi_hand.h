// Tracking several hands at once (docs/two_hands.md): a MultiHandTracker finds the hands
// of each frame (hands/hand_finder.h: two-step density clustering, each cluster scored as a
// hand), gives them identities and left/right labels over time (hands/identity.h), and
// tracks each with a Tracker of its own (its own pose history and online shape estimate)
// on the frame with the other hands' pixels taken out.
//
// Left or right: while a hand is new (its first `handedness_frames` frames seen) it is
// tracked with both a right and a left model, and the difference of their calibrated
// confidences (as log-odds, times `model_evidence_weight`) is the identity tracker's model
// evidence; after that only the model of its label runs (and again both if the label
// changes). The place and shape rules of HandIdentityTracker add their evidence throughout.
//
// The frame is reduced and has its planes removed once (ReduceToWorkingResolution); each
// hand's Tracker receives that working frame with the other hands' pixels set to no data.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/hands/hand_finder.h"
#include "gausshand/hands/identity.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand {

struct MultiHandOptions {
  TrackerOptions tracker;      // each hand's tracker (also the reduction and plane removal)
  HandFinderOptions finder;    // its `segmentation` is replaced by tracker.segmentation
  HandIdentityOptions identity;
  int max_hands = 2;
  int handedness_frames = 5;
  double model_evidence_weight = 0.5;
  // Report a hand only once its identity is established (HandIdentityOptions::established_after).
  bool report_established_only = true;
  // Replaces tracker.open_hand_starts in each hand's tracker. Off: a hand's candidate can
  // hold part of the other hand while they touch or cross, and the blob-centred, spread
  // starts then fit the other hand (tuning seeds 601-604: seed 604's left/right 45-53 %
  // with them, 99.6-100 % without; docs/two_hands.md).
  bool open_hand_starts = false;
  bool IsValid(std::string* error) const;
};

// One hand of a frame.
struct HandTrackResult {
  int id = 0;
  Handedness handedness = Handedness::kRight;
  TrackResult result;  // the hand's tracker on this frame (depth camera frame)
};

struct MultiTrackResult {
  Status status;                       // error only for bad input
  std::vector<HandTrackResult> hands;  // the hands found and established, by id
  int hands_found = 0;                 // hands of this frame (detections and model-claimed), before identities
  double finding_ms = 0.0;             // reduction + hand finding + identities
  double total_ms = 0.0;
  double cpu_ms = 0.0;                 // the thread's CPU time of the call
};

class MultiHandTracker {
 public:
  // `right_model`: a right-hand model (the left one is its mirror image, MirrorModel).
  // `forest`: shared by every hand's tracker (null: loaded as Tracker::Create does).
  static Status Create(const HandModel& right_model, const MultiHandOptions& options,
                       std::shared_ptr<const RandomForest> forest, std::unique_ptr<MultiHandTracker>* out);
  ~MultiHandTracker();
  MultiHandTracker(const MultiHandTracker&) = delete;
  MultiHandTracker& operator=(const MultiHandTracker&) = delete;

  MultiTrackResult track(const Frame& frame);
  // The last frame's hand finding (working resolution), for pictures and diagnostics.
  const HandFinding& last_finding() const;
  void Reset();

 private:
  MultiHandTracker();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gausshand

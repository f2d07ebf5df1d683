// ClassicHandsTracker: the classical mode on several hands at once (`gausshand track
// --method classic --hands N`, docs/two_hands.md "Classical mode", "Two hands").
//
// Per frame:
//  1. The hands are found by HandFinder (hands/hand_finder.h: two-step density clustering,
//     the forearm cut at the wrist, touching hands split), at most `finder.max_hands`.
//  2. Candidate regions: each hand found (the finder's wrist-cut mask) and each candidate
//     cluster (HandFinding::clusters) in which no hand was found, e.g. a hand crossed in
//     front of the other that the segmenter did not take. A region on which two hands
//     followed until recently lie (touching, overlapping) is split between them: each pixel
//     to the nearer predicted palm.
//  3. Each region is the region of the contour pipeline (ContourHandDetector): its slab,
//     wrist cut, palm, fingertips and, from the naming cost as a left against a right
//     hand, the shape evidence for its label (ContourHand::right_log_odds). The largest
//     `finder.max_hands` contours are the hands of the frame.
//  4. Identities: HandIdentityTracker (hands/identity.h), the one the model-based path
//     uses: the gated least-distance assignment (core/assignment.h) of the hands' palms to
//     the tracks' predictions, the uncertainty counter (a hand unseen for up to
//     keep_unseen_frames keeps its id), established after a few frames, and the left/right
//     label decided over a track's first frames from the shape evidence above plus its
//     place and forearm rules (the direction the contour leaves the image in), then kept.
//  5. Each hand's fingers are named as a hand of its label (NameContourFingers), and its
//     gestures spotted by a ClassicTracker of its own (its own filters, its id on the
//     events). An established hand not seen in a frame steps its filters with no hand, so
//     its gestures end.
// Only established hands are reported.
//
// Not thread-safe (one per thread); deterministic: the same frames in the same order give
// the same results.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/classic/classic_tracker.h"
#include "gausshand/classic/contour_hand.h"
#include "gausshand/core/status.h"
#include "gausshand/hands/hand_finder.h"
#include "gausshand/hands/identity.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct ClassicHandsOptions {
  ClassicTrackerOptions tracker;  // per hand; contour.handedness is each hand's label
  HandFinderOptions finder;       // finder.max_hands: the most hands reported
  // HandIdentityOptions' defaults but a 25 cm gate: a palm moves farther between frames
  // than the model-based path's centroid when touching hands part (tuned on synth --hands 2
  // seeds 601-604: 17 identity swaps against 22 with 15 cm).
  HandIdentityOptions identity = [] {
    HandIdentityOptions o;
    o.gate_m = 0.25;
    return o;
  }();
  // Touching or overlapping hands found as one region: the hands seen within the last
  // recent_frames frames whose predicted palm lies within claim_radius_m of a point of a
  // region share its pixels (each to the nearest prediction).
  int recent_frames = 3;
  double claim_radius_m = 0.04;
  // The nearest prediction by sqrt(dx^2 + dy^2 + (w dz)^2), camera frame. 0 (across the
  // image only) was best on the tuning seeds 601-604 (22 swaps against 30 with w = 1 and 42
  // with w = 3, the 15 cm gate).
  double split_depth_weight = 0.0;

  bool IsValid(std::string* error) const;
};

// One hand of a frame: its identity and its contour-mode result.
struct ClassicHandResult {
  bool seen = false;  // seen this frame (then result.hand.found)
  int id = 0;
  Handedness handedness = Handedness::kRight;  // the identity's label
  ClassicResult result;  // contour, fingertips (camera frame), gestures, events (by id)
};

struct ClassicHandsResult {
  std::vector<ClassicHandResult> hands;    // established hands, by id (seen or not)
  std::vector<GestureEngineEvent> events;  // the reported hands' events, by id
  int hands_found = 0;                     // by the finder this frame (before steps 2-3)
};

class ClassicHandsTracker {
 public:
  // Fails on invalid options.
  static Status Create(const ClassicHandsOptions& options,
                       std::unique_ptr<ClassicHandsTracker>* tracker);
  ~ClassicHandsTracker();  // not copyable: its HandFinder is not

  // Finds, identifies and follows the hands of `frame` (camera frame). Errors only for bad
  // input (a depth image that does not match its camera); no hand is a result.
  Status Track(const Frame& frame, ClassicHandsResult* result);
  // The options given to Create.
  const ClassicHandsOptions& options() const { return options_; }
  // Forgets identities and gesture filters.
  void Reset();

 private:
  explicit ClassicHandsTracker(const ClassicHandsOptions& options);
  ClassicHandsOptions options_;
  HandFinder finder_;
  HandFinding finding_;
  ContourHandDetector detector_;
  HandIdentityTracker identity_;
  std::map<int, std::unique_ptr<ClassicTracker>> trackers_;  // by track id
};

}  // namespace gausshand

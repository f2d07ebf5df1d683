// ClassicTracker: the classical mode in one call per frame (`gausshand track --method
// classic`, docs/two_hands.md "Classical mode"): the contour hand of classic/contour_hand.h
// (palm, fingertips, finger names) and the seed systems' rule gestures on it, spotted over
// time by the FIR integrator of gestures/spotting.h, as the model-based path's
// GestureEngine does (the same filter options, the same names as models/gestures/rules.json,
// so the two paths are scored alike).
//
// The rules on the finger count n of the frame (a frame without a hand detects nothing):
//   count_0 .. count_5   n == 0 .. 5 (thumb included)            group "count"
//   open                 n == 5                                   group "shape"
//   fist                 n == 0                                   group "shape"
//   point                n == 1 and that finger is the index,
//                        or unnamed                               group "shape"
// Each rule's per-frame detection feeds its SpottingFilter; a gesture that starts ends the
// others of its group that are on (their end events first), as GestureEngine with
// exclusive_groups. The gesture score is the filter's decision value (GestureState::spotting).
//
// Not thread-safe (one per thread); deterministic: the same frames in the same order give
// the same results.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gausshand/classic/contour_hand.h"
#include "gausshand/core/status.h"
#include "gausshand/gestures/engine.h"
#include "gausshand/gestures/spotting.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct ClassicTrackerOptions {
  ContourHandOptions contour;
  SpottingFilterOptions filter;  // GestureEngineOptions' defaults

  bool IsValid(std::string* error) const;
};

// The gestures of the classical mode in output order: open, fist, point, count_0..count_5.
const std::vector<std::string>& ClassicGestureNames();

struct ClassicResult {
  ContourHand hand;                        // hand.found: whether a hand was seen
  int finger_count = 0;                    // hand.fingertips.size()
  std::vector<GestureState> gestures;      // ClassicGestureNames() order (rule_score 0 or 1)
  std::vector<GestureEngineEvent> events;  // gesture_start / gesture_end of this frame
};

class ClassicTracker {
 public:
  // Fails on invalid options.
  static Status Create(const ClassicTrackerOptions& options,
                       std::unique_ptr<ClassicTracker>* tracker);
  ~ClassicTracker();
  ClassicTracker(const ClassicTracker&) = delete;
  ClassicTracker& operator=(const ClassicTracker&) = delete;

  // Detects the hand of `frame` (camera frame) and steps the gesture filters; `hand_id` is
  // the events' hand. `region`: null (the slab behind the nearest depth) or a hand mask of
  // the depth image's size (e.g. HandSegmentation::mask). Errors as ContourHandDetector::Detect.
  Status Track(const Frame& frame, ClassicResult* result, const Image<uint8_t>* region = nullptr,
               int hand_id = 0);
  // The gesture step of Track alone, on a hand detected elsewhere (`hand`, e.g. by
  // ClassicHandsTracker; a hand not found detects no gesture): the events are `frame`'s.
  void Step(const Frame& frame, ContourHand hand, int hand_id, ClassicResult* result);
  // Forgets the gesture filters' history.
  void Reset();

  const ClassicTrackerOptions& options() const { return options_; }

 private:
  explicit ClassicTracker(const ClassicTrackerOptions& options);

  ClassicTrackerOptions options_;
  ContourHandDetector detector_;
  std::vector<SpottingFilter> filters_;  // one per ClassicGestureNames() entry
};

}  // namespace gausshand

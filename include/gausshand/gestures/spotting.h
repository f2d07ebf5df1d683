// Gesture spotting: turning a flickering per-frame detection (a rule that holds in most but
// not all frames of a held gesture) into clean start and end events. The binary signal x_t
// (1 when the rule holds) passes through the "digital integrator" of the bare-hand virtual
// environment systems that gausshand's gesture layer follows, a moving-average FIR filter
// of order N:
//   y_t = (1/N) sum_{k=0}^{N-1} x_{t-k}      (x before the first frame counts as 0)
// with hysteresis: the gesture starts in the frame where y rises above `on_threshold` and
// ends in the frame where y falls below `off_threshold` (off <= on). The source system used
// N = 24, 42 and 100 frames. A larger N rejects longer dropouts but delays the start by
// about N * on_threshold frames.
#pragma once

#include <string>
#include <vector>

namespace gausshand {

struct SpottingFilterOptions {
  int order = 24;              // N, frames (>= 1)
  // Defaults favour a short start latency (about on * N frames) over rejecting long
  // spurious detections; docs/gestures.md measures both 0.5 / 0.3 and these.
  double on_threshold = 0.25;   // start when y_t > on_threshold
  double off_threshold = 0.15;  // end when y_t < off_threshold; 0 < off <= on < 1

  bool IsValid(std::string* error) const;
};

enum class SpottingTransition { kNone, kStart, kEnd };

// The FIR integrator with hysteresis for one gesture. O(1) per frame.
class SpottingFilter {
 public:
  explicit SpottingFilter(const SpottingFilterOptions& options);

  // Feeds the detection of the next frame; returns kStart / kEnd in the frame where the
  // filtered state changes, else kNone.
  SpottingTransition Push(bool detection);
  void Reset();

  double value() const { return static_cast<double>(sum_) / options_.order; }  // y_t
  bool active() const { return active_; }
  const SpottingFilterOptions& options() const { return options_; }

 private:
  SpottingFilterOptions options_;
  std::vector<unsigned char> window_;  // last N detections, ring buffer
  int head_ = 0;
  int sum_ = 0;
  bool active_ = false;
};

}  // namespace gausshand

#include "gausshand/gestures/spotting.h"

#include <cmath>

#include "gausshand/core/status.h"

namespace gausshand {

bool SpottingFilterOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (order < 1 || order > 100000) return fail("order must be in [1, 100000]");
  if (!(on_threshold >= 0 && on_threshold < 1)) return fail("on_threshold must be in [0, 1)");
  if (!(off_threshold > 0 && off_threshold <= on_threshold))
    return fail("off_threshold must be in (0, on_threshold]");
  return true;
}

SpottingFilter::SpottingFilter(const SpottingFilterOptions& options) : options_(options) {
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  window_.assign(options_.order, 0);
}

void SpottingFilter::Reset() {
  std::fill(window_.begin(), window_.end(), 0);
  head_ = 0;
  sum_ = 0;
  active_ = false;
}

SpottingTransition SpottingFilter::Push(bool detection) {
  sum_ -= window_[head_];
  window_[head_] = detection ? 1 : 0;
  sum_ += window_[head_];
  head_ = (head_ + 1) % options_.order;
  const double y = value();
  if (!active_ && y > options_.on_threshold) {
    active_ = true;
    return SpottingTransition::kStart;
  }
  if (active_ && y < options_.off_threshold) {
    active_ = false;
    return SpottingTransition::kEnd;
  }
  return SpottingTransition::kNone;
}

}  // namespace gausshand

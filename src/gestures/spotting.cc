#include "gausshand/gestures/spotting.h"

#include <algorithm>
#include <cmath>

#include "gausshand/core/status.h"

namespace gausshand {

bool SpottingFilterOptions::IsValid(std::string* error) const {
  if (order < 1 || order > 100000) return Invalid(error, "order must be in [1, 100000]");
  if (!(on_threshold >= 0 && on_threshold < 1))
    return Invalid(error, "on_threshold must be in [0, 1)");
  if (!(off_threshold > 0 && off_threshold <= on_threshold))
    return Invalid(error, "off_threshold must be in (0, on_threshold]");
  if (start_window < 0 || start_window > 100000)
    return Invalid(error, "start_window must be in [0, 100000] (0 = the order)");
  return true;
}

SpottingFilter::SpottingFilter(const SpottingFilterOptions& options) : options_(options) {
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  window_.assign(options_.order, 0);
}

int SpottingFilter::StartWindow() const {
  return options_.start_window == 0 ? options_.order
                                    : std::min(options_.order, options_.start_window);
}

void SpottingFilter::Reset() {
  std::fill(window_.begin(), window_.end(), 0);
  head_ = 0;
  sum_ = 0;
  start_sum_ = 0;
  active_ = false;
  armed_ = true;
  end_length_ = 0;
  end_sum_ = 0;
  decision_ = 0.0;
}

void SpottingFilter::ForceEnd() {
  if (!active_) return;
  active_ = false;
  armed_ = false;
}

SpottingTransition SpottingFilter::Push(bool detection) {
  const int n = options_.order;
  const int w = StartWindow();
  const int x = detection ? 1 : 0;
  // The entry leaving the start window (pushed w frames ago); for w == n it is the slot
  // about to be overwritten, which leaves both windows.
  if (w < n) start_sum_ -= window_[(head_ - w + n) % n];
  sum_ -= window_[head_];
  window_[head_] = static_cast<unsigned char>(x);
  sum_ += x;
  head_ = (head_ + 1) % n;
  if (w < n) {
    start_sum_ += x;
  } else {
    start_sum_ = sum_;
  }

  if (!active_) {
    decision_ = static_cast<double>(start_sum_) / w;
    if (!armed_) {
      armed_ = decision_ <= options_.on_threshold;
      return SpottingTransition::kNone;
    }
    if (decision_ > options_.on_threshold) {
      active_ = true;
      end_length_ = w;
      end_sum_ = start_sum_;
      return SpottingTransition::kStart;
    }
    return SpottingTransition::kNone;
  }
  // Active: the end window is anchored w frames before the start frame and grows until it
  // spans the last n frames.
  if (end_length_ + 1 >= n) {
    end_length_ = n;
    end_sum_ = sum_;
  } else {
    ++end_length_;
    end_sum_ += x;
  }
  decision_ = static_cast<double>(end_sum_) / end_length_;
  if (decision_ < options_.off_threshold) {
    active_ = false;
    return SpottingTransition::kEnd;
  }
  return SpottingTransition::kNone;
}

}  // namespace gausshand

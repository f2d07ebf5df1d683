// The tracker and guide switches that `gausshand track` and `gausshand eval-guidance` share,
// so that both commands spell, document and apply them the same way.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "gausshand/tracker/tracker.h"

namespace gausshand::cli {

struct TrackingSwitches {
  std::string finger_resets = "on";        // TrackerOptions::finger_resets
  int contact_interval = -1;               // -1: TrackerOptions::contact_hypothesis_interval's default
  std::string detection_reset = "better";  // GuidanceOptions::reset_only_when_better
  std::string online_scale = "on";         // TrackerOptions::online_scale.enabled
  std::string finger_lengths = "on";       // TrackerOptions::online_scale.finger_lengths
  std::string hand_finding = "on";         // SegmentationOptions::score_candidates
  std::string remove_planes = "on";        // TrackerOptions::plane_removal (on: 2 planes)

  // Adds --finger-resets, --contact-interval, --detection-reset, --online-scale,
  // --finger-lengths, --remove-planes and --hand-finding to `sub`.
  void Add(CLI::App* sub);
  void Apply(TrackerOptions* options) const;
};

}  // namespace gausshand::cli

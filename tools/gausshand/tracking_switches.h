// The tracker and guide switches that `gausshand track`, `gausshand live` and `gausshand
// eval-guidance` share, so that the commands spell, document and apply them the same way;
// and the tracker flags of `track` and `live` (TrackerFlags).
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "gausshand/model/hand_model.h"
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

// The flags that make the tracker of `track` and `live`: the model, the detection guidance
// and the switches above.
struct TrackerFlags {
  std::string model;
  std::string guidance = "on";  // on: forest + fingertip detection guide the tracker
  std::string forest;
  int guide_interval = -1;   // -1: GuidanceOptions::confident_interval's default
  int max_evaluations = -1;  // -1: TrackerOptions' default
  std::string views = "depth";  // TrackerOptions::views (`track --views`)
  TrackingSwitches switches;

  // --model, --guidance, --forest and --guide-interval.
  void Add(CLI::App* sub);
  // The switches (TrackingSwitches::Add) and --evaluations, the tuning flags that follow a
  // command's own.
  void AddTuning(CLI::App* sub);
  // Loads the model (--model, else the shipped hand_sog.json), mirrored when its hand is
  // not `handedness`, and creates the tracker. Errors name the file or the flag.
  Status MakeTracker(Handedness handedness, HandModel* model, std::unique_ptr<Tracker>* tracker) const;
  // The same model and the options MakeTracker creates the tracker with (for callers that
  // create their trackers themselves, e.g. one per hand).
  Status MakeOptions(Handedness handedness, HandModel* model, TrackerOptions* options) const;
};

}  // namespace gausshand::cli

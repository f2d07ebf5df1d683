#include "tracking_switches.h"

namespace gausshand::cli {

void TrackingSwitches::Add(CLI::App* sub) {
  sub->add_option("--finger-resets", finger_resets,
                  "on: per-finger hypotheses after the fusion (TrackerOptions::finger_resets); off: none")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  sub->add_option("--contact-interval", contact_interval,
                  "Whole-hand contact hypothesis every N-th frame (TrackerOptions::"
                  "contact_hypothesis_interval; 0 = off; default: the library's)");
  sub->add_option("--detection-reset", detection_reset,
                  "better: a reset by detection disagreement replaces the track only when it raises the "
                  "energy without E_smo (default); always: every declared loss resets the tracker")
      ->check(CLI::IsMember({"better", "always"}))
      ->capture_default_str();
  sub->add_option("--online-scale", online_scale,
                  "on: estimate the hand's size while tracking (TrackerOptions::online_scale); off: pin "
                  "the model's size (e.g. a model from fit-model)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  sub->add_option("--finger-lengths", finger_lengths,
                  "on: with the online scale, also estimate each finger's length "
                  "(OnlineScaleOptions::finger_lengths); off: the scale only")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  sub->add_option("--remove-planes", remove_planes,
                  "on: remove large planes (a table, a wall) before the hand is looked for "
                  "(TrackerOptions::plane_removal; default); off: keep them")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  sub->add_option("--hand-finding", hand_finding,
                  "on: the best-scoring depth blob is the hand, none when none looks like one "
                  "(docs/hand_finding.md); off: the nearest blob (SegmentationOptions::score_candidates)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
}

void TrackingSwitches::Apply(TrackerOptions* options) const {
  options->segmentation.score_candidates = hand_finding == "on";
  options->plane_removal.max_planes = remove_planes == "on" ? PlaneRemovalOptions().max_planes : 0;
  options->finger_resets = finger_resets == "on";
  options->online_scale.enabled = online_scale == "on";
  options->online_scale.finger_lengths = finger_lengths == "on";
  if (contact_interval >= 0) options->contact_hypothesis_interval = contact_interval;
  options->guidance.reset_only_when_better = detection_reset == "better";
}

}  // namespace gausshand::cli

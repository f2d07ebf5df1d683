#include "tracking_switches.h"

#include <vector>

#include "cli_common.h"

namespace gausshand::cli {
namespace {

// A switch between named choices: its flag, its value in TrackingSwitches, the choices
// (the first one sets the option true), the help, and what it sets.
struct Switch {
  const char* flag;
  std::string TrackingSwitches::*value;
  std::vector<std::string> choices;
  const char* help;
  void (*apply)(bool first_choice, TrackerOptions* options);
};

// In --help order; --contact-interval (a number) follows the first.
const std::vector<Switch>& Switches() {
  static const std::vector<Switch> switches = {
      {"--finger-resets", &TrackingSwitches::finger_resets, {"on", "off"},
       "on: per-finger hypotheses after the fusion (TrackerOptions::finger_resets); off: none",
       [](bool on, TrackerOptions* o) { o->finger_resets = on; }},
      {"--detection-reset", &TrackingSwitches::detection_reset, {"better", "always"},
       "better: a reset by detection disagreement replaces the track only when it raises the "
       "energy without E_smo (default); always: every declared loss resets the tracker",
       [](bool better, TrackerOptions* o) { o->guidance.reset_only_when_better = better; }},
      {"--online-scale", &TrackingSwitches::online_scale, {"on", "off"},
       "on: estimate the hand's size while tracking (TrackerOptions::online_scale); off: pin "
       "the model's size (e.g. a model from fit-model)",
       [](bool on, TrackerOptions* o) { o->online_scale.enabled = on; }},
      {"--finger-lengths", &TrackingSwitches::finger_lengths, {"on", "off"},
       "on: with the online scale, also estimate each finger's length "
       "(OnlineScaleOptions::finger_lengths); off: the scale only",
       [](bool on, TrackerOptions* o) { o->online_scale.finger_lengths = on; }},
      {"--remove-planes", &TrackingSwitches::remove_planes, {"on", "off"},
       "on: remove large planes (a table, a wall) before the hand is looked for "
       "(TrackerOptions::plane_removal; default); off: keep them",
       [](bool on, TrackerOptions* o) {
         o->plane_removal.max_planes = on ? PlaneRemovalOptions().max_planes : 0;
       }},
      {"--hand-finding", &TrackingSwitches::hand_finding, {"on", "off"},
       "on: the best-scoring depth blob is the hand, none when none looks like one "
       "(docs/hand_finding.md); off: the nearest blob (SegmentationOptions::score_candidates)",
       [](bool on, TrackerOptions* o) { o->segmentation.score_candidates = on; }},
  };
  return switches;
}

}  // namespace

void TrackingSwitches::Add(CLI::App* sub) {
  for (size_t i = 0; i < Switches().size(); ++i) {
    const Switch& s = Switches()[i];
    sub->add_option(s.flag, this->*s.value, s.help)
        ->check(CLI::IsMember(s.choices))
        ->capture_default_str();
    if (i == 0)
      sub->add_option("--contact-interval", contact_interval,
                      "Whole-hand contact hypothesis every N-th frame (TrackerOptions::"
                      "contact_hypothesis_interval; 0 = off; default: the library's)");
  }
}

void TrackingSwitches::Apply(TrackerOptions* options) const {
  for (const Switch& s : Switches()) s.apply(this->*s.value == s.choices.front(), options);
  if (contact_interval >= 0) options->contact_hypothesis_interval = contact_interval;
}

void TrackerFlags::Add(CLI::App* sub) {
  sub->add_option("--model", model, "Hand model file (default: the shipped models/hand_sog.json)");
  sub->add_option("--guidance", guidance,
                  "on: forest part labels and fingertip detections guide the tracker, start it "
                  "and recover it (default); off: tracking alone")
      ->capture_default_str();
  sub->add_option("--forest", forest, "Forest file (default: the shipped models/forest.bin)");
  sub->add_option("--guide-interval", guide_interval,
                  "While the track is confident, run the detection guide on every N-th frame only "
                  "(default: the library's, GuidanceOptions::confident_interval = 2; 1 = every frame)");
}

void TrackerFlags::AddTuning(CLI::App* sub) {
  switches.Add(sub);
  sub->add_option("--evaluations", max_evaluations,
                  "Energy evaluations per hypothesis and frame (default: TrackerOptions)");
}

Status TrackerFlags::MakeOptions(Handedness handedness, HandModel* hand_model, TrackerOptions* options) const {
  const std::string model_path = PathOrShipped(model, "hand_sog.json");
  GH_RETURN_IF_ERROR(LoadHandModel(model_path, hand_model));
  if (hand_model->skeleton.handedness != handedness) *hand_model = MirrorModel(*hand_model);
  if (guidance != "on" && guidance != "off")
    return Status::Error("--guidance must be on or off, not '" + guidance + "'");
  *options = TrackerOptions();
  if (max_evaluations > 0) options->optimizer.max_evaluations = max_evaluations;
  options->guidance.enabled = guidance == "on";
  options->guidance.forest_path = forest;
  if (guide_interval > 0) options->guidance.confident_interval = guide_interval;
  switches.Apply(options);
  if (!ParseTrackingViews(views, &options->views))
    return Status::Error("--views must be depth, color or all, not '" + views + "'");
  return Status::Ok();
}

Status TrackerFlags::MakeTracker(Handedness handedness, HandModel* hand_model,
                                 std::unique_ptr<Tracker>* tracker) const {
  TrackerOptions options;
  GH_RETURN_IF_ERROR(MakeOptions(handedness, hand_model, &options));
  return Tracker::Create(*hand_model, options, tracker).WithContext(PathOrShipped(model, "hand_sog.json"));
}

}  // namespace gausshand::cli

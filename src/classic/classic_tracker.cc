#include "gausshand/classic/classic_tracker.h"

namespace gausshand {
namespace {

// Rules in ClassicGestureNames() order: the group of each, and whether it holds for n
// fingers whose only (n == 1) finger is `single`.
const char* const kGroups[] = {"shape", "shape", "shape", "count", "count",
                               "count", "count", "count", "count"};

bool Holds(int gesture, int n, int single) {
  switch (gesture) {
    case 0:
      return n == 5;  // open
    case 1:
      return n == 0;  // fist
    case 2:
      return n == 1 && (single == 1 || single == kUnnamedFinger);  // point
    default:
      return n == gesture - 3;  // count_0..5
  }
}

}  // namespace

const std::vector<std::string>& ClassicGestureNames() {
  static const std::vector<std::string> names = {
      "open", "fist", "point", "count_0", "count_1", "count_2", "count_3", "count_4", "count_5"};
  return names;
}

bool ClassicTrackerOptions::IsValid(std::string* error) const {
  std::string e;
  if (!contour.IsValid(&e)) return Invalid(error, "contour: " + e);
  if (!filter.IsValid(&e)) return Invalid(error, "filter: " + e);
  return true;
}

Status ClassicTracker::Create(const ClassicTrackerOptions& options,
                              std::unique_ptr<ClassicTracker>* tracker) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("classic tracker options: " + error);
  tracker->reset(new ClassicTracker(options));
  return Status::Ok();
}

ClassicTracker::ClassicTracker(const ClassicTrackerOptions& options) : options_(options) {
  filters_.assign(ClassicGestureNames().size(), SpottingFilter(options_.filter));
}

ClassicTracker::~ClassicTracker() = default;

void ClassicTracker::Reset() {
  for (SpottingFilter& f : filters_) f.Reset();
}

Status ClassicTracker::Track(const Frame& frame, ClassicResult* result,
                             const Image<uint8_t>* region, int hand_id) {
  ContourHand hand;
  GH_RETURN_IF_ERROR(detector_.Detect(frame.depth, frame.depth_camera, options_.contour, &hand, region));
  Step(frame, std::move(hand), hand_id, result);
  return Status::Ok();
}

void ClassicTracker::Step(const Frame& frame, ContourHand hand, int hand_id, ClassicResult* result) {
  ClassicResult out;
  out.hand = std::move(hand);
  out.finger_count = static_cast<int>(out.hand.fingertips.size());
  const int single = out.finger_count == 1 ? out.hand.fingertips[0].finger : kUnnamedFinger;
  const int num = static_cast<int>(filters_.size());
  std::vector<bool> detected(num);
  std::vector<SpottingTransition> transitions(num);
  for (int g = 0; g < num; ++g) {
    detected[g] = out.hand.found && Holds(g, out.finger_count, single);
    transitions[g] = filters_[g].Push(detected[g]);
  }
  // A start ends the others of its group that are on (the first in order wins a tie).
  for (int g = 0; g < num; ++g) {
    if (transitions[g] != SpottingTransition::kStart) continue;
    for (int o = 0; o < num; ++o) {
      if (o == g || std::string(kGroups[o]) != kGroups[g] || !filters_[o].active()) continue;
      filters_[o].ForceEnd();
      transitions[o] = transitions[o] == SpottingTransition::kStart ? SpottingTransition::kNone
                                                                    : SpottingTransition::kEnd;
    }
  }
  const std::vector<std::string>& names = ClassicGestureNames();
  for (SpottingTransition kind : {SpottingTransition::kEnd, SpottingTransition::kStart}) {
    for (int g = 0; g < num; ++g) {
      if (transitions[g] != kind) continue;
      GestureEngineEvent e;
      e.type = kind == SpottingTransition::kEnd ? GestureEventType::kEnd : GestureEventType::kStart;
      e.name = names[g];
      e.hand = hand_id;
      e.frame = frame.index;
      e.time_s = frame.time_s;
      e.score = filters_[g].decision_value();
      out.events.push_back(e);
    }
  }
  for (int g = 0; g < num; ++g) {
    GestureState s;
    s.name = names[g];
    s.rule_score = detected[g] ? 1.0 : 0.0;
    s.detected = detected[g];
    s.filtered = filters_[g].value();
    s.spotting = filters_[g].decision_value();
    s.active = filters_[g].active();
    out.gestures.push_back(s);
  }
  *result = std::move(out);
}

}  // namespace gausshand

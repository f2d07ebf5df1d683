// GestureEngine: the gesture layer above the pose. Per frame it takes the joints of each
// tracked hand (camera frame, metres) and the frame time, and produces
//   - per hand and static gesture (rules.h): the rule's score, the raw detection, the FIR
//     integrator output y_t and the spotted state (spotting.h);
//   - events: "gesture_start" / "gesture_end" of static gestures (from the spotting
//     filter), "trajectory_gesture" (a $1 stroke traced by a chosen joint while a chosen
//     gesture was held, dollar.h) and "dynamic_gesture" (an HMM-recognized shape + motion
//     gesture, dynamic.h).
// Outputs are returned and also passed to registered callbacks (std::function), in the
// order: events of the frame one by one, then the frame. Hands are identified by the
// caller's id; a hand that is missing or untracked in a frame counts as "no detection".
//
// Trajectories: the stroke is the chosen joint's normalized image position (x / z, y / z;
// y down, as screen coordinates) over the frames where the trajectory gesture's rule held,
// from min(N, start window) frames before its spotted start (the window of the filter's
// start test) to its spotted end. It is recognized when it is long enough; the event
// carries the best template's $1 score.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/gestures/dollar.h"
#include "gausshand/gestures/dynamic.h"
#include "gausshand/gestures/features.h"
#include "gausshand/gestures/rules.h"
#include "gausshand/gestures/spotting.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

struct GestureEngineOptions {
  SpottingFilterOptions filter;
  // Rules with the same non-empty `group` (rules.h) are exclusive: when one starts, the
  // others of its group that are on end in the same frame (their end events come first).
  // false: every gesture is spotted on its own.
  bool exclusive_groups = true;
  // Trajectory gestures ($1); active when templates are set.
  int trajectory_joint = kIndexTip;
  std::string trajectory_gesture = "point";  // the static gesture held while tracing
  int min_trajectory_points = 10;
  double min_trajectory_length = 0.15;       // path length, normalized image units
  double min_trajectory_score = 0.7;         // $1 score needed for an event
  DollarOptions dollar;

  bool IsValid(std::string* error) const;
};

struct HandFrameInput {
  int id = 0;
  Handedness handedness = Handedness::kRight;
  bool tracked = true;
  HandJoints joints;
};

struct GestureState {
  std::string name;
  double rule_score = 0.0;  // EvaluateRule score of this frame, 0..1
  bool detected = false;    // the rule holds in this frame
  double filtered = 0.0;    // FIR integrator output y_t, 0..1
  // The statistic the spotting hysteresis compares (SpottingFilter::decision_value): the
  // start statistic while inactive, the end statistic while active; 0..1. This is the
  // "score" of a gesture in poses.jsonl.
  double spotting = 0.0;
  bool active = false;      // spotted state (hysteresis)
};

enum class GestureEventType { kStart, kEnd, kTrajectory, kDynamic };
// "gesture_start", "gesture_end", "trajectory_gesture", "dynamic_gesture".
const char* GestureEventTypeName(GestureEventType type);

struct GestureEngineEvent {
  GestureEventType type = GestureEventType::kStart;
  std::string name;
  int hand = 0;
  int frame = 0;
  double time_s = 0.0;
  // start/end: the spotting statistic in that frame (start: > on_threshold, end: <
  // off_threshold; 0 for an end forced by Finish); trajectory: the $1 score; dynamic: the
  // HMM score (DynamicRecognition::score).
  double score = 1.0;
};

struct HandGestureOutput {
  int id = 0;
  bool tracked = false;
  std::vector<GestureState> gestures;  // in rule order
  PoseFeatures features;               // valid when tracked
};

struct GestureFrameOutput {
  int frame = 0;
  double time_s = 0.0;
  std::vector<HandGestureOutput> hands;   // hands of the input, then absent known hands
  std::vector<GestureEngineEvent> events;
};

class GestureEngine {
 public:
  using EventCallback = std::function<void(const GestureEngineEvent&)>;
  using FrameCallback = std::function<void(const GestureFrameOutput&)>;

  // Precondition (checked): options valid; every rule's features are known.
  GestureEngine(const RuleSet& rules, const GestureEngineOptions& options);
  ~GestureEngine();
  GestureEngine(const GestureEngine&) = delete;
  GestureEngine& operator=(const GestureEngine&) = delete;

  // Enables trajectory gestures; fails on a degenerate template.
  Status SetTrajectoryTemplates(const std::vector<NamedStroke>& templates);
  // Enables dynamic gestures; fails when a shape is not a rule of this engine.
  Status SetDynamicModels(const DynamicGestureModelSet& models);

  void AddEventCallback(EventCallback callback);
  void AddFrameCallback(FrameCallback callback);

  // Processes one frame. Frames should come in time order.
  GestureFrameOutput ProcessFrame(int frame, double time_s, const std::vector<HandFrameInput>& hands);
  // Ends every open gesture (end events) and flushes dynamic segments, e.g. at the end of
  // a recording; returns the events (also passed to the callbacks).
  std::vector<GestureEngineEvent> Finish(int frame, double time_s);
  // Forgets all hands' state.
  void Reset();

  const RuleSet& rules() const { return rules_; }
  const GestureEngineOptions& options() const { return options_; }

 private:
  struct HandState;
  HandState& StateFor(int id, Handedness handedness);
  void Emit(const GestureEngineEvent& event, GestureFrameOutput* out);
  // ProcessFrame's steps: the spotting filters of one hand for this frame's rule scores
  // (empty: the hand is not seen), their events and states; the recognition of the
  // recorded stroke when its trajectory gesture ends.
  void StepFilters(HandState& st, int hand, const std::vector<RuleScore>& scores, int frame, double time_s,
                   HandGestureOutput* ho, GestureFrameOutput* out);
  void FinishTrace(HandState& st, int hand, int frame, double time_s, GestureFrameOutput* out);

  RuleSet rules_;
  GestureEngineOptions options_;
  int trajectory_rule_ = -1;
  std::unique_ptr<DollarRecognizer> dollar_;
  std::unique_ptr<DynamicGestureModelSet> dynamic_;
  std::map<int, std::unique_ptr<HandState>> hands_;
  std::vector<EventCallback> event_callbacks_;
  std::vector<FrameCallback> frame_callbacks_;
};

// The gesture model files an engine is built from. An empty path is the shipped default
// (models/gestures/rules.json, dollar_templates.json, robot_hmms.json; core/shipped_models.h);
// "none" as `templates` or `hmms` leaves trajectory or dynamic gestures out.
struct GestureModelFiles {
  std::string rules;
  std::string templates;
  std::string hmms;
};

// An engine with the rules of `files.rules`, the $1 templates (when
// options.trajectory_gesture is one of the rules) and the dynamic models: the gesture layer
// `gausshand track` and the Python bindings run over the tracked pose. Errors name the file;
// invalid options are an error here, not a check.
Status MakeGestureEngine(const GestureModelFiles& files, const GestureEngineOptions& options,
                         std::unique_ptr<GestureEngine>* engine);

}  // namespace gausshand

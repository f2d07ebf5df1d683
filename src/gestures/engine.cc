#include "gausshand/gestures/engine.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>

#include "gausshand/core/shipped_models.h"

namespace gausshand {

struct GestureEngine::HandState {
  Handedness handedness = Handedness::kRight;
  std::vector<SpottingFilter> filters;
  struct TracePoint {
    int frame;
    Eigen::Vector2d point;
    bool detected;
  };
  std::deque<TracePoint> trace;
  bool recording = false;
  int record_from_frame = 0;
  std::unique_ptr<DynamicGestureSpotter> spotter;
};

namespace {
constexpr size_t kMaxTraceFrames = 1200;

GestureEngineEvent MakeEvent(GestureEventType type, const std::string& name, int hand, int frame, double time_s,
                             double score) {
  GestureEngineEvent e;
  e.type = type;
  e.name = name;
  e.hand = hand;
  e.frame = frame;
  e.time_s = time_s;
  e.score = score;
  return e;
}

}  // namespace

const char* GestureEventTypeName(GestureEventType type) {
  switch (type) {
    case GestureEventType::kStart: return "gesture_start";
    case GestureEventType::kEnd: return "gesture_end";
    case GestureEventType::kTrajectory: return "trajectory_gesture";
    case GestureEventType::kDynamic: return "dynamic_gesture";
  }
  return "?";
}

bool GestureEngineOptions::IsValid(std::string* error) const {
  if (!filter.IsValid(error)) return false;
  if (trajectory_joint < 0 || trajectory_joint >= kNumJoints)
    return Invalid(error, "trajectory_joint must be an OpenXR joint index 0..25");
  if (min_trajectory_points < 2) return Invalid(error, "min_trajectory_points must be >= 2");
  if (!(min_trajectory_length >= 0)) return Invalid(error, "min_trajectory_length must be >= 0");
  if (!std::isfinite(min_trajectory_score))
    return Invalid(error, "min_trajectory_score must be finite");
  return dollar.IsValid(error);
}

GestureEngine::GestureEngine(const RuleSet& rules, const GestureEngineOptions& options)
    : rules_(rules), options_(options) {
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
  const Status s = ResolveRules(&rules_);
  GH_CHECK(s.ok(), s.message());
  GH_CHECK(rules_.feature_options.IsValid(&error), error);
  trajectory_rule_ = rules_.Find(options_.trajectory_gesture);
}

GestureEngine::~GestureEngine() = default;

Status GestureEngine::SetTrajectoryTemplates(const std::vector<NamedStroke>& templates) {
  if (trajectory_rule_ < 0)
    return Status::Error("trajectory gesture '" + options_.trajectory_gesture +
                         "' is not one of the rules");
  auto recognizer = std::make_unique<DollarRecognizer>(options_.dollar);
  for (const NamedStroke& t : templates) GH_RETURN_IF_ERROR(recognizer->AddTemplate(t.name, t.points));
  dollar_ = std::move(recognizer);
  return Status::Ok();
}

Status GestureEngine::SetDynamicModels(const DynamicGestureModelSet& models) {
  std::string error;
  if (!models.symbols.IsValid(&error) || !models.spotting.IsValid(&error))
    return Status::Error("dynamic models: " + error);
  for (const auto& s : models.symbols.shapes)
    if (rules_.Find(s) < 0)
      return Status::Error("dynamic models: shape '" + s + "' is not one of the rules");
  if (models.models.empty() || models.models.size() != models.names.size())
    return Status::Error("dynamic models: no models");
  dynamic_ = std::make_unique<DynamicGestureModelSet>(models);
  for (auto& [id, state] : hands_)
    state->spotter = std::make_unique<DynamicGestureSpotter>(dynamic_->symbols, dynamic_->spotting);
  return Status::Ok();
}

void GestureEngine::AddEventCallback(EventCallback callback) {
  event_callbacks_.push_back(std::move(callback));
}
void GestureEngine::AddFrameCallback(FrameCallback callback) {
  frame_callbacks_.push_back(std::move(callback));
}

void GestureEngine::Reset() { hands_.clear(); }

GestureEngine::HandState& GestureEngine::StateFor(int id, Handedness handedness) {
  auto it = hands_.find(id);
  if (it == hands_.end()) {
    auto state = std::make_unique<HandState>();
    for (size_t g = 0; g < rules_.gestures.size(); ++g) state->filters.emplace_back(options_.filter);
    if (dynamic_)
      state->spotter = std::make_unique<DynamicGestureSpotter>(dynamic_->symbols, dynamic_->spotting);
    it = hands_.emplace(id, std::move(state)).first;
  }
  it->second->handedness = handedness;
  return *it->second;
}

void GestureEngine::Emit(const GestureEngineEvent& event, GestureFrameOutput* out) {
  out->events.push_back(event);
  for (const auto& cb : event_callbacks_) cb(event);
}

// Recognizes the recorded stroke of a hand whose trajectory gesture just ended.
void GestureEngine::FinishTrace(HandState& st, int hand, int frame, double time_s, GestureFrameOutput* out) {
  st.recording = false;
  Stroke stroke;
  for (const auto& p : st.trace)
    if (p.frame >= st.record_from_frame && p.detected) stroke.push_back(p.point);
  double length = 0.0;
  for (size_t i = 1; i < stroke.size(); ++i) length += (stroke[i] - stroke[i - 1]).norm();
  if (static_cast<int>(stroke.size()) < options_.min_trajectory_points || length < options_.min_trajectory_length)
    return;
  const DollarResult r = dollar_->Recognize(stroke);
  if (!r.name.empty() && r.score >= options_.min_trajectory_score)
    Emit(MakeEvent(GestureEventType::kTrajectory, r.name, hand, frame, time_s, r.score), out);
}

void GestureEngine::StepFilters(HandState& st, int hand, const std::vector<RuleScore>& scores, int frame,
                                double time_s, HandGestureOutput* ho, GestureFrameOutput* out) {
  const int num_rules = static_cast<int>(rules_.gestures.size());
  // The start test's window: the stroke is recorded from this many frames before a start.
  const int start_latency_frames =
      options_.filter.start_window == 0
          ? options_.filter.order
          : std::min(options_.filter.order, options_.filter.start_window);
  std::vector<SpottingTransition> transitions(num_rules);
  for (int g = 0; g < num_rules; ++g) {
    const bool detected = g < static_cast<int>(scores.size()) && scores[g].active;
    transitions[g] = st.filters[g].Push(detected);
  }
  if (options_.exclusive_groups) {
    // A start ends the other gestures of its group that are on (when two of a group
    // start in the same frame, the first in rule order wins).
    for (int g = 0; g < num_rules; ++g) {
      if (transitions[g] != SpottingTransition::kStart || rules_.gestures[g].group.empty())
        continue;
      for (int o = 0; o < num_rules; ++o) {
        if (o == g || rules_.gestures[o].group != rules_.gestures[g].group ||
            !st.filters[o].active())
          continue;
        st.filters[o].ForceEnd();
        transitions[o] = transitions[o] == SpottingTransition::kStart ? SpottingTransition::kNone
                                                                     : SpottingTransition::kEnd;
      }
    }
  }
  // Ends first, so that a frame reads "end A, start B".
  for (int g = 0; g < num_rules; ++g) {
    if (transitions[g] != SpottingTransition::kEnd) continue;
    if (g == trajectory_rule_ && dollar_ && st.recording) FinishTrace(st, hand, frame, time_s, out);
    Emit(MakeEvent(GestureEventType::kEnd, rules_.gestures[g].name, hand, frame, time_s,
                   st.filters[g].decision_value()),
         out);
  }
  for (int g = 0; g < num_rules; ++g) {
    const bool detected = g < static_cast<int>(scores.size()) && scores[g].active;
    const SpottingTransition tr = transitions[g];
    GestureState gs;
    gs.name = rules_.gestures[g].name;
    gs.rule_score = g < static_cast<int>(scores.size()) ? scores[g].score : 0.0;
    gs.detected = detected;
    gs.filtered = st.filters[g].value();
    gs.spotting = st.filters[g].decision_value();
    gs.active = st.filters[g].active();
    ho->gestures.push_back(gs);
    if (tr == SpottingTransition::kStart) {
      Emit(MakeEvent(GestureEventType::kStart, gs.name, hand, frame, time_s, gs.spotting), out);
      if (g == trajectory_rule_ && dollar_) {
        st.recording = true;
        st.record_from_frame = frame - start_latency_frames;
      }
    }
  }
  if (!st.recording) {
    while (static_cast<int>(st.trace.size()) > options_.filter.order) st.trace.pop_front();
  } else {
    while (st.trace.size() > kMaxTraceFrames) st.trace.pop_front();
  }
}

GestureFrameOutput GestureEngine::ProcessFrame(int frame, double time_s,
                                               const std::vector<HandFrameInput>& hands) {
  GestureFrameOutput out;
  out.frame = frame;
  out.time_s = time_s;
  std::set<int> seen;
  for (const HandFrameInput& in : hands) {
    if (!seen.insert(in.id).second) continue;  // a duplicate id: first one wins
    HandState& st = StateFor(in.id, in.handedness);
    HandGestureOutput ho;
    ho.id = in.id;
    std::vector<RuleScore> scores;
    if (in.tracked &&
        ComputePoseFeatures(in.joints, in.handedness, rules_.feature_options, &ho.features).ok()) {
      ho.tracked = true;
      scores = EvaluateRules(rules_, ho.features);
    }
    if (ho.tracked && dollar_ && trajectory_rule_ >= 0) {
      const Eigen::Vector3d& p = in.joints.positions[options_.trajectory_joint];
      if (p.z() > 1e-6) {
        st.trace.push_back({frame, Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()),
                            scores[trajectory_rule_].active});
      }
    }
    StepFilters(st, in.id, scores, frame, time_s, &ho, &out);
    if (ho.tracked && dynamic_ && st.spotter) {
      const int shape = ShapeIndex(dynamic_->symbols, rules_, scores);
      DynamicSegment seg;
      if (st.spotter->Push(frame, time_s, shape, PalmCentroid(in.joints), &seg)) {
        const DynamicRecognition r = ClassifyDynamicSegment(*dynamic_, seg.symbols);
        if (r.accepted) Emit(MakeEvent(GestureEventType::kDynamic, r.name, in.id, frame, time_s, r.score), &out);
      }
    }
    out.hands.push_back(std::move(ho));
  }
  for (auto& [id, st] : hands_) {
    if (seen.count(id)) continue;
    HandGestureOutput ho;
    ho.id = id;
    StepFilters(*st, id, {}, frame, time_s, &ho, &out);
    out.hands.push_back(std::move(ho));
  }
  for (const auto& cb : frame_callbacks_) cb(out);
  return out;
}

std::vector<GestureEngineEvent> GestureEngine::Finish(int frame, double time_s) {
  GestureFrameOutput out;
  out.frame = frame;
  out.time_s = time_s;
  for (auto& [id, st] : hands_) {
    for (size_t g = 0; g < st->filters.size(); ++g) {
      if (!st->filters[g].active()) continue;
      if (static_cast<int>(g) == trajectory_rule_ && dollar_ && st->recording) FinishTrace(*st, id, frame, time_s, &out);
      Emit(MakeEvent(GestureEventType::kEnd, rules_.gestures[g].name, id, frame, time_s, 0.0), &out);
      st->filters[g].Reset();
    }
    if (dynamic_ && st->spotter) {
      DynamicSegment seg;
      if (st->spotter->Flush(&seg)) {
        const DynamicRecognition r = ClassifyDynamicSegment(*dynamic_, seg.symbols);
        if (r.accepted) Emit(MakeEvent(GestureEventType::kDynamic, r.name, id, frame, time_s, r.score), &out);
      }
    }
  }
  return out.events;
}

namespace {
std::string PathOrShipped(const std::string& path, const std::string& file) {
  return path.empty() ? ShippedModelPath(file) : path;
}
}  // namespace

Status MakeGestureEngine(const GestureModelFiles& files, const GestureEngineOptions& options,
                         std::unique_ptr<GestureEngine>* engine) {
  RuleSet rules;
  const std::string rules_path = PathOrShipped(files.rules, "gestures/rules.json");
  GH_RETURN_IF_ERROR(LoadRules(rules_path, &rules));
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("gesture options: " + error);
  auto e = std::make_unique<GestureEngine>(rules, options);
  if (files.templates != "none") {
    const std::string path = PathOrShipped(files.templates, "gestures/dollar_templates.json");
    std::vector<NamedStroke> templates;
    GH_RETURN_IF_ERROR(LoadDollarTemplates(path, &templates));
    if (rules.Find(options.trajectory_gesture) >= 0)
      GH_RETURN_IF_ERROR(e->SetTrajectoryTemplates(templates).WithContext(path));
  }
  if (files.hmms != "none") {
    const std::string path = PathOrShipped(files.hmms, "gestures/robot_hmms.json");
    DynamicGestureModelSet models;
    GH_RETURN_IF_ERROR(LoadDynamicModels(path, &models));
    GH_RETURN_IF_ERROR(e->SetDynamicModels(models).WithContext(path));
  }
  *engine = std::move(e);
  return Status::Ok();
}

}  // namespace gausshand

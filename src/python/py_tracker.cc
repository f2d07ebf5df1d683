// TrackerOptions, Tracker and TrackResult of the Python module (docs/python.md, "Tracking").
// The Python Tracker is the C++ Tracker plus the gesture engine over its pose, as
// `gausshand track` runs them: its results are the poses.jsonl records that command writes.
#include <mutex>

#include <pybind11/stl.h>

#include "bindings.h"
#include "gausshand/core/shipped_models.h"
#include "gausshand/gestures/engine.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/tracker/tracker.h"
#include "py_util.h"

namespace gausshand::python {
namespace {

// A poses.jsonl record (world frame) and what the tracker said about the frame.
struct TrackResultRecord : PoseRecord {
  bool tracked = false;
  bool hand_found = false;
  std::string message;
  double confidence = 0.0;
  double hand_scale = 1.0;
  Camera camera;
};

// Sets the fields of `object` (a bound options struct) named by `kwargs`; TypeError for a
// name it does not have.
void SetFields(py::object object, const py::kwargs& kwargs, const char* type) {
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    if (name.rfind("_", 0) == 0 || !py::hasattr(object, name.c_str()))
      throw py::type_error(std::string(type) + " has no field '" + name + "'");
    object.attr(name.c_str()) = value;
  }
}

std::string OptionalPath(const py::object& path, const char* what) {
  if (path.is_none()) return "";
  const std::string p = PathString(path);
  if (p != "none") RequireExists(p, what);
  return p;
}

class PyTracker {
 public:
  PyTracker(const py::object& model, const py::object& forest, const py::object& options,
            const py::object& handedness, bool gestures, const py::object& gesture_rules,
            const py::object& gesture_templates, const py::object& gesture_hmms, const py::kwargs& kwargs) {
    TrackerOptions o;
    if (!options.is_none()) {
      if (!py::isinstance<TrackerOptions>(options)) throw py::type_error("options: must be a gausshand.TrackerOptions");
      o = options.cast<TrackerOptions>();
    }
    SetFields(py::cast(&o, py::return_value_policy::reference), kwargs, "TrackerOptions");
    if (!forest.is_none()) {
      o.guidance.forest_path = PathString(forest);
      RequireExists(o.guidance.forest_path, "forest file");
    }
    std::string error;
    if (!o.IsValid(&error)) throw py::value_error("TrackerOptions: " + error);

    model_path_ = model.is_none() ? ShippedModelPath("hand_sog.json") : PathString(model);
    RequireExists(model_path_, "hand model file");
    GestureModelFiles files;
    files.rules = OptionalPath(gesture_rules, "gesture rules file");
    files.templates = OptionalPath(gesture_templates, "$1 templates file");
    files.hmms = OptionalPath(gesture_hmms, "gesture HMM file");
    std::string hand;
    if (!handedness.is_none()) {
      hand = handedness.cast<std::string>();
      if (hand != "right" && hand != "left")
        throw py::value_error("handedness: must be \"right\" or \"left\", not \"" + hand + "\"");
    }

    Status status;
    {
      // Loading the model, the forest and the gesture files takes a while: other Python
      // threads run meanwhile.
      py::gil_scoped_release release;
      status = LoadHandModel(model_path_, &model_);
      if (status.ok() && !hand.empty() && hand != HandednessName(model_.skeleton.handedness))
        model_ = MirrorModel(model_);
      if (status.ok()) status = Tracker::Create(model_, o, &tracker_).WithContext(model_path_);
      if (status.ok() && gestures) status = MakeGestureEngine(files, GestureEngineOptions(), &gestures_);
    }
    ThrowIfError(status);
  }

  // Tracks `frame` (GIL released; one call at a time per tracker) and runs the gestures
  // over the pose. ValueError for a bad frame, which changes no state.
  TrackResultRecord Track(const Frame& frame) {
    TrackResultRecord out;
    Status status;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      const TrackResult r = tracker_->Track(frame);
      status = r.status;
      if (status.ok()) {
        out = RecordOf(frame, r);
        ++frames_;
      }
    }
    ThrowIfError(status);
    return out;
  }

  TrackResultRecord TrackArrays(const py::object& depth, const py::object& intrinsics, const py::object& depth_unit,
                                const py::object& index, const py::object& time) {
    const int i = index.is_none() ? frames_ : index.cast<int>();
    const double t = time.is_none() ? i / 30.0 : time.cast<double>();
    const Frame frame = FrameFromArrays(depth, intrinsics, depth_unit.is_none() ? 0.0 : depth_unit.cast<double>(), i, t);
    return Track(frame);
  }

  void Reset() {
    std::lock_guard<std::mutex> lock(mutex_);
    tracker_->Reset();
    if (gestures_) gestures_->Reset();
  }
  void ResetShape() {
    std::lock_guard<std::mutex> lock(mutex_);
    tracker_->ResetShape();
  }
  void Initialize(const py::object& dofs) {
    const Dofs d = DofsFromArray(dofs, "dofs");
    std::lock_guard<std::mutex> lock(mutex_);
    ThrowIfError(tracker_->Initialize(d));
  }
  py::list Finish(const py::object& index, const py::object& time) {
    py::list events;
    if (!gestures_) return events;
    std::lock_guard<std::mutex> lock(mutex_);
    const int i = index.is_none() ? frames_ : index.cast<int>();
    const double t = time.is_none() ? i / 30.0 : time.cast<double>();
    PoseRecord record;
    record.frame = i;
    record.time_s = t;
    AddEvents(gestures_->Finish(i, t), &record);
    return EventsList(record);
  }

  bool has_pose() const { return tracker_->has_pose(); }
  double hand_scale() const { return tracker_->hand_scale(); }
  std::array<double, kNumFingers> finger_lengths() const { return tracker_->finger_lengths(); }
  TrackerOptions options() const { return tracker_->options(); }
  const std::string& model_path() const { return model_path_; }
  std::string handedness() const { return HandednessName(model_.skeleton.handedness); }
  bool gestures_enabled() const { return gestures_ != nullptr; }
  std::vector<std::string> gesture_names() const {
    std::vector<std::string> names;
    if (gestures_)
      for (const GestureRule& r : gestures_->rules().gestures) names.push_back(r.name);
    return names;
  }

 private:
  static void AddEvents(const std::vector<GestureEngineEvent>& events, PoseRecord* record) {
    for (const GestureEngineEvent& e : events)
      record->events.push_back({GestureEventTypeName(e.type), e.name, e.hand, e.score});
  }

  // The poses.jsonl record of `gausshand track` (tools/gausshand/cmd_track.cc) for this
  // frame, gestures included; the engine sees the hand in the depth camera's frame.
  TrackResultRecord RecordOf(const Frame& frame, const TrackResult& r) {
    TrackResultRecord out{{frame.index, frame.time_s, {}, {}, StageTimingToMap(r.timing_ms)},
                          r.tracked, r.hand_found, r.message, r.confidence, r.hand_scale, frame.depth_camera};
    std::vector<HandFrameInput> inputs;
    if (r.hand_found) {
      TrackedHand& hand = out.hands.emplace_back();
      hand.handedness = HandednessName(model_.skeleton.handedness);
      hand.tracked = r.tracked;
      hand.confidence = r.confidence;
      hand.confidence_cues = ConfidenceCuesToMap(r.confidence_cues);
      SetTrackedPose(r.dofs, r.joints, frame.depth_camera, &hand);
      HandFrameInput& in = inputs.emplace_back();
      in.handedness = model_.skeleton.handedness;
      in.tracked = r.tracked;
      in.joints = r.joints;
      for (Eigen::Quaterniond& q : in.joints.orientations) q.normalize();  // as poses.jsonl holds them
    }
    if (!gestures_) return out;
    const GestureFrameOutput g = gestures_->ProcessFrame(frame.index, frame.time_s, inputs);
    for (const HandGestureOutput& h : g.hands) {
      if (out.hands.empty() || h.id != out.hands[0].id) continue;
      for (const GestureState& s : h.gestures) out.hands[0].gestures.push_back({s.name, s.spotting, s.active});
    }
    AddEvents(g.events, &out);
    return out;
  }

  std::mutex mutex_;
  std::string model_path_;
  HandModel model_;
  std::unique_ptr<Tracker> tracker_;
  std::unique_ptr<GestureEngine> gestures_;
  int frames_ = 0;
};

template <typename T>
void AddKwargsInit(py::class_<T>& c, const char* type) {
  c.def(py::init([type](const py::kwargs& kwargs) {
    T value;
    SetFields(py::cast(&value, py::return_value_policy::reference), kwargs, type);
    return value;
  }));
}

void BindOptions(py::module_& m) {
  py::class_<OptimizerOptions> optimizer(m, "OptimizerOptions", "The per-frame solver (optimizer/optimizer.h).");
  AddKwargsInit(optimizer, "OptimizerOptions");
  optimizer.def_readwrite("max_evaluations", &OptimizerOptions::max_evaluations)
      .def_readwrite("initial_motion_m", &OptimizerOptions::initial_motion_m)
      .def_readwrite("max_motion_m", &OptimizerOptions::max_motion_m)
      .def_readwrite("min_motion_m", &OptimizerOptions::min_motion_m)
      .def_readwrite("motion_increase", &OptimizerOptions::motion_increase)
      .def_readwrite("motion_decrease", &OptimizerOptions::motion_decrease)
      .def_readwrite("lbfgs_memory", &OptimizerOptions::lbfgs_memory)
      .def_readwrite("clamp_to_limits", &OptimizerOptions::clamp_to_limits);

  py::class_<GuidanceOptions> guidance(m, "GuidanceOptions",
                                       "Detection guidance (tracker/guidance.h); region, classify, detection "
                                       "and fit options are not bound.");
  AddKwargsInit(guidance, "GuidanceOptions");
  guidance.def_readwrite("enabled", &GuidanceOptions::enabled)
      .def_readwrite("forest_path", &GuidanceOptions::forest_path)
      .def_readwrite("part_probabilities", &GuidanceOptions::part_probabilities)
      .def_readwrite("hypothesis", &GuidanceOptions::hypothesis)
      .def_readwrite("min_fingertips", &GuidanceOptions::min_fingertips)
      .def_readwrite("max_fit_rms_m", &GuidanceOptions::max_fit_rms_m)
      .def_readwrite("max_hypotheses", &GuidanceOptions::max_hypotheses)
      .def_readwrite("loss_disagreement_m", &GuidanceOptions::loss_disagreement_m)
      .def_readwrite("loss_frames", &GuidanceOptions::loss_frames)
      .def_readwrite("reset_only_when_better", &GuidanceOptions::reset_only_when_better)
      .def_readwrite("confident_interval", &GuidanceOptions::confident_interval)
      .def_readwrite("confident_confidence", &GuidanceOptions::confident_confidence)
      .def_readwrite("fit_only_when_doubtful", &GuidanceOptions::fit_only_when_doubtful);

  py::class_<OnlineScaleOptions> scale(m, "OnlineScaleOptions", "The hand's size estimated online (tracker/tracker.h).");
  AddKwargsInit(scale, "OnlineScaleOptions");
  scale.def_readwrite("enabled", &OnlineScaleOptions::enabled)
      .def_readwrite("interval", &OnlineScaleOptions::interval)
      .def_readwrite("min_confidence", &OnlineScaleOptions::min_confidence)
      .def_readwrite("step", &OnlineScaleOptions::step)
      .def_readwrite("min_scale", &OnlineScaleOptions::min_scale)
      .def_readwrite("max_scale", &OnlineScaleOptions::max_scale)
      .def_readwrite("finger_lengths", &OnlineScaleOptions::finger_lengths)
      .def_readwrite("min_finger", &OnlineScaleOptions::min_finger)
      .def_readwrite("max_finger", &OnlineScaleOptions::max_finger);

  py::class_<TrackerOptions> options(m, "TrackerOptions",
                                     "Options of the tracker (tracker/tracker.h), with the documented defaults; "
                                     "TrackerOptions(field=value, ...) sets fields. Nested: optimizer, guidance, "
                                     "online_scale (objects), max_planes and score_candidates (plane removal and "
                                     "hand finding switches).");
  AddKwargsInit(options, "TrackerOptions");
  options.def_readwrite("optimizer", &TrackerOptions::optimizer)
      .def_readwrite("guidance", &TrackerOptions::guidance)
      .def_readwrite("online_scale", &TrackerOptions::online_scale)
      .def_readwrite("constant_velocity_hypothesis", &TrackerOptions::constant_velocity_hypothesis)
      .def_readwrite("wrist_hint_from_pose", &TrackerOptions::wrist_hint_from_pose)
      .def_readwrite("search_window_margin_px", &TrackerOptions::search_window_margin_px)
      .def_readwrite("max_optimized_hypotheses", &TrackerOptions::max_optimized_hypotheses)
      .def_readwrite("max_optimized_start_hypotheses", &TrackerOptions::max_optimized_start_hypotheses)
      .def_readwrite("finger_resets", &TrackerOptions::finger_resets)
      .def_readwrite("finger_reset_interval", &TrackerOptions::finger_reset_interval)
      .def_readwrite("num_threads", &TrackerOptions::num_threads)
      .def_readwrite("finger_hypotheses_from_guidance", &TrackerOptions::finger_hypotheses_from_guidance)
      .def_readwrite("finger_extra_candidates", &TrackerOptions::finger_extra_candidates)
      .def_readwrite("finger_refinements", &TrackerOptions::finger_refinements)
      .def_readwrite("finger_reset_evaluations", &TrackerOptions::finger_reset_evaluations)
      .def_readwrite("finger_min_gain", &TrackerOptions::finger_min_gain)
      .def_readwrite("finger_max_deficit", &TrackerOptions::finger_max_deficit)
      .def_readwrite("contact_hypothesis_interval", &TrackerOptions::contact_hypothesis_interval)
      .def_readwrite("confidence_low", &TrackerOptions::confidence_low)
      .def_readwrite("confidence_high", &TrackerOptions::confidence_high)
      .def_readwrite("lost_confidence", &TrackerOptions::lost_confidence)
      .def_readwrite("max_lost_frames", &TrackerOptions::max_lost_frames)
      .def_readwrite("max_working_width", &TrackerOptions::max_working_width)
      .def_property(
          "max_planes", [](const TrackerOptions& o) { return o.plane_removal.max_planes; },
          [](TrackerOptions& o, int n) { o.plane_removal.max_planes = n; })
      .def_property(
          "score_candidates", [](const TrackerOptions& o) { return o.segmentation.score_candidates; },
          [](TrackerOptions& o, bool on) { o.segmentation.score_candidates = on; })
      .def("is_valid", [](const TrackerOptions& o) {
        std::string error;
        return py::make_tuple(o.IsValid(&error), error);
      }, "(ok, message) of the options' check.");
}

void BindTrackerClass(py::module_& m) {
  py::class_<TrackResultRecord, PoseRecord>(
      m, "TrackResult",
      "Tracker.track's result: a PoseRecord (hands, events, timing_ms, as poses.jsonl) plus tracked, "
      "hand_found, message, confidence, hand_scale and the frame's camera.")
      .def_readonly("tracked", &TrackResultRecord::tracked)
      .def_readonly("hand_found", &TrackResultRecord::hand_found)
      .def_readonly("message", &TrackResultRecord::message)
      .def_readonly("confidence", &TrackResultRecord::confidence)
      .def_readonly("hand_scale", &TrackResultRecord::hand_scale)
      .def_readonly("camera", &TrackResultRecord::camera)
      .def("__repr__", [](const TrackResultRecord& r) {
        char text[200];
        std::snprintf(text, sizeof(text), "TrackResult(frame=%d, tracked=%s, confidence=%.3f, %zu hands, %zu events)",
                      r.frame, r.tracked ? "True" : "False", r.confidence, r.hands.size(), r.events.size());
        return std::string(text);
      });

  py::class_<PyTracker>(m, "Tracker",
                        "The hand tracker (tracker/tracker.h) with the gesture engine over its pose, as `gausshand "
                        "track` runs them. Not for concurrent use from several threads (calls are serialized); "
                        "separate trackers run in parallel, track() releases the GIL.")
      .def(py::init<const py::object&, const py::object&, const py::object&, const py::object&, bool,
                    const py::object&, const py::object&, const py::object&, const py::kwargs&>(),
           py::kw_only(), py::arg("model") = py::none(), py::arg("forest") = py::none(),
           py::arg("options") = py::none(), py::arg("handedness") = py::none(), py::arg("gestures") = true,
           py::arg("gesture_rules") = py::none(), py::arg("gesture_templates") = py::none(),
           py::arg("gesture_hmms") = py::none(),
           "Tracker(model=None, forest=None, options=None, handedness=None, gestures=True, gesture_rules=None, "
           "gesture_templates=None, gesture_hmms=None, **TrackerOptions fields): None = the shipped model "
           "(models/hand_sog.json), forest and gesture files; handedness mirrors the model to that hand.")
      .def("track", &PyTracker::Track, py::arg("frame"), "Tracks a Frame (e.g. seq[i]); returns a TrackResult.")
      .def("track", &PyTracker::TrackArrays, py::arg("depth"), py::arg("intrinsics"), py::kw_only(),
           py::arg("depth_unit") = py::none(), py::arg("index") = py::none(), py::arg("time") = py::none(),
           "Tracks a NumPy depth image: uint16 in depth units (depth_unit metres each; default the camera's "
           "depth_unit_m, 0.001 = mm) or float32 metres; intrinsics a Camera or a dict/object with fx, fy, cx, "
           "cy. index defaults to the number of frames tracked so far, time to index / 30 s.")
      .def("reset", &PyTracker::Reset, "Forgets the pose history and the gestures' state (the hand size stays).")
      .def("reset_shape", &PyTracker::ResetShape, "Forgets the estimated hand size.")
      .def("initialize", &PyTracker::Initialize, py::arg("dofs"),
           "Sets the current pose (26 DOFs, depth camera frame); the next frame starts from it.")
      .def("finish", &PyTracker::Finish, py::kw_only(), py::arg("index") = py::none(), py::arg("time") = py::none(),
           "Ends every open gesture (e.g. at the end of a recording); returns the events.")
      .def_property_readonly("has_pose", &PyTracker::has_pose)
      .def_property_readonly("hand_scale", &PyTracker::hand_scale)
      .def_property_readonly("finger_lengths", &PyTracker::finger_lengths)
      .def_property_readonly("options", &PyTracker::options)
      .def_property_readonly("model_path", &PyTracker::model_path)
      .def_property_readonly("handedness", &PyTracker::handedness)
      .def_property_readonly("gestures_enabled", &PyTracker::gestures_enabled)
      .def_property_readonly("gesture_names", &PyTracker::gesture_names);
}

}  // namespace

void BindTracker(py::module_& m) {
  BindOptions(m);
  BindTrackerClass(m);
}

}  // namespace gausshand::python

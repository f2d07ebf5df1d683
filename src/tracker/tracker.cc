// Tracker: the public methods and the per-frame step (the stages in order; each stage is a
// function of Tracker::Impl, tracker_impl.h).
#include "gausshand/tracker/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <vector>

#include "gausshand/core/shipped_models.h"
#include "gausshand/projection/projection.h"
#include "tracker_impl.h"

namespace gausshand {

double tracker_internal::ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

using tracker_internal::EmptyResult;
using tracker_internal::MsSince;
using tracker_internal::ThreadCpuMs;

TrackResult tracker_internal::EmptyResult() {
  TrackResult r;
  r.fingertips.fill(Eigen::Vector3d::Zero());
  r.joints.positions.fill(Eigen::Vector3d::Zero());
  r.joints.orientations.fill(Eigen::Quaterniond::Identity());
  return r;
}

namespace {

// ReduceToWorkingResolution of a frame that has passed Frame::Validate (Track validates
// every input once; a second pass over the pixels costs as much as the reduction).
Status ReduceValidFrame(const Frame& frame, const TrackerOptions& options, Frame* working, bool* reduced) {
  GH_CHECK(working != nullptr && reduced != nullptr && working != &frame, "working frame output");
  *reduced = false;
  const int factor = DownsampleFactor(frame.depth.width, options.max_working_width);
  // A frame that has been through plane removal already (a working frame given back)
  // carries removed_by_planes at its depth's size: not again.
  const bool planes_done = !frame.removed_by_planes.empty() && frame.removed_by_planes.width == frame.depth.width &&
                           frame.removed_by_planes.height == frame.depth.height;
  const bool remove_planes = options.plane_removal.max_planes > 0 && !(factor <= 1 && planes_done);
  if (factor <= 1 && !remove_planes) return Status::Ok();
  working->index = frame.index;
  working->time_s = frame.time_s;
  working->color_views.clear();
  if (factor > 1) {
    GH_RETURN_IF_ERROR(DownsampleDepth(frame.depth, frame.depth_camera, factor, options.downsample,
                                       &working->depth, &working->depth_camera));
    working->removed_by_planes = DepthImage();
  } else {
    working->depth = frame.depth;
    working->depth_camera = frame.depth_camera;
    working->removed_by_planes = frame.removed_by_planes;
  }
  if (remove_planes)
    RemoveLargePlanes(working->depth_camera, options.plane_removal, &working->depth, &working->removed_by_planes);
  *reduced = true;
  return Status::Ok();
}

}  // namespace

bool TrackerOptions::IsValid(std::string* error) const {
  if (!color.IsValid(error) || !segmentation.IsValid(error) || !quadtree.IsValid(error) || !energy.IsValid(error) ||
      !optimizer.IsValid(error) || !guidance.IsValid(error) || !online_scale.IsValid(error) ||
      !plane_removal.IsValid(error))
    return false;
  auto fail = [&](const char* m) { return Invalid(error, std::string("tracker options: ") + m); };
  if (!(confidence_low >= 0 && confidence_high > confidence_low && confidence_high <= 1))
    return fail("need 0 <= confidence_low < confidence_high <= 1");
  if (!confidence.IsValid(error)) return false;
  if (!(lost_confidence >= 0 && lost_confidence <= 1)) return fail("lost_confidence must be in [0, 1]");
  if (max_lost_frames < 0) return fail("max_lost_frames must be >= 0");
  if (max_optimized_hypotheses < 1) return fail("max_optimized_hypotheses must be >= 1");
  if (max_optimized_start_hypotheses < 1) return fail("max_optimized_start_hypotheses must be >= 1");
  if (!(search_window_margin_px >= 0)) return fail("search_window_margin_px must be >= 0");
  if (finger_reset_evaluations < 1) return fail("finger_reset_evaluations must be >= 1");
  if (finger_reset_interval < 1) return fail("finger_reset_interval must be >= 1");
  if (num_threads < 1 || num_threads > 64) return fail("num_threads must be in [1, 64]");
  if (finger_refinements < 1) return fail("finger_refinements must be >= 1");
  if (!(finger_max_deficit >= 0 && std::isfinite(finger_max_deficit)))
    return fail("finger_max_deficit must be >= 0");
  if (!(finger_min_gain >= 0 && std::isfinite(finger_min_gain))) return fail("finger_min_gain must be >= 0");
  if (max_working_width < 0) return fail("max_working_width must be >= 0 (0 = input resolution)");
  if (!downsample.IsValid(error)) return false;
  if (contact_hypothesis_interval < 0) return fail("contact_hypothesis_interval must be >= 0");
  for (const auto& p : finger_proposals)
    for (double v : p)
      if (!std::isfinite(v)) return fail("finger_proposals must be finite");
  for (const auto& p : thumb_proposals)
    for (double v : p)
      if (!std::isfinite(v)) return fail("thumb_proposals must be finite");
  return true;
}

Status ReduceToWorkingResolution(const Frame& frame, const TrackerOptions& options, Frame* working,
                                 bool* reduced) {
  GH_RETURN_IF_ERROR(frame.Validate());
  return ReduceValidFrame(frame, options, working, reduced);
}

Tracker::Tracker() = default;
Tracker::~Tracker() = default;

Status Tracker::Create(const HandModel& model, const TrackerOptions& requested,
                       std::unique_ptr<Tracker>* tracker) {
  GH_CHECK(tracker != nullptr, "tracker output is null");
  const TrackerOptions options = tracker_internal::ApplyViews(requested);
  std::shared_ptr<RandomForest> forest;
  if (options.guidance.enabled) {
    const std::string path =
        options.guidance.forest_path.empty() ? ShippedModelPath("forest.bin") : options.guidance.forest_path;
    forest = std::make_shared<RandomForest>();
    const Status s = RandomForest::Load(path, forest.get());
    if (!s.ok())
      return Status::Error(s.message() +
                           " (the detection guidance's forest: set TrackerOptions::guidance.forest_path, or "
                           "guidance.enabled = false to track without it)");
  }
  return Create(model, options, std::move(forest), tracker);
}

Status Tracker::Create(const HandModel& model, const TrackerOptions& requested,
                       std::shared_ptr<const RandomForest> forest, std::unique_ptr<Tracker>* tracker) {
  GH_CHECK(tracker != nullptr, "tracker output is null");
  const TrackerOptions options = tracker_internal::ApplyViews(requested);
  std::string error;
  if (!model.IsValid(&error)) return Status::Error("hand model '" + model.name + "': " + error);
  if (model.gaussians.empty()) return Status::Error("hand model '" + model.name + "': has no Gaussians");
  if (!options.IsValid(&error)) return Status::Error(error);
  std::unique_ptr<Tracker> t(new Tracker());
  t->impl_ = std::make_unique<Impl>(model, options);
  if (options.views != TrackingViews::kDepth && !options.color.skin_model_path.empty())
    GH_RETURN_IF_ERROR(SkinModel::Load(options.color.skin_model_path, &t->impl_->skin)
                           .WithContext("TrackerOptions::color.skin_model_path"));
  if (options.guidance.enabled)
    GH_RETURN_IF_ERROR(DetectionGuide::Create(std::move(forest), t->impl_->skeleton, options.guidance, &t->impl_->guide));
  *tracker = std::move(t);
  return Status::Ok();
}

TrackResult Tracker::Track(const Frame& frame) { return impl_->Track(frame, {}); }
TrackResult Tracker::Track(const Frame& frame, const std::vector<Hypothesis>& extra_hypotheses) {
  return impl_->Track(frame, extra_hypotheses);
}
void Tracker::Reset() {
  impl_->ResetState();
  // The refinement schedules count from the start too, so that Reset() + ResetShape() give
  // a new tracker's results (a loss inside a track, ResetState alone, keeps counting).
  impl_->frame_counter = 0;
  if (impl_->guide) impl_->guide->ResetState();
}
void Tracker::ResetShape() {
  impl_->scale = OnlineScaleState();
  const std::array<double, kNumFingers> ones{1.0, 1.0, 1.0, 1.0, 1.0};
  if (impl_->model_scale != 1.0 || impl_->model_fingers != ones) impl_->SetModelShape(1.0, ones);
}
double Tracker::hand_scale() const { return impl_->model_scale; }
std::array<double, kNumFingers> Tracker::finger_lengths() const { return impl_->model_fingers; }
Status Tracker::Initialize(const Dofs& dofs) {
  if (!AllFinite(dofs)) return Status::Error("Tracker::Initialize: pose has non-finite DOFs");
  impl_->ResetState();
  impl_->has_pose = true;
  impl_->last = dofs;
  return Status::Ok();
}
bool Tracker::has_pose() const { return impl_->has_pose; }
TrackerHistory Tracker::history() const { return impl_->History(); }
Status Tracker::set_history(const TrackerHistory& h) { return impl_->SetHistory(h); }

TrackerHistory Tracker::Impl::History() const {
  TrackerHistory h;
  h.has_pose = has_pose;
  h.has_previous = has_previous;
  h.last = last;
  h.previous = previous;
  h.lost_frames = lost_frames;
  h.scale = scale;
  return h;
}

Status Tracker::Impl::SetHistory(const TrackerHistory& h) {
  if ((h.has_pose && !AllFinite(h.last)) || (h.has_previous && !AllFinite(h.previous)))
    return Status::Error("Tracker::set_history: pose has non-finite DOFs");
  if (h.lost_frames < 0) return Status::Error("Tracker::set_history: lost_frames < 0");
  const OnlineScaleOptions& o = options.online_scale;
  const OnlineScaleState& sc = h.scale;
  if (!(sc.hand_scale >= o.min_scale && sc.hand_scale <= o.max_scale))
    return Status::Error("Tracker::set_history: hand_scale outside [min_scale, max_scale]");
  if (sc.measurements < 0 || sc.averaged < 0 || sc.frames_since_measurement < 0 ||
      !(sc.information >= 0 && std::isfinite(sc.information)))
    return Status::Error("Tracker::set_history: negative scale measurements or information");
  bool fingers_differ = false;
  for (int f = 0; f < kNumFingers; ++f) {
    if (!(sc.finger_lengths[f] >= o.min_finger && sc.finger_lengths[f] <= o.max_finger))
      return Status::Error("Tracker::set_history: a finger length outside [min_finger, max_finger]");
    if (!(sc.finger_information[f] >= 0 && std::isfinite(sc.finger_information[f])))
      return Status::Error("Tracker::set_history: negative or non-finite finger information");
    fingers_differ = fingers_differ ||
                     std::abs(sc.finger_lengths[f] / model_fingers[f] - 1.0) > o.rebuild_change;
  }
  if (sc.next_finger < 0 || sc.next_finger >= kNumFingers)
    return Status::Error("Tracker::set_history: next_finger outside 0..4");
  has_pose = h.has_pose;
  has_previous = h.has_pose && h.has_previous;
  last = h.last;
  previous = h.previous;
  lost_frames = h.lost_frames;
  has_result = h.has_pose;  // the last result is the restored pose, or none
  if (h.has_pose) result_dofs = h.last;
  scale = h.scale;
  if (h.scale.hand_scale != model_scale || fingers_differ) {
    // The history's poses belong to its scale: rebuild without moving them.
    has_pose = false;
    SetModelShape(h.scale.hand_scale,
                         fingers_differ ? h.scale.finger_lengths : model_fingers);
    has_pose = h.has_pose;
  }
  return Status::Ok();
}
const HandModel& Tracker::model() const { return impl_->model; }
const TrackerOptions& Tracker::options() const { return impl_->options; }
const HandSegmentation& Tracker::last_segmentation() const { return impl_->segmentation; }
const ImageGaussians& Tracker::last_image_gaussians() const { return impl_->image; }
const std::vector<ColorEnergyView>& Tracker::last_color_views() const { return impl_->color_views; }
const Frame* Tracker::last_working_frame() const { return impl_->working_used ? &impl_->working : nullptr; }

void Tracker::LastModelProjection(std::vector<Eigen::Vector2d>* means_px,
                                  std::vector<double>* sigmas_px) const {
  means_px->clear();
  sigmas_px->clear();
  if (!impl_->has_result) return;
  std::vector<double> depths;
  impl_->energy->Evaluate(impl_->result_dofs, nullptr, nullptr, nullptr);
  impl_->energy->LastProjection(means_px, sigmas_px, &depths);
}

Prediction Tracker::Impl::Predict() const {
  Prediction p;
  p.valid = has_pose;
  p.dofs = last;
  if (has_pose && has_previous && options.constant_velocity_hypothesis)
    p.dofs = tracker_internal::ConstantVelocity(last, previous);
  return p;
}

Status Tracker::Impl::Segment(const Frame& frame, const Prediction& prediction, HandSegmentation* out) {
  WristHint hint;
  PixelWindow window;
  bool use_window = false;
  // A lost track's pose is not trusted to cut the forearm or to bound the search.
  const bool trust_pose = has_pose && lost_frames == 0;
  const bool use_hint = trust_pose && options.wrist_hint_from_pose;
  if (trust_pose) {
    PoseKinematics kin;
    skeleton.Compute(prediction.dofs, &kin);
    hint.wrist_m = kin.world_from_bone[0].translation();
    hint.direction = (kin.world_from_bone[9].translation() - hint.wrist_m).normalized();
    const HandJoints joints = ComputeJoints(skeleton, kin, model.joint_radii);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : joints.positions) centre += p;
    hint.hand_centre_m = centre / kNumJoints;  // the pose is in the depth camera's frame
    if (options.search_window_margin_px > 0) {
      // The predicted joints' image box, widened by the margin.
      const Camera& c = frame.depth_camera;
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      use_window = true;
      for (const Eigen::Vector3d& q : joints.positions) {
        if (q.z() < kMinProjectionDepthM) {
          use_window = false;
          break;
        }
        const Eigen::Vector2d u = c.Project(q);
        x0 = std::min(x0, u.x());
        y0 = std::min(y0, u.y());
        x1 = std::max(x1, u.x());
        y1 = std::max(y1, u.y());
      }
      const double m = options.search_window_margin_px;
      if (use_window && x1 - x0 < 4.0 * c.width && y1 - y0 < 4.0 * c.height) {
        window.x_begin = static_cast<int>(std::floor(x0 - m));
        window.y_begin = static_cast<int>(std::floor(y0 - m));
        window.x_end = static_cast<int>(std::ceil(x1 + m));
        window.y_end = static_cast<int>(std::ceil(y1 + m));
      } else {
        use_window = false;
      }
    }
  }
  return segmenter.Segment(frame.depth, frame.depth_camera, options.segmentation, use_hint ? &hint : nullptr, out,
                           use_window ? &window : nullptr,
                           frame.removed_by_planes.empty() ? nullptr : &frame.removed_by_planes);
}

Status Tracker::FindHand(const Frame& input, HandSegmentation* out) {
  GH_CHECK(out != nullptr, "FindHand output is null");
  GH_RETURN_IF_ERROR(input.Validate());
  Impl& m = *impl_;
  bool reduced = false;
  m.working_used = false;
  GH_RETURN_IF_ERROR(ReduceValidFrame(input, m.options, &m.working, &reduced));
  m.working_used = reduced;
  return m.Segment(reduced ? m.working : input, m.Predict(), out);
}

// The whole frame: the working frame, the hand found in it, the guidance on that hand, the
// tracking step (TrackHand), and a reset when the detections disagree with the track.
TrackResult Tracker::Impl::Track(const Frame& input, const std::vector<Hypothesis>& extra_hypotheses) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuMs();
  TrackResult r = EmptyResult();
  auto fail = [&](const Status& s) {
    r.status = s;
    r.message = s.message();
    return r;
  };
  StageTimingMs timing;
  tracker_internal::StageClock clock;
  if (options.views == TrackingViews::kColor) return TrackColorOnly(input, extra_hypotheses);
  working_used = false;
  Status s = input.Validate();
  if (!s.ok()) return fail(s);
  bool reduced = false;
  s = ReduceValidFrame(input, options, &working, &reduced);
  working_used = reduced;
  if (!s.ok()) return fail(s);
  const Frame& frame = reduced ? working : input;
  clock.Lap(&timing.reduction);

  // 1. Hand finding: the best-scoring candidate region, in the prediction's search window.
  s = Segment(frame, Predict(), &segmentation);
  if (!s.ok()) return fail(s);
  clock.Lap(&timing.segmentation);

  // 2. Detection guidance on that hand (part probabilities, detection hypotheses).
  TrackingGuidance guidance;
  guidance.segmentation = &segmentation;
  GuidanceSummary summary;
  bool fitted = false;
  s = Guide(frame, &fitted, &guidance, &summary);
  if (!s.ok()) {
    r = fail(s);
    r.guidance = summary;
    return r;
  }
  guidance.hypotheses.insert(guidance.hypotheses.end(), extra_hypotheses.begin(), extra_hypotheses.end());

  // Colour views with depth: their colour Gaussians in the depth hand's region.
  double color_ms = 0.0;
  if (options.views == TrackingViews::kAll) {
    color_views.clear();
    if (segmentation.found) {
      const auto tc = std::chrono::steady_clock::now();
      s = PrepareColorViews(input, &frame);
      if (!s.ok()) return fail(s);
      color_ms = MsSince(tc);
    }
  }

  // 3. Tracking on the hand found.
  r = TrackHand(frame, guidance);
  if (guide) {
    if (summary.ran) HandleDisagreement(frame, fitted, &guidance, &summary, &r);
    guide->UpdateSchedule(r.tracked && r.best_hypothesis >= 0 && r.confidence >= guide->options().confident_confidence,
                          summary.ran);
  }
  r.guidance = summary;
  // TrackHand timed its own stages (in r.timing_ms); the guidance and the reset are timed here.
  r.timing_ms.reduction = timing.reduction;
  r.timing_ms.segmentation = timing.segmentation;
  r.timing_ms.guidance = summary.total_ms;
  r.timing_ms.color = color_ms;
  r.timing_ms.total = MsSince(t0);
  r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
  return r;
}

Status Tracker::Impl::Guide(const Frame& frame, bool* fitted, TrackingGuidance* guidance, GuidanceSummary* summary) {
  *fitted = false;
  if (!guide) {
    summary->message = "guidance off";
    return Status::Ok();
  }
  if (!guide->ShouldRun(has_pose)) {
    summary->skipped = true;
    summary->message = "guidance skipped (confident track)";
    return Status::Ok();
  }
  *fitted = !options.guidance.fit_only_when_doubtful || guide->Doubtful(has_pose);
  const Status s = guide->Compute(frame, segmentation, *fitted, guidance, summary);
  summary->ran = true;
  return s;
}

// Lost by detection disagreement (GuidanceOptions::loss_disagreement_m): start over from the
// detection hypothesis, without the temporal hypotheses and E_smo that would hold a lost
// track where it is; the reset's result replaces the track when its energy without E_smo
// is higher (reset_only_when_better), else the track and its history are kept.
void Tracker::Impl::HandleDisagreement(const Frame& frame, bool fitted, TrackingGuidance* guidance,
                                       GuidanceSummary* summary, TrackResult* r) {
  // The track is compared with the detections when they were fitted into a hypothesis (or
  // not fitted yet, fit_only_when_doubtful).
  const bool checked = (!fitted || summary->hypothesis) && summary->region_found;
  if (!checked || !guide->UpdateLoss(r->best_hypothesis >= 0, r->fingertips, r->joints.positions[kPalm])) return;
  if (!fitted) guide->AddHypotheses(guidance, summary);
  if (!summary->hypothesis) return;
  auto note = [summary](const std::string& m) { summary->message += (summary->message.empty() ? "" : "; ") + m; };
  const TrackerHistory kept = History();
  const StageTimingMs timing = r->timing_ms;
  tracker_internal::StageClock clock;
  ResetState();
  TrackResult reset = TrackHand(frame, *guidance);
  const double w = options.energy.smoothness_weight;
  auto data_energy = [w](const TrackResult& t) { return t.energy.total + w * t.energy.smoothness; };
  const bool better = reset.status.ok() && reset.best_hypothesis >= 0 &&
                      (!options.guidance.reset_only_when_better || data_energy(reset) > data_energy(*r));
  if (better) {
    *r = std::move(reset);
    r->message += "reset by detection disagreement; ";
    summary->reset = true;
    note("tracker reset by detection disagreement");
  } else {
    const Status restored = SetHistory(kept);  // finite: it was the tracker's
    GH_CHECK(restored.ok(), restored.message());
    summary->reset_rejected = true;
    note("reset by detection disagreement rejected (lower energy)");
  }
  // The stages are the tracked frame's; the reset's whole TrackHand is one stage of its own.
  r->timing_ms = timing;
  clock.Lap(&r->timing_ms.reset);
}

TrackResult Tracker::Impl::TrackHand(const Frame& frame, const TrackingGuidance& guidance) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuMs();
  TrackResult r = EmptyResult();
  const Prediction prediction = Predict();
  r.hand_found = segmentation.found;
  if (!segmentation.found) {
    r.message = "no hand: " + segmentation.message;
    image.gaussians.clear();
    has_result = false;
    if (++lost_frames > options.max_lost_frames) ResetState();
    r.timing_ms.total = MsSince(t0);
    r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
    return r;
  }

  // Image Gaussians (the quadtree), with the guidance's part probabilities.
  tracker_internal::StageClock clock;
  StageTimingMs& timing = r.timing_ms;
  DecomposeDepth(frame.depth, segmentation, options.quadtree, &image);
  if (guidance.part_probabilities != nullptr) {
    r.status = AttachPartProbabilities(*guidance.part_probabilities, segmentation, &image);
    if (!r.status.ok()) {
      r.message = r.status.message();
      return r;
    }
  }
  r.num_image_gaussians = static_cast<int>(image.gaussians.size());
  clock.Lap(&timing.quadtree);

  // Hypotheses, late fusion, refinement.
  if (options.views == TrackingViews::kDepth) {
    energy->SetFrame(frame.depth_camera, image, segmentation);
  } else {
    energy->SetFrame(frame.depth_camera, image, segmentation, color_views);
    r.num_color_views = static_cast<int>(color_views.size());
    for (const ColorEnergyView& v : color_views) r.num_color_gaussians += static_cast<int>(v.image->gaussians.size());
  }
  has_frame = true;
  clock.Lap(&timing.energy_setup);
  std::vector<Hypothesis> hypotheses = MakeHypotheses(prediction, guidance);
  FitAndFinish(frame, prediction, guidance, &hypotheses, &clock, &r);
  r.timing_ms.total = MsSince(t0);
  r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
  return r;
}

void Tracker::Impl::FitAndFinish(const Frame& frame, const Prediction& prediction, const TrackingGuidance& guidance,
                                 std::vector<Hypothesis>* hypotheses, tracker_internal::StageClock* clock,
                                 TrackResult* r) {
  StageTimingMs& timing = r->timing_ms;
  OptimizationSummary best = Fuse(hypotheses, prediction, r);
  clock->Lap(&timing.optimization);
  ++frame_counter;
  TryContact(prediction, &best, r);
  clock->Lap(&timing.contact);
  const bool fingers_due =
      !prediction.valid || frame_counter % static_cast<unsigned>(options.finger_reset_interval) == 0;
  if (options.finger_resets && fingers_due) RetryFingers(guidance, prediction, &best, r);
  clock->Lap(&timing.fingers);

  // The result, then the state the next frame starts from.
  Describe(frame, best, r);
  clock->Lap(&timing.confidence);
  UpdateState(r);
  clock->Lap(&timing.shape);
}

// The result's joints, fingertips and confidence (tracker/confidence.h) at the final pose.
void Tracker::Impl::Describe(const Frame& frame, const OptimizationSummary& best, TrackResult* r) {
  r->dofs = best.dofs;
  r->energy = best.terms;
  r->similarity_confidence = SimilarityConfidence(best.terms.similarity, options.confidence_low, options.confidence_high);
  PoseKinematics kin;
  skeleton.Compute(r->dofs, &kin);
  r->joints = ComputeJoints(skeleton, kin, model.joint_radii);
  if (options.views == TrackingViews::kColor) {
    // No depth for the calibrated cues: the confidence is the colour similarity's, mapped as
    // SimilarityConfidence maps E_sim.
    r->similarity_confidence = SimilarityConfidence(best.terms.color_similarity, options.color.confidence_low,
                                                    options.color.confidence_high);
    r->confidence = r->similarity_confidence;
    for (int f = 0; f < kNumFingers; ++f) r->fingertips[f] = r->joints.positions[FingertipJoints()[f]];
    result_dofs = r->dofs;
    has_result = true;
    return;
  }
  ConfidenceCues& cues = r->confidence_cues;
  cues.similarity = best.terms.similarity;
  cues.coverage = best.terms.coverage;
  cues.shape_score = segmentation.hand_score;
  for (const HandCandidate& c : segmentation.candidates)
    if (c.chosen) cues.shape_score -= options.segmentation.evidence.continuity_weight * c.evidence.continuity;
  // Agreement with the last pose when that was tracked.
  cues.has_previous = has_pose && lost_frames == 0;
  if (cues.has_previous) {
    const HandJoints before = ComputeJoints(skeleton, last);
    double sum = 0.0;
    for (int k = 0; k < kNumJoints; ++k) sum += (r->joints.positions[k] - before.positions[k]).norm();
    cues.motion_mm = 1e3 * sum / kNumJoints;
  }
  MeasureFitCues(model, kin, frame.depth_camera, frame.depth, image, segmentation, options.confidence,
                 &confidence_work, &cues);
  r->confidence = ConfidenceFromCues(cues, options.confidence);
  for (int f = 0; f < kNumFingers; ++f) r->fingertips[f] = r->joints.positions[FingertipJoints()[f]];
  result_dofs = r->dofs;
  has_result = true;
}

// The pose history, the online shape and the loss count after a fitted frame.
void Tracker::Impl::UpdateState(TrackResult* r) {
  previous = last;
  has_previous = has_pose;
  last = r->dofs;
  has_pose = true;
  r->tracked = r->confidence >= options.lost_confidence;
  r->hand_scale = model_scale;
  UpdateShape(r);
  if (r->tracked) {
    lost_frames = 0;
  } else {
    r->message += "low confidence " + std::to_string(r->confidence) + "; ";
    if (++lost_frames > options.max_lost_frames) ResetState();
  }
  if (!r->tracked && r->message.empty()) r->message = "not tracked";
}

std::map<std::string, double> StageTimingToMap(const StageTimingMs& t) {
  return {{"total", t.total},
          {"cpu", t.cpu_total},
          {"reduction", t.reduction},
          {"segmentation", t.segmentation},
          {"guidance", t.guidance},
          {"quadtree", t.quadtree},
          {"energy_setup", t.energy_setup},
          {"optimization", t.optimization},
          {"contact", t.contact},
          {"fingers", t.fingers},
          {"confidence", t.confidence},
          {"shape", t.shape},
          {"color", t.color},
          {"reset", t.reset}};
}

}  // namespace gausshand

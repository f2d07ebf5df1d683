#include "gausshand/tracker/detection_guide.h"

#include <algorithm>
#include <chrono>
#include <ctime>

namespace gausshand {
namespace {

double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double MsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

bool DetectionGuideOptions::IsValid(std::string* error) const {
  if (!region.IsValid(error) || !classify.IsValid(error) || !detection.IsValid(error) || !fit.IsValid(error))
    return false;
  if (!(loss_disagreement_m > 0) || min_agreement_points < 1 || loss_frames < 0 ||
      !(min_agreement_confidence >= 0 && min_agreement_confidence <= 1)) {
    if (error) *error = "detection guide options: invalid loss detection settings";
    return false;
  }
  if (min_fingertips < 0 || min_fingertips > kNumFingers) {
    if (error) *error = "detection guide options: min_fingertips must be in 0..5";
    return false;
  }
  if (confident_interval < 1 || !(confident_confidence >= 0 && confident_confidence <= 1)) {
    if (error) *error = "detection guide options: confident_interval must be >= 1, confident_confidence in [0, 1]";
    return false;
  }
  if (max_hypotheses < 1 || !(min_hypothesis_separation_m >= 0)) {
    if (error) *error = "detection guide options: max_hypotheses must be >= 1, min_hypothesis_separation_m >= 0";
    return false;
  }
  if (!(max_fit_rms_m > 0)) {
    if (error) *error = "detection guide options: max_fit_rms_m must be > 0";
    return false;
  }
  return true;
}

Status DetectionGuide::Create(std::shared_ptr<const RandomForest> forest, const Skeleton& skeleton,
                              const DetectionGuideOptions& options, std::unique_ptr<DetectionGuide>* guide) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!forest || forest->empty()) return Status::Error("detection guide: no forest");
  guide->reset(new DetectionGuide(std::move(forest), skeleton, options));
  return Status::Ok();
}

Status DetectionGuide::Compute(const Frame& frame, TrackingGuidance* guidance, DetectionGuideSummary* summary) {
  return Compute(frame, true, guidance, summary);
}

Status DetectionGuide::Compute(const Frame& frame, bool fit_hypothesis, TrackingGuidance* guidance,
                               DetectionGuideSummary* summary) {
  return Compute(frame, fit_hypothesis, nullptr, guidance, summary);
}

Status DetectionGuide::Compute(const Frame& frame, bool fit_hypothesis, const HandSegmentation* hand,
                               TrackingGuidance* guidance, DetectionGuideSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  *guidance = TrackingGuidance();
  DetectionGuideSummary s;
  const DepthImage& depth = frame.depth;
  const Camera& camera = frame.depth_camera;
  GH_RETURN_IF_ERROR(frame.Validate());

  // Clear the probabilities written last frame (only their box).
  const size_t n = static_cast<size_t>(depth.width) * depth.height * kNumParts;
  if (probabilities_.width != depth.width || probabilities_.height != depth.height || probabilities_.data.size() != n) {
    probabilities_.width = depth.width;
    probabilities_.height = depth.height;
    probabilities_.data.assign(n, 0.0f);
  } else {
    for (int y = box_y0_; y < box_y1_; ++y)
      std::fill(probabilities_.data.begin() + (static_cast<size_t>(y) * depth.width + box_x0_) * kNumParts,
                probabilities_.data.begin() + (static_cast<size_t>(y) * depth.width + box_x1_) * kNumParts, 0.0f);
  }
  box_x0_ = box_y0_ = box_x1_ = box_y1_ = 0;

  if (hand != nullptr && !hand->found) {
    s.message = "no hand: " + hand->message;
    s.total_ms = MsBetween(t0, std::chrono::steady_clock::now());
    if (summary) *summary = s;
    return Status::Ok();
  }
  const Status region_status =
      FindHandRegion(depth, camera, options_.region, &region_, hand != nullptr ? &hand->region_mask : nullptr);
  if (!region_status.ok()) {
    s.message = region_status.message();
    s.total_ms = MsBetween(t0, std::chrono::steady_clock::now());
    if (summary) *summary = s;
    // "No hand" is not an error; a size mismatch is.
    if (depth.width != camera.width || depth.height != camera.height) return region_status;
    if (hand != nullptr && (hand->region_mask.width != depth.width || hand->region_mask.height != depth.height))
      return region_status;
    return Status::Ok();
  }
  s.region_found = true;
  GH_RETURN_IF_ERROR(forest_->Classify(depth, camera, region_, options_.classify, &part_map_));
  const auto t1 = std::chrono::steady_clock::now();
  s.classify_ms = MsBetween(t0, t1);

  if (options_.part_probabilities) {
    box_x0_ = part_map_.roi_x;
    box_y0_ = part_map_.roi_y;
    box_x1_ = part_map_.roi_x + part_map_.roi_width;
    box_y1_ = part_map_.roi_y + part_map_.roi_height;
    for (int y = box_y0_; y < box_y1_; ++y)
      std::copy(part_map_.probabilities.begin() + static_cast<size_t>(y - box_y0_) * part_map_.roi_width * kNumParts,
                part_map_.probabilities.begin() + static_cast<size_t>(y - box_y0_ + 1) * part_map_.roi_width * kNumParts,
                probabilities_.data.begin() + (static_cast<size_t>(y) * depth.width + box_x0_) * kNumParts);
    guidance->part_probabilities = &probabilities_;
  }

  GH_RETURN_IF_ERROR(DetectHandParts(depth, camera, part_map_, options_.detection, &detections_));
  const auto t2 = std::chrono::steady_clock::now();
  s.detect_ms = MsBetween(t1, t2);
  s.num_fingertips = detections_.NumFingertips();
  s.palm_found = detections_.palm.found;

  if (options_.hypothesis && fit_hypothesis) AddHypotheses(guidance, &s);
  const auto t3 = std::chrono::steady_clock::now();
  s.fit_ms = MsBetween(t2, t3);
  s.total_ms = MsBetween(t0, t3);
  if (summary) *summary = s;
  return Status::Ok();
}

void DetectionGuide::AddHypotheses(TrackingGuidance* guidance, DetectionGuideSummary* s) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!detections_.palm.found) {
    s->message = "no palm detected";
  } else if (s->num_fingertips < options_.min_fingertips) {
    s->message = "only " + std::to_string(s->num_fingertips) + " fingertips detected";
  } else {
    std::vector<Dofs> poses;
    std::vector<PoseFitSummary> fits;
    const Status st = FitPosesToDetections(skeleton_, detections_, options_.fit, &poses, &fits);
    if (!st.ok()) {
      s->message = st.message();
    } else if ((s->fit_rms_m = fits.front().rms_error_m) > options_.max_fit_rms_m) {
      s->message = "detection fit rejected (rms " + std::to_string(s->fit_rms_m * 1e3) + " mm)";
    } else {
      guidance->hypotheses.push_back({poses.front(), "detection"});
      s->hypothesis = true;
      s->hypothesis_dofs = poses.front();
      std::vector<HandJoints> offered = {ComputeJoints(skeleton_, poses.front())};
      for (size_t k = 1; k < poses.size() && static_cast<int>(guidance->hypotheses.size()) < options_.max_hypotheses;
           ++k) {
        if (fits[k].rms_error_m > options_.max_fit_rms_m) continue;
        const HandJoints joints = ComputeJoints(skeleton_, poses[k]);
        bool distinct = true;
        for (const HandJoints& o : offered) {
          double d = 0;
          for (int f = 0; f < kNumFingers; ++f)
            d += (joints.positions[FingertipJoints()[f]] - o.positions[FingertipJoints()[f]]).norm();
          if (d / kNumFingers < options_.min_hypothesis_separation_m) distinct = false;
        }
        if (!distinct) continue;
        guidance->hypotheses.push_back({poses[k], "detection_" + std::to_string(k)});
        offered.push_back(joints);
      }
    }
  }
  const double ms = MsBetween(t0, std::chrono::steady_clock::now());
  s->fit_ms += ms;
  s->total_ms += ms;
}

bool DetectionGuide::UpdateLoss(const TrackResult& result) {
  if (options_.loss_frames <= 0) return false;
  if (result.best_hypothesis < 0) {
    disagreement_frames_ = 0;
    return false;
  }
  // Agreement points: confident fingertips and the palm.
  double sum = 0;
  int count = 0;
  for (int f = 0; f < kNumFingers; ++f) {
    const PartDetection& d = detections_.fingertips[f];
    if (!d.found || d.confidence < options_.min_agreement_confidence) continue;
    sum += (result.fingertips[f] - d.position_m).norm();
    ++count;
  }
  const PartDetection& palm = detections_.palm;
  if (palm.found && palm.confidence >= options_.min_agreement_confidence) {
    sum += (result.joints.positions[kPalm] - palm.position_m).norm();
    ++count;
  }
  // Too few confident detections: no evidence either way (the count is kept, so a lost
  // track seen through intermittent detections is still caught).
  if (count < options_.min_agreement_points) return false;
  if (sum / count > options_.loss_disagreement_m) {
    ++disagreement_frames_;
  } else {
    disagreement_frames_ = 0;
  }
  if (disagreement_frames_ >= options_.loss_frames) {
    disagreement_frames_ = 0;
    return true;
  }
  return false;
}

bool DetectionGuide::Doubtful(const Tracker& tracker) const {
  return !tracker.has_pose() || !last_confident_ || disagreement_frames_ > 0;
}

bool DetectionGuide::ShouldRun(const Tracker& tracker) const {
  if (options_.confident_interval <= 1 || Doubtful(tracker)) return true;
  return frames_since_run_ + 1 >= options_.confident_interval;
}

void DetectionGuide::UpdateSchedule(const TrackResult& result, bool ran) {
  frames_since_run_ = ran ? 0 : frames_since_run_ + 1;
  last_confident_ = result.tracked && result.best_hypothesis >= 0 &&
                    result.confidence >= options_.confident_confidence;
}

void DetectionGuide::FollowTrackerScale(const Tracker& tracker) {
  if (tracker.hand_scale() == skeleton_scale_ && tracker.finger_lengths() == skeleton_fingers_) return;
  skeleton_ = Skeleton(tracker.model().skeleton);
  skeleton_scale_ = tracker.hand_scale();
  skeleton_fingers_ = tracker.finger_lengths();
}

TrackResult GuidedTrack(Tracker* tracker, DetectionGuide* guide, const Frame& input, DetectionGuideSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuMs();
  DetectionGuideSummary s;
  TrackResult r;
  // The guide and the tracker work on the same (working-resolution) frame.
  Frame working;
  bool reduced = false;
  r.status = ReduceToWorkingResolution(input, tracker->options(), &working, &reduced);
  if (!r.status.ok()) {
    r.message = r.status.message();
    if (summary) *summary = s;
    return r;
  }
  const Frame& frame = reduced ? working : input;
  guide->FollowTrackerScale(*tracker);
  // The hand is found once and given to the guide and the tracker (the same region).
  const auto t_find = std::chrono::steady_clock::now();
  HandSegmentation hand;
  r.status = tracker->FindHand(frame, &hand);
  const double find_ms = MsBetween(t_find, std::chrono::steady_clock::now());
  if (!r.status.ok()) {
    r.message = r.status.message();
    if (summary) *summary = s;
    return r;
  }
  if (!guide->ShouldRun(*tracker)) {
    s.skipped = true;
    s.message = "guide skipped (confident track)";
    TrackingGuidance found;
    found.segmentation = &hand;
    r = tracker->Track(frame, found);
    guide->UpdateSchedule(r, false);
  } else {
    TrackingGuidance guidance;
    const bool fit = !guide->options().fit_only_when_doubtful || guide->Doubtful(*tracker);
    const Status st = guide->Compute(frame, fit, &hand, &guidance, &s);
    guidance.segmentation = &hand;
    if (!st.ok()) {
      if (summary) *summary = s;
      r.status = st;
      r.message = st.message();
      return r;
    }
    r = tracker->Track(frame, guidance);
    const bool lost = (!fit || !guidance.hypotheses.empty()) && s.region_found && guide->UpdateLoss(r);
    if (lost && !fit) guide->AddHypotheses(&guidance, &s);
    if (lost && !guidance.hypotheses.empty()) {
      // Lost by detection disagreement: start over from the detection hypothesis, without
      // the temporal hypotheses and E_smo that would hold a lost track where it is.
      const TrackerHistory kept_history = tracker->history();
      tracker->Reset();
      TrackResult reset = tracker->Track(frame, guidance);
      const double w = tracker->options().energy.smoothness_weight;
      auto data_energy = [w](const TrackResult& t) { return t.energy.total + w * t.energy.smoothness; };
      const bool better = reset.status.ok() && reset.best_hypothesis >= 0 &&
                          (!guide->options().reset_only_when_better || data_energy(reset) > data_energy(r));
      if (better) {
        r = std::move(reset);
        r.message += "reset by detection disagreement; ";
        s.reset = true;
        s.message += s.message.empty() ? "tracker reset by detection disagreement"
                                       : "; tracker reset by detection disagreement";
      } else {
        const Status restored = tracker->set_history(kept_history);  // finite: it was the tracker's
        GH_CHECK(restored.ok(), restored.message());
        s.reset_rejected = true;
        s.message += s.message.empty() ? "reset by detection disagreement rejected (lower energy)"
                                       : "; reset by detection disagreement rejected (lower energy)";
      }
    }
    guide->UpdateSchedule(r, true);
  }
  r.timing_ms.guidance = s.total_ms;
  r.timing_ms.segmentation += find_ms;
  r.timing_ms.total = MsBetween(t0, std::chrono::steady_clock::now());
  r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
  if (summary) *summary = s;
  return r;
}

}  // namespace gausshand

#include "detection_guide.h"

#include <algorithm>
#include <chrono>

namespace gausshand {
namespace {

double MsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

bool GuidanceOptions::IsValid(std::string* error) const {
  if (!region.IsValid(error) || !classify.IsValid(error) || !detection.IsValid(error) || !fit.IsValid(error))
    return false;
  if (!(loss_disagreement_m > 0) || min_agreement_points < 1 || loss_frames < 0 ||
      !(min_agreement_confidence >= 0 && min_agreement_confidence <= 1)) {
    if (error) *error = "guidance options: invalid loss detection settings";
    return false;
  }
  if (min_fingertips < 0 || min_fingertips > kNumFingers) {
    if (error) *error = "guidance options: min_fingertips must be in 0..5";
    return false;
  }
  if (confident_interval < 1 || !(confident_confidence >= 0 && confident_confidence <= 1)) {
    if (error) *error = "guidance options: confident_interval must be >= 1, confident_confidence in [0, 1]";
    return false;
  }
  if (max_hypotheses < 1 || !(min_hypothesis_separation_m >= 0)) {
    if (error) *error = "guidance options: max_hypotheses must be >= 1, min_hypothesis_separation_m >= 0";
    return false;
  }
  if (!(max_fit_rms_m > 0)) {
    if (error) *error = "guidance options: max_fit_rms_m must be > 0";
    return false;
  }
  return true;
}

Status DetectionGuide::Create(std::shared_ptr<const RandomForest> forest, const Skeleton& skeleton,
                              const GuidanceOptions& options, std::unique_ptr<DetectionGuide>* guide) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!forest || forest->empty()) return Status::Error("detection guidance: no forest (or an empty one)");
  guide->reset(new DetectionGuide(std::move(forest), skeleton, options));
  return Status::Ok();
}

Status DetectionGuide::Compute(const Frame& frame, const HandSegmentation& hand, bool fit_hypothesis,
                               TrackingGuidance* guidance, GuidanceSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  GuidanceSummary s;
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

  if (!hand.found) {
    s.message = "no hand: " + hand.message;
    s.total_ms = MsBetween(t0, std::chrono::steady_clock::now());
    if (summary) *summary = s;
    return Status::Ok();
  }
  const Status region_status =
      FindHandRegion(depth, camera, options_.region, &region_, &hand.region_mask);
  if (!region_status.ok()) {
    s.message = region_status.message();
    s.total_ms = MsBetween(t0, std::chrono::steady_clock::now());
    if (summary) *summary = s;
    // "No hand" is not an error; a size mismatch is.
    if (depth.width != camera.width || depth.height != camera.height) return region_status;
    if (hand.region_mask.width != depth.width || hand.region_mask.height != depth.height)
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
  s.detections = detections_;
  s.palm_found = detections_.palm.found;

  if (options_.hypothesis && fit_hypothesis) AddHypotheses(guidance, &s);
  const auto t3 = std::chrono::steady_clock::now();
  s.fit_ms = MsBetween(t2, t3);
  s.total_ms = MsBetween(t0, t3);
  if (summary) *summary = s;
  return Status::Ok();
}

void DetectionGuide::AddHypotheses(TrackingGuidance* guidance, GuidanceSummary* s) {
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
      for (size_t k = 1; k < poses.size() && static_cast<int>(offered.size()) < options_.max_hypotheses;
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

bool DetectionGuide::UpdateLoss(bool fitted, const std::array<Eigen::Vector3d, kNumFingers>& fingertips,
                                const Eigen::Vector3d& palm_m) {
  if (options_.loss_frames <= 0) return false;
  if (!fitted) {
    disagreement_frames_ = 0;
    return false;
  }
  // Agreement points: confident fingertips and the palm.
  double sum = 0;
  int count = 0;
  for (int f = 0; f < kNumFingers; ++f) {
    const PartDetection& d = detections_.fingertips[f];
    if (!d.found || d.confidence < options_.min_agreement_confidence) continue;
    sum += (fingertips[f] - d.position_m).norm();
    ++count;
  }
  const PartDetection& palm = detections_.palm;
  if (palm.found && palm.confidence >= options_.min_agreement_confidence) {
    sum += (palm_m - palm.position_m).norm();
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

bool DetectionGuide::Doubtful(bool has_pose) const {
  return !has_pose || !last_confident_ || disagreement_frames_ > 0;
}

bool DetectionGuide::ShouldRun(bool has_pose) const {
  if (options_.confident_interval <= 1 || Doubtful(has_pose)) return true;
  return frames_since_run_ + 1 >= options_.confident_interval;
}

void DetectionGuide::UpdateSchedule(bool confident, bool ran) {
  frames_since_run_ = ran ? 0 : frames_since_run_ + 1;
  last_confident_ = confident;
}

void DetectionGuide::ResetState() {
  disagreement_frames_ = 0;
  last_confident_ = false;
  frames_since_run_ = 0;
}

}  // namespace gausshand

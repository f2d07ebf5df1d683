// Internal to the tracker module: Tracker's state and its per-frame stages, shared by
// tracker.cc (the frame step and the public methods), hypotheses.cc (start poses and the
// late fusion), refinement.cc (per-finger and contact hypotheses) and online_scale.cc (the
// hand's size while tracking).
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "detection_guide.h"
#include "gausshand/energy/energy.h"
#include "gausshand/forest/forest.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/optimizer/optimizer.h"
#include "gausshand/skeleton/skeleton.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand {
namespace tracker_internal {

double ThreadCpuMs();
// A result with nothing tracked and every field defined (joints at the origin, identity
// rotations), as a bad frame or a frame without a hand returns it.
TrackResult EmptyResult();
// The options as the tracker applies them for options.views (color_views.cc): kAll sets the
// energy's colour weight and threads; kColor also turns the depth terms, the guidance and the online
// scale off.
TrackerOptions ApplyViews(const TrackerOptions& options);
// The point nearest (least squares) to rays origin + t direction; false for fewer than two
// rays or (nearly) parallel ones.
bool TriangulateRays(const std::vector<Eigen::Vector3d>& origins, const std::vector<Eigen::Vector3d>& directions,
                     Eigen::Vector3d* point);
inline double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
// Consecutive stages timed with one clock read between them: Lap(&stage) adds the time since
// the last lap (or the start) to `stage`.
class StageClock {
 public:
  void Lap(double* stage_ms) {
    const auto now = std::chrono::steady_clock::now();
    *stage_ms += std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// last + (last - previous); rotation R_last R_prev^T R_last.
Dofs ConstantVelocity(const Dofs& last, const Dofs& previous);
// The palm centre of `pose` (the middle of the middle metacarpal, as CanonicalFacingPose).
Eigen::Vector3d PalmCentre(const Skeleton& skeleton, const Dofs& pose);
// `pose` for a skeleton `ratio` times the size of `skeleton`, with the same joint angles and
// the palm centre where it was.
Dofs RescaleAboutPalm(const Skeleton& skeleton, const Dofs& pose, double ratio);
// The start poses for a hand with no pose to continue: the palm facing the camera on the
// blob, and the same turned onto the blob's long axis (TrackerOptions, "blob", "blob_axis").
void BlobHypotheses(const HandModel& model, const Skeleton& skeleton, const HandSegmentation& hand,
                    bool open_hand_starts, std::vector<Hypothesis>* out);
// The contact start of TrackerOptions::contact_hypothesis_interval: false when no finger
// qualifies or the IK fails; else *finger (1..4) and *out.
bool ContactStart(const Skeleton& skeleton, const Dofs& pose, int* finger, Dofs* out);

}  // namespace tracker_internal

// What the track predicts for this frame: E_smo's pose and the hand finding's wrist hint.
struct Prediction {
  bool valid = false;  // there is a pose to continue
  Dofs dofs = Dofs::Zero();
  const Dofs* get() const { return valid ? &dofs : nullptr; }
};

struct Tracker::Impl {
  HandModel base_model;  // as created (hand_scale 1)
  HandModel model;       // base_model scaled by model_scale
  TrackerOptions options;
  Skeleton skeleton;
  std::unique_ptr<Energy> energy;
  std::unique_ptr<DetectionGuide> guide;  // null: tracking alone (options.guidance.enabled = false)
  HandSegmenter segmenter;
  HandSegmentation segmentation;
  ImageGaussians image;
  bool has_pose = false;
  bool has_previous = false;
  Dofs last = Dofs::Zero();
  Dofs previous = Dofs::Zero();
  int lost_frames = 0;
  Dofs result_dofs = Dofs::Zero();
  bool has_result = false;
  unsigned frame_counter = 0;  // frames tracked (schedules the rotating finger candidates)
  Frame working;  // the input reduced to the working resolution (when it is wider)
  bool working_used = false;  // the last frame was tracked as `working`, not as the input
  std::vector<WorldGaussian> confidence_work;  // MeasureFitCues' buffer

  // Colour views (options.views color or all; color_views.cc): the skin model, per input
  // view its region and colour Gaussians, and the views the energy uses (pointing into
  // color_images; color_view_index[k] is the input view of color_views[k]).
  SkinModel skin;
  std::vector<ColorDecomposer> color_decomposers;
  std::vector<RegionProjector> color_projectors;
  std::vector<SkinRegionFinder> color_skin_finders;
  std::vector<ColorRegion> color_regions;
  std::vector<ColorImageGaussians> color_images;
  std::vector<ColorEnergyView> color_views;
  std::vector<int> color_view_index;
  mutable std::vector<int> chamfer_buffer;

  // Online scale (OnlineScaleOptions): the estimate, the scale the model is built at, and
  // the energies of the two neighbouring candidate scales (built at model_scale).
  OnlineScaleState scale;
  double model_scale = 1.0;
  std::array<double, kNumFingers> model_fingers{1.0, 1.0, 1.0, 1.0, 1.0};  // finger factors built in
  bool has_frame = false;  // energy has a frame (LastModelProjection evaluates it)
  std::unique_ptr<Energy> scale_energy_lo, scale_energy_mid, scale_energy_hi, finger_energy_mid;
  // Energies of the current model for the per-finger refinements on the other threads
  // (TrackerOptions::num_threads > 1).
  std::vector<std::unique_ptr<Energy>> finger_workers;

  Impl(const HandModel& m, const TrackerOptions& o)
      : base_model(m), model(m), options(o), skeleton(m.skeleton),
        energy(std::make_unique<Energy>(m, o.energy)) {}

  void ResetState() {
    has_pose = false;
    has_previous = false;
    lost_frames = 0;
  }
  TrackerHistory History() const;
  Status SetHistory(const TrackerHistory& h);

  // The whole frame (tracker.cc): working resolution, hand finding, guidance, TrackHand,
  // loss by detection disagreement.
  TrackResult Track(const Frame& input, const std::vector<Hypothesis>& extra_hypotheses);
  // Hand finding with the wrist hint and search window of the prediction.
  Status Segment(const Frame& frame, const Prediction& prediction, HandSegmentation* out);
  Prediction Predict() const;
  // One frame on the hand found in it (this->segmentation): image Gaussians, hypotheses,
  // fusion, refinement, the result's joints and confidence, and the state update.
  TrackResult TrackHand(const Frame& frame, const TrackingGuidance& guidance);
  // Runs the detection guidance on this frame if its schedule says so; the reset by
  // detection disagreement after TrackHand.
  Status Guide(const Frame& frame, bool* fitted, TrackingGuidance* guidance, GuidanceSummary* summary);
  void HandleDisagreement(const Frame& frame, bool fitted, TrackingGuidance* guidance, GuidanceSummary* summary,
                          TrackResult* r);

  // Colour views (color_views.cc): the frame's colour Gaussian images, for colour with depth
  // (`depth_frame`: the working frame whose hand this->segmentation is) or alone (null);
  // colour-only tracking of a whole frame; its start poses from the skin regions.
  Status PrepareColorViews(const Frame& input, const Frame* depth_frame);
  TrackResult TrackColorOnly(const Frame& input, const std::vector<Hypothesis>& extra_hypotheses);
  void ColorStartHypotheses(std::vector<Hypothesis>* out) const;
  bool InnermostPixelOf(const ColorRegion& region, Eigen::Vector2d* pixel) const;

  // TrackHand's and TrackColorOnly's fit once the energy has the frame: the fusion of
  // `hypotheses`, the contact and per-finger steps, the result and the state update, each
  // stage lapped on `clock` into r->timing_ms.
  void FitAndFinish(const Frame& frame, const Prediction& prediction, const TrackingGuidance& guidance,
                    std::vector<Hypothesis>* hypotheses, tracker_internal::StageClock* clock, TrackResult* r);

  // Stages of TrackHand (hypotheses.cc, refinement.cc).
  std::vector<Hypothesis> MakeHypotheses(const Prediction& prediction, const TrackingGuidance& guidance) const;
  OptimizationSummary Fuse(std::vector<Hypothesis>* hypotheses, const Prediction& prediction, TrackResult* r);
  void TryContact(const Prediction& prediction, OptimizationSummary* best, TrackResult* r);
  void RetryFingers(const TrackingGuidance& guidance, const Prediction& prediction, OptimizationSummary* best,
                    TrackResult* r);
  void Describe(const Frame& frame, const OptimizationSummary& best, TrackResult* r);
  void UpdateState(TrackResult* r);

  // Online scale (online_scale.cc).
  void SetModelShape(double scale, const std::array<double, kNumFingers>& fingers);
  EnergyOptions ScaleEnergyOptions(double coverage_weight) const;
  bool RefineCandidates(const Dofs starts[3], Energy* const energies[3], int* evaluations,
                        double e[3]);
  bool MeasureScale(const Dofs& pose, int* evaluations);
  bool MeasureFinger(const Dofs& pose, int finger, int* evaluations);
  // A measurement on this frame when its schedule says so, and the model rebuilt when the
  // estimate has moved.
  void UpdateShape(TrackResult* r);
};

}  // namespace gausshand

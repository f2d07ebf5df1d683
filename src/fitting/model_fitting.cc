#include "gausshand/fitting/model_fitting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "fitting/fitting_internal.h"
#include "gausshand/energy/energy.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

bool FitOptions::IsValid(std::string* error) const {
  if (!tracker.IsValid(error)) return false;
  if (iterations < 0 || iterations > 200) return Invalid(error, "iterations must be in 0..200");
  if (pose_steps < 0 || pose_steps > 50) return Invalid(error, "pose_steps must be in 0..50");
  if (points_per_frame < 20) return Invalid(error, "points_per_frame must be >= 20");
  if (scale_candidates.empty()) return Invalid(error, "scale_candidates must not be empty");
  if (search_passes < 1 || search_passes > 5)
    return Invalid(error, "search_passes must be in 1..5");
  if (final_starts < 1 || final_starts > 20) return Invalid(error, "final_starts must be in 1..20");
  if (!(search_frame_fraction > 0 && search_frame_fraction <= 1))
    return Invalid(error, "search_frame_fraction must be in (0, 1]");
  for (double c : fine_scale_factors)
    if (!(c >= 0.5 && c <= 2)) return Invalid(error, "fine_scale_factors must be in [0.5, 2]");
  for (double c : scale_candidates)
    if (!(c >= 0.3 && c <= 3)) return Invalid(error, "scale_candidates must be in [0.3, 3]");
  if (!(robust_scale_m > 0)) return Invalid(error, "robust_scale_m must be > 0");
  if (!(model_to_data_weight >= 0)) return Invalid(error, "model_to_data_weight must be >= 0");
  if (!(limit_weight >= 0)) return Invalid(error, "limit_weight must be >= 0");
  if (!(curl_prior_weight >= 0)) return Invalid(error, "curl_prior_weight must be >= 0");
  if (!(curl_prior_scale_rad >= 0)) return Invalid(error, "curl_prior_scale_rad must be >= 0");
  if (!(fd_step > 1e-6 && fd_step < 0.1)) return Invalid(error, "fd_step must be in (1e-6, 0.1)");
  if (!(max_step > 0 && max_step <= 0.5)) return Invalid(error, "max_step must be in (0, 0.5]");
  if (!(length_prior_weight >= 0) || !(size_prior_weight >= 0) || !(finger_prior_weight >= 0))
    return Invalid(error, "prior weights must be >= 0");
  if (!(tip_weight >= 0)) return Invalid(error, "tip_weight must be >= 0");
  for (double k : tip_surface_sigmas)
    if (!(k >= 0 && k <= 5)) return Invalid(error, "tip_surface_sigmas must be in [0, 5]");
  if (!(surface_border_tolerance_m >= 0))
    return Invalid(error, "surface_border_tolerance_m must be >= 0");
  if (!(surface_forearm_m >= 0 && surface_forearm_m <= 0.3))
    return Invalid(error, "surface_forearm_m must be in [0, 0.3]");
  if (!surface_mesh.positions.empty() && !palm_surface.empty())
    return Invalid(error, "surface_mesh and palm_surface exclude each other");
  for (const ModelGaussian& g : palm_surface) {
    if (!IsPalmBone(g.bone))
      return Invalid(error,
                     "palm_surface: Gaussians must ride on the wrist or a finger metacarpal");
    if (!(g.axes.minCoeff() > 0) || !g.axes.allFinite())
      return Invalid(error, "palm_surface: axes must be positive");
  }
  return true;
}

HandModel WithPalmSurface(const HandModel& model, const std::vector<ModelGaussian>& palm) {
  HandModel out = model;
  out.kind = GaussianKind::kAnisotropic;
  out.gaussians.clear();
  for (ModelGaussian g : model.gaussians) {
    if (IsPalmBone(g.bone)) continue;
    if (model.kind == GaussianKind::kIsotropic) {
      g.axes = Eigen::Vector3d::Constant(g.sigma);
      g.rotation = Eigen::Quaterniond::Identity();
    }
    out.gaussians.push_back(g);
  }
  out.gaussians.insert(out.gaussians.end(), palm.begin(), palm.end());
  return out;
}

Status PalmSurfaceFromModel(const HandModel& model, std::vector<ModelGaussian>* palm) {
  GH_CHECK(palm != nullptr, "output is null");
  if (model.kind != GaussianKind::kAnisotropic)
    return Status::Error("the palm surface model must be anisotropic (SAG)");
  palm->clear();
  for (const ModelGaussian& g : model.gaussians)
    if (IsPalmBone(g.bone)) palm->push_back(g);
  if (palm->empty()) return Status::Error("the palm surface model has no palm Gaussians");
  return Status::Ok();
}

Status MakeFitTracker(const HandModel& model, const FitOptions& options, const Dofs* initial_pose,
                      std::unique_ptr<Tracker>* out) {
  TrackerOptions o = options.tracker;
  o.guidance.enabled = options.forest != nullptr;
  GH_RETURN_IF_ERROR(Tracker::Create(model, o, options.forest, out));
  if (initial_pose != nullptr) GH_RETURN_IF_ERROR((*out)->Initialize(*initial_pose));
  return Status::Ok();
}

namespace {

// The segmentation of the data points. The forearm cut sits at the initial model's wrist;
// for a hand larger than the model that plane lies inside the palm and removes the palm
// heel, which pulls the fit to a shorter palm. Keep points behind it as far as the largest
// scale tried lengthens the palm (wrist to middle knuckle); the model's forearm stub
// explains the extra forearm points of smaller hands.
SegmentationOptions DataSegmentationOptions(const HandModel& initial, const FitOptions& options) {
  SegmentationOptions point_options = options.tracker.segmentation;
  double largest =
      *std::max_element(options.scale_candidates.begin(), options.scale_candidates.end());
  if (!options.fine_scale_factors.empty())
    largest *=
        *std::max_element(options.fine_scale_factors.begin(), options.fine_scale_factors.end());
  PoseKinematics rest;
  Skeleton(initial.skeleton).Compute(Dofs::Zero(), &rest);
  const double palm_m =
      (rest.world_from_bone[9].translation() - rest.world_from_bone[0].translation()).norm();
  point_options.wrist_margin_m +=
      std::max(0.0, largest - 1.0) * palm_m * options.cut_margin_factor;
  return point_options;
}

// The data of frame i tracked in pose `dofs` (initial model): its points, cut at the pose's
// wrist, and the uncut blob's silhouette; false when there is no hand or too few points.
Status FrameData(FitContext* fit, int i, const Dofs& dofs, PointFrame* pf, bool* ok) {
  const FitOptions& options = fit->options;
  const Frame& frame = fit->frames[i];
  *ok = false;
  PoseKinematics kin;
  Skeleton(fit->initial.skeleton).Compute(dofs, &kin);
  WristHint hint;
  hint.wrist_m = kin.world_from_bone[0].translation();
  hint.direction = (kin.world_from_bone[9].translation() - hint.wrist_m).normalized();
  HandSegmentation seg;
  GH_RETURN_IF_ERROR(fit->segmenter.Segment(frame.depth, frame.depth_camera, fit->point_options,
                                            options.tracker.wrist_hint_from_pose ? &hint : nullptr,
                                            &seg));
  if (!seg.found) return Status::Ok();
  BuildPointFrame(frame, seg, options.points_per_frame, pf);
  // The free-space term sees the blob before the forearm cut: the cut sits at the wrist of
  // the initial model's pose, and for a hand larger than the model it removes part of the
  // palm, which must not count as free space (that pulled a 1.15 hand to 1.056).
  SegmentationOptions uncut_options = options.tracker.segmentation;
  uncut_options.cut_forearm = false;
  uncut_options.score_candidates = false;  // the whole blob, forearm and all: not hand-shaped
  HandSegmentation uncut;
  GH_RETURN_IF_ERROR(
      fit->segmenter.Segment(frame.depth, frame.depth_camera, uncut_options, nullptr, &uncut));
  if (uncut.found) {
    PointFrame whole;
    BuildPointFrame(frame, uncut, 20, &whole);
    pf->mask = std::move(whole.mask);
    pf->distance_px = std::move(whole.distance_px);
  }
  *ok = pf->points.size() >= 20;
  return Status::Ok();
}

// Data preparation: tracks the frames with the initial model (the tracking energy) into
// out->poses and out->tracked, and keeps every frame with a hand and enough points as the
// fit's data, its tracked pose as the start.
Status PrepareFitData(FitContext* fit, FitSummary* out) {
  const FitOptions& options = fit->options;
  const std::vector<Frame>& frames = fit->frames;
  std::unique_ptr<Tracker> tracker;
  GH_RETURN_IF_ERROR(MakeFitTracker(fit->initial, options, fit->initial_pose, &tracker));
  const Skeleton initial_skeleton(fit->initial.skeleton);
  fit->data.reserve(frames.size());
  out->poses.assign(frames.size(), Dofs::Zero());
  out->tracked.assign(frames.size(), false);
  fit->point_options = DataSegmentationOptions(fit->initial, options);
  for (size_t i = 0; i < frames.size(); ++i) {
    const TrackResult r = tracker->Track(frames[i]);
    if (!r.status.ok()) return r.status.WithContext("frame " + std::to_string(i));
    out->poses[i] = r.dofs;
    if (!r.hand_found) continue;
    out->tracked[i] = true;
    PointFrame pf;
    bool ok = false;
    GH_RETURN_IF_ERROR(FrameData(fit, static_cast<int>(i), r.dofs, &pf, &ok));
    if (!ok) continue;
    pf.surface = fit->surface.get();
    FindTipTargets(fit->fit_base, initial_skeleton, r.dofs, &pf);
    fit->data.push_back(std::move(pf));
    fit->frame_of_data.push_back(static_cast<int>(i));
    fit->poses.push_back(r.dofs);
  }
  if (fit->data.size() < 2) return Status::Error("fewer than two frames with a hand to fit");
  return Status::Ok();
}

}  // namespace

Status FitHandModel(const std::vector<Frame>& frames, const HandModel& initial,
                    const Dofs* initial_pose, const FitOptions& options, FitSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("fit options: " + error);
  if (!initial.IsValid(&error)) return Status::Error("initial model: " + error);
  if (frames.empty()) return Status::Error("no frames to fit");
  // The model the fitting cost sees (the fitted model is always `initial` with the shape).
  const HandModel fit_base =
      options.palm_surface.empty() ? initial : WithPalmSurface(initial, options.palm_surface);
  if (!fit_base.IsValid(&error)) return Status::Error("palm_surface: " + error);
  FitContext fit(frames, initial, fit_base, initial_pose, options);
  if (!options.surface_mesh.positions.empty()) {
    fit.surface = std::make_unique<SurfaceTemplate>();
    GH_RETURN_IF_ERROR(BuildSurfaceTemplate(options.surface_mesh, fit_base,
                                            options.surface_forearm_m, fit.surface.get()));
  }
  FitSummary out;
  GH_RETURN_IF_ERROR(PrepareFitData(&fit, &out));

  // Each pass: the scale search, then the joint fit from its best candidates.
  HandShape shape;
  double current = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < options.search_passes; ++pass) {
    std::vector<ScaleCandidate> searched;
    GH_RETURN_IF_ERROR(SearchScale(&fit, &shape, &current, &searched, &out));
    FitFromStarts(&fit, std::move(searched), &shape, &current, &out);
  }

  // Reporting.
  out.shape = shape;
  out.model = ApplyHandShape(initial, shape);
  out.model.name = initial.name + "_fitted";
  for (int f = 0; f < fit.num_frames(); ++f) out.poses[fit.frame_of_data[f]] = fit.poses[f];
  out.energy_evaluations = fit.evaluations;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *summary = std::move(out);
  return Status::Ok();
}

}  // namespace gausshand

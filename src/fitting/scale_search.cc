// The search over the global scale of a fit (SearchScale). The cost is not convex in the
// scale (a smaller hand must also move towards the camera), so candidates on a grid are
// compared after re-tracking and a few joint steps, then refined between and around them.
#include <algorithm>
#include <cmath>
#include <limits>

#include "fitting/fitting_internal.h"

namespace gausshand {
namespace {

// One pass of the search: the best candidate so far and every candidate as compared.
class ScaleSearch {
 public:
  ScaleSearch(FitContext* fit, const HandShape& base)
      : fit_(*fit), options_(fit->options), n_(fit->num_frames()), best_shape_(base),
        best_poses_(fit->poses) {}

  // A few joint steps, so that finger factors and sizes adapt to a candidate's scale
  // before the candidates are compared (else long fingers pull the global scale up); keeps
  // the best candidate and its poses. Returns the candidate's cost.
  double KeepIfBetter(HandShape& candidate) {
    double c = fit_.TotalCost(candidate, fit_.poses);
    fit_.JointSteps(options_.search_iterations, &candidate, &fit_.poses, &c, nullptr);
    if (options_.search_frame_fraction < 1) c = fit_.SearchCost(candidate, fit_.poses);
    searched_.push_back({c, candidate, fit_.poses});
    if (c < best_cost_) {
      best_cost_ = c;
      best_shape_ = candidate;
      best_poses_ = fit_.poses;
    }
    return c;
  }

  // Coarse grid: every candidate re-tracks the frames with its scale (the tracker's poses
  // are much better starting points than rescaled ones) into *retracked[c]; unless
  // search_pooled_starts, the poses are then refined on the fitting cost and the candidate
  // compared (its cost into *costs).
  Status Coarse(const HandShape& search_base, const std::vector<Dofs>& tracked_poses,
                std::vector<double>* costs, std::vector<std::vector<Dofs>>* retracked) {
    for (double scale : options_.scale_candidates) {
      HandShape candidate = search_base;
      candidate.scale = scale;
      std::unique_ptr<Tracker> t;
      GH_RETURN_IF_ERROR(MakeFitTracker(ApplyHandShape(fit_.initial, candidate), options_,
                                        fit_.initial_pose, &t));
      int next = 0;
      for (size_t i = 0; i < fit_.frames.size() && next < n_; ++i) {
        const TrackResult r = t->Track(fit_.frames[i]);
        if (static_cast<int>(i) != fit_.frame_of_data[next]) continue;
        fit_.poses[next] = r.hand_found ? r.dofs : tracked_poses[next];
        ++next;
      }
      if (options_.search_pooled_starts) {
        retracked->push_back(fit_.poses);
        continue;
      }
      const HandModel model = ApplyHandShape(fit_.fit_base, candidate);
      const Skeleton sk(model.skeleton);
      for (int f = 0; f < n_; ++f) fit_.RefinePose(model, sk, f, options_.pose_steps);
      costs->push_back(KeepIfBetter(candidate));
    }
    return Status::Ok();
  }

  // Pooled starts: every candidate starts each frame from the best (on its own cost) of the
  // same pool: the initial tracking and every candidate's re-tracking, wrist translations
  // scaled about the camera centre to its scale. Candidates then differ by their scale, not
  // by which of them the tracker happened to put in a better basin on a frame. They are
  // compared with the fingertip term on the fingers found by every candidate (a tip found or
  // lost changes a frame's cost by more than neighbouring scales differ).
  void Pooled(const HandShape& search_base, double tracked_scale,
              const std::vector<Dofs>& tracked_poses,
              const std::vector<std::vector<Dofs>>& retracked, std::vector<double>* costs) {
    const int nc = static_cast<int>(options_.scale_candidates.size());
    std::vector<HandShape> cand_shape(nc);
    std::vector<std::vector<Dofs>> cand_poses(nc);
    std::vector<std::array<bool, kNumFingers>> common(n_);
    for (auto& c : common) c.fill(true);
    for (int c = 0; c < nc; ++c) {
      HandShape candidate = search_base;
      candidate.scale = options_.scale_candidates[c];
      const HandModel model = ApplyHandShape(fit_.fit_base, candidate);
      const Skeleton sk(model.skeleton);
      for (int f = 0; f < n_; ++f) {
        double best = std::numeric_limits<double>::infinity();
        for (int q = -1; q < nc; ++q) {
          Dofs start = q < 0 ? tracked_poses[f] : retracked[q][f];
          start.head<3>() *=
              candidate.scale / (q < 0 ? tracked_scale : options_.scale_candidates[q]);
          FindTipTargets(model, sk, start, &fit_.data[f]);
          const double cost = fit_.FrameCost(model, sk, f, start);
          if (cost < best) best = cost, fit_.poses[f] = start;
        }
        fit_.RefinePose(model, sk, f, options_.pose_steps);
      }
      double cost = fit_.TotalCost(candidate, fit_.poses);
      fit_.JointSteps(options_.search_iterations, &candidate, &fit_.poses, &cost, nullptr);
      const HandModel fitted = ApplyHandShape(fit_.fit_base, candidate);
      const Skeleton fitted_sk(fitted.skeleton);
      for (int f = 0; f < n_; ++f) {
        FindTipTargets(fitted, fitted_sk, fit_.poses[f], &fit_.data[f]);
        for (int k = 0; k < kNumFingers; ++k)
          common[f][k] = common[f][k] && fit_.data[f].tip_valid[k];
      }
      cand_shape[c] = candidate;
      cand_poses[c] = fit_.poses;
    }
    costs->assign(nc, 0.0);
    for (int c = 0; c < nc; ++c) {
      const HandModel model = ApplyHandShape(fit_.fit_base, cand_shape[c]);
      const Skeleton sk(model.skeleton);
      for (int f = 0; f < n_; ++f) {
        FindTipTargets(model, sk, cand_poses[c][f], &fit_.data[f]);
        for (int k = 0; k < kNumFingers; ++k)
          fit_.data[f].tip_valid[k] = fit_.data[f].tip_valid[k] && common[f][k];
      }
      (*costs)[c] = fit_.TotalCost(cand_shape[c], cand_poses[c]);
      if ((*costs)[c] < best_cost_) {
        best_cost_ = (*costs)[c];
        best_shape_ = cand_shape[c];
        best_poses_ = cand_poses[c];
      }
    }
  }

  // Between grid points: the vertex of the parabola through the best candidate's cost and
  // its neighbours' (in log scale), warm-started from the best candidate's shape and poses.
  void Interpolate(const std::vector<double>& costs) {
    const int nc = static_cast<int>(costs.size());
    const int k =
        static_cast<int>(std::min_element(costs.begin(), costs.end()) - costs.begin());
    if (k <= 0 || k + 1 >= nc) return;
    const double x0 = std::log(options_.scale_candidates[k - 1]);
    const double x1 = std::log(options_.scale_candidates[k]);
    const double x2 = std::log(options_.scale_candidates[k + 1]);
    const double c0 = costs[k - 1], c1 = costs[k], c2 = costs[k + 1];
    const double num = (x1 - x0) * (x1 - x0) * (c1 - c2) - (x1 - x2) * (x1 - x2) * (c1 - c0);
    const double den = (x1 - x0) * (c1 - c2) - (x1 - x2) * (c1 - c0);
    if (!(std::abs(den) > 0)) return;
    double x = x1 - 0.5 * num / den;
    x = std::clamp(x, 0.5 * (x0 + x1), 0.5 * (x1 + x2));
    const double factor = std::exp(x) / best_shape_.scale;
    best_shape_.scale = std::exp(x);
    const HandModel model = ApplyHandShape(fit_.fit_base, best_shape_);
    const Skeleton sk(model.skeleton);
    fit_.RescaleAndRefine(model, sk, best_poses_, factor);
    best_poses_ = fit_.poses;
    for (int f = 0; f < n_; ++f) FindTipTargets(model, sk, fit_.poses[f], &fit_.data[f]);
    best_cost_ = fit_.TotalCost(best_shape_, fit_.poses);
  }

  // Re-cuts the forearm at the best candidate's wrists: the first cut sat at the initial
  // model's, inside the palm of a larger hand and behind the palm heel of a smaller one.
  Status Recut() {
    const HandModel model = ApplyHandShape(fit_.fit_base, best_shape_);
    const Skeleton sk(model.skeleton);
    for (int f = 0; f < n_; ++f) {
      PoseKinematics kin;
      sk.Compute(fit_.poses[f], &kin);
      WristHint hint;
      hint.wrist_m = kin.world_from_bone[0].translation();
      hint.direction = (kin.world_from_bone[9].translation() - hint.wrist_m).normalized();
      HandSegmentation seg;
      const Frame& frame = fit_.frames[fit_.frame_of_data[f]];
      GH_RETURN_IF_ERROR(fit_.segmenter.Segment(frame.depth, frame.depth_camera,
                                                fit_.point_options, &hint, &seg));
      if (!seg.found) continue;
      PointFrame cut;
      BuildPointFrame(frame, seg, options_.points_per_frame, &cut);
      if (cut.points.size() >= 20) fit_.data[f].points = std::move(cut.points);
    }
    best_cost_ = options_.search_frame_fraction < 1 ? fit_.SearchCost(best_shape_, fit_.poses)
                                                     : fit_.TotalCost(best_shape_, fit_.poses);
    return Status::Ok();
  }

  // Fine search around the best candidate, warm-started from its shape and poses (wrist
  // translations scaled about the camera centre, so the projection is kept): the candidates
  // of the coarse search start from different pose basins, whose costs differ by more than
  // neighbouring scales do; these share one.
  void Fine() {
    const HandShape coarse = best_shape_;
    const std::vector<Dofs> coarse_poses = best_poses_;
    for (double factor : options_.fine_scale_factors) {
      HandShape candidate = coarse;
      candidate.scale = coarse.scale * factor;
      if (!candidate.IsValid(nullptr)) continue;
      const HandModel model = ApplyHandShape(fit_.fit_base, candidate);
      const Skeleton sk(model.skeleton);
      fit_.RescaleAndRefine(model, sk, coarse_poses, factor);
      KeepIfBetter(candidate);
    }
  }

  const HandShape& best_shape() const { return best_shape_; }
  double best_cost() const { return best_cost_; }
  const std::vector<Dofs>& best_poses() const { return best_poses_; }
  std::vector<ScaleCandidate>& searched() { return searched_; }

 private:
  FitContext& fit_;
  const FitOptions& options_;
  const int n_;
  HandShape best_shape_;
  double best_cost_ = std::numeric_limits<double>::infinity();
  std::vector<Dofs> best_poses_;
  std::vector<ScaleCandidate> searched_;
};

}  // namespace

Status SearchScale(FitContext* fit, HandShape* shape, double* current,
                   std::vector<ScaleCandidate>* searched, FitSummary* out) {
  const FitOptions& options = fit->options;
  // Later passes search the scale with the previous pass's finger, length and size factors.
  const HandShape search_base = *shape;
  const double tracked_scale = shape->scale;
  const std::vector<Dofs> tracked_poses = fit->poses;
  ScaleSearch search(fit, search_base);
  std::vector<double> costs;
  std::vector<std::vector<Dofs>> retracked;
  GH_RETURN_IF_ERROR(search.Coarse(search_base, tracked_poses, &costs, &retracked));
  if (options.search_pooled_starts)
    search.Pooled(search_base, tracked_scale, tracked_poses, retracked, &costs);
  out->search_costs = costs;
  if (options.search_interpolate) search.Interpolate(costs);
  fit->poses = search.best_poses();
  if (options.recut_after_search) GH_RETURN_IF_ERROR(search.Recut());
  search.Fine();
  fit->poses = search.best_poses();
  *shape = search.best_shape();
  *current = search.best_cost();
  *searched = std::move(search.searched());
  return Status::Ok();
}

}  // namespace gausshand

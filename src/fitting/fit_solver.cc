// The costs of a fit and its two least-squares fits, both on the project's one damped
// least-squares loop (optimizer/least_squares.h): one frame's pose (RefineFramePose) and the
// joint fit of the shape and every frame's pose (FitContext::JointSteps).
#include <algorithm>
#include <cmath>
#include <limits>

#include "fitting/fitting_internal.h"
#include "gausshand/optimizer/least_squares.h"

namespace gausshand {

double FitContext::FrameCost(const HandModel& model, const Skeleton& sk, int f, const Dofs& d) {
  Eigen::VectorXd r;
  FrameResiduals(model, sk, d, data[f], options, &work, &r);
  ++evaluations;
  return r.squaredNorm();
}

double FitContext::PriorWeight(int k) const {
  if (k < 1) return 0.0;
  if (k < 1 + kNumFingers) return options.finger_prior_weight;
  if (k < 1 + kNumFingers + kNumLengthBones) return options.length_prior_weight;
  return options.size_prior_weight;
}

Eigen::VectorXd FitContext::PriorResiduals(const HandShape& shape) const {
  const Eigen::VectorXd x = shape.ToLogVector();
  Eigen::VectorXd p(kNumShapeParameters);
  for (int k = 0; k < kNumShapeParameters; ++k) p[k] = std::sqrt(PriorWeight(k)) * x[k];
  return p;
}

double FitContext::TotalCost(const HandShape& shape, const std::vector<Dofs>& p) {
  const HandModel model = ApplyHandShape(fit_base, shape);
  const Skeleton sk(model.skeleton);
  const int n = num_frames();
  double c = 0;
  for (int f = 0; f < n; ++f) c += FrameCost(model, sk, f, p[f]);
  return c / n + PriorResiduals(shape).squaredNorm();
}

double FitContext::SearchCost(const HandShape& shape, const std::vector<Dofs>& p) {
  const HandModel model = ApplyHandShape(fit_base, shape);
  const Skeleton sk(model.skeleton);
  const int n = num_frames();
  std::vector<double> c(n);
  for (int f = 0; f < n; ++f) {
    FindTipTargets(model, sk, p[f], &data[f]);
    c[f] = FrameCost(model, sk, f, p[f]);
  }
  std::sort(c.begin(), c.end());
  const int keep = std::max(1, static_cast<int>(std::ceil(options.search_frame_fraction * n)));
  double sum = 0;
  for (int f = 0; f < keep; ++f) sum += c[f];
  return sum / keep + PriorResiduals(shape).squaredNorm();
}

void FitContext::FindAllTargets(const HandShape& shape, const std::vector<Dofs>& p) {
  const HandModel model = ApplyHandShape(fit_base, shape);
  const Skeleton sk(model.skeleton);
  for (int f = 0; f < num_frames(); ++f) FindTipTargets(model, sk, p[f], &data[f]);
}

void FitContext::RefinePose(const HandModel& model, const Skeleton& sk, int f, int steps) {
  evaluations += RefineFramePose(model, sk, options, steps, &data[f], &poses[f], &work);
}

void FitContext::RescaleAndRefine(const HandModel& model, const Skeleton& sk,
                                  const std::vector<Dofs>& from, double factor) {
  for (int f = 0; f < num_frames(); ++f) {
    poses[f] = from[f];
    poses[f].head<3>() *= factor;
    RefinePose(model, sk, f, options.pose_steps);
  }
}

namespace {

// Forward-difference steps of the pose DOFs: 0.1 mm for the translation, 1e-3 rad else.
double PoseDifferenceStep(int k) { return k < 3 ? 1e-4 : 1e-3; }

// One frame's pose: |FrameResiduals|^2 over the 26 DOFs, Jacobian by forward differences,
// the fingertip targets re-found at every linearization.
class FramePoseProblem : public LeastSquaresProblem<Dofs> {
 public:
  FramePoseProblem(const HandModel& model, const Skeleton& sk, const FitOptions& options,
                   PointFrame* frame, std::vector<WorldGaussian>* work)
      : model_(model), sk_(sk), options_(options), frame_(frame), work_(work) {}

  int NumTangent() const override { return kNumDofs; }
  double Linearize(const Dofs& d, NormalEquations* eq) override {
    FindTipTargets(model_, sk_, d, frame_);
    FrameResiduals(model_, sk_, d, *frame_, options_, work_, &r0_);
    Eigen::MatrixXd J(r0_.size(), kNumDofs);
    for (int k = 0; k < kNumDofs; ++k) {
      Dofs step = Dofs::Zero();
      step[k] = PoseDifferenceStep(k);
      FrameResiduals(model_, sk_, ApplyStep(d, step), *frame_, options_, work_, &r1_);
      J.col(k) = (r1_ - r0_) / step[k];
    }
    evaluations += kNumDofs + 1;
    eq->A = J.transpose() * J;
    eq->g = J.transpose() * r0_;
    return r0_.squaredNorm();
  }
  double Evaluate(const Dofs& d) override {
    FrameResiduals(model_, sk_, d, *frame_, options_, work_, &r1_);
    ++evaluations;
    return r1_.squaredNorm();
  }
  bool Plus(const Dofs& d, const Eigen::VectorXd& delta, Dofs* out) override {
    *out = ApplyStep(d, Dofs(delta));
    return true;
  }

  int evaluations = 0;

 private:
  const HandModel& model_;
  const Skeleton& sk_;
  const FitOptions& options_;
  PointFrame* frame_;
  std::vector<WorldGaussian>* work_;
  Eigen::VectorXd r0_, r1_;
};

// The shape and every frame's pose: the joint problem's parameters.
struct ShapeAndPoses {
  HandShape shape;
  std::vector<Dofs> poses;
};

// Joint Levenberg-Marquardt over the shape (26 log parameters) and all poses (26 DOFs per
// frame): forward-difference Jacobian, block structure (a frame's residuals depend on the
// shape and on its own pose only), dense normal equations (26 (n + 1) unknowns). The cost
// is FitContext::TotalCost, with the fingertip targets re-found at every linearization
// (ICP-like). Shape parameters the options do not fit (sizes, unless fit_sizes) have no
// Jacobian column and are held by a unit regularization.
class JointProblem : public LeastSquaresProblem<ShapeAndPoses> {
 public:
  JointProblem(FitContext* fit, std::vector<FitIteration>* records)
      : fit_(*fit), records_(records), n_(fit->num_frames()) {}

  int NumTangent() const override { return kNumShapeParameters + kNumDofs * n_; }

  double Linearize(const ShapeAndPoses& x, NormalEquations* eq) override {
    const FitOptions& options = fit_.options;
    const int active =
        options.fit_sizes ? kNumShapeParameters : 1 + kNumFingers + kNumLengthBones;
    const int m = NumTangent();
    const double wf = 1.0 / std::sqrt(double(n_));
    const Eigen::VectorXd xs = x.shape.ToLogVector();
    const HandModel model = ApplyHandShape(fit_.fit_base, x.shape);
    const Skeleton sk(model.skeleton);
    for (int f = 0; f < n_; ++f) FindTipTargets(model, sk, x.poses[f], &fit_.data[f]);
    const double current = fit_.TotalCost(x.shape, x.poses);
    std::vector<Eigen::VectorXd> r0(n_);
    for (int f = 0; f < n_; ++f) {
      FrameResiduals(model, sk, x.poses[f], fit_.data[f], options, &fit_.work, &r0[f]);
      r0[f] *= wf;
    }
    std::vector<Eigen::MatrixXd> js(n_), jp(n_);
    for (int f = 0; f < n_; ++f) {
      js[f] = Eigen::MatrixXd::Zero(r0[f].size(), kNumShapeParameters);
      jp[f] = Eigen::MatrixXd::Zero(r0[f].size(), kNumDofs);
    }
    Eigen::VectorXd r;
    for (int k = 0; k < active; ++k) {
      Eigen::VectorXd xp = xs;
      xp[k] += options.fd_step;
      const HandModel mk = ApplyHandShape(fit_.fit_base, HandShape::FromLogVector(xp));
      const Skeleton sk_k(mk.skeleton);
      for (int f = 0; f < n_; ++f) {
        FrameResiduals(mk, sk_k, x.poses[f], fit_.data[f], options, &fit_.work, &r);
        js[f].col(k) = (wf * r - r0[f]) / options.fd_step;
      }
      fit_.evaluations += n_;
    }
    for (int f = 0; f < n_; ++f) {
      for (int k = 0; k < kNumDofs; ++k) {
        Dofs step = Dofs::Zero();
        step[k] = PoseDifferenceStep(k);
        FrameResiduals(model, sk, ApplyStep(x.poses[f], step), fit_.data[f], options, &fit_.work,
                       &r);
        jp[f].col(k) = (wf * r - r0[f]) / step[k];
      }
      fit_.evaluations += kNumDofs;
    }
    // Normal equations, as A delta = b with b = -g.
    Eigen::MatrixXd& A = eq->A;
    A = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(m);
    const Eigen::VectorXd pr = fit_.PriorResiduals(x.shape);
    // Prior: d/dx_k of sqrt(w_k) x_k is sqrt(w_k).
    for (int k = 0; k < kNumShapeParameters; ++k) {
      A(k, k) += fit_.PriorWeight(k);
      b[k] -= std::sqrt(fit_.PriorWeight(k)) * pr[k];
    }
    for (int f = 0; f < n_; ++f) {
      const int o = kNumShapeParameters + kNumDofs * f;
      A.topLeftCorner(kNumShapeParameters, kNumShapeParameters) += js[f].transpose() * js[f];
      A.block(o, o, kNumDofs, kNumDofs) += jp[f].transpose() * jp[f];
      const Eigen::MatrixXd c = js[f].transpose() * jp[f];
      A.block(0, o, kNumShapeParameters, kNumDofs) += c;
      A.block(o, 0, kNumDofs, kNumShapeParameters) += c.transpose();
      b.head(kNumShapeParameters) -= js[f].transpose() * r0[f];
      b.segment(o, kNumDofs) -= jp[f].transpose() * r0[f];
    }
    eq->g = -b;
    eq->extra_diagonal = Eigen::VectorXd::Zero(m);
    for (int k = active; k < kNumShapeParameters; ++k) eq->extra_diagonal[k] = 1.0;
    return current;
  }

  double Evaluate(const ShapeAndPoses& x) override { return fit_.TotalCost(x.shape, x.poses); }

  // The shape step is scaled so that no log parameter moves by more than max_step (the
  // poses' with it); pose steps are clamped per DOF as well (1 cm, 0.1 rad global, 0.2 rad
  // per finger DOF): a finger DOF the data hardly constrains (a hidden phalanx) otherwise
  // takes a Gauss-Newton step of radians at small damping, and the step fails.
  bool Plus(const ShapeAndPoses& x, const Eigen::VectorXd& step, ShapeAndPoses* out) override {
    Eigen::VectorXd delta = step;
    Eigen::VectorXd ds = delta.head(kNumShapeParameters);
    const double biggest = ds.cwiseAbs().maxCoeff();
    if (biggest > fit_.options.max_step) delta *= fit_.options.max_step / biggest;
    ds = delta.head(kNumShapeParameters);
    for (int f = 0; f < n_; ++f)
      for (int k = 0; k < kNumDofs; ++k) {
        const double limit = k < 3 ? 0.01 : (k < 6 ? 0.1 : 0.2);
        double& v = delta[kNumShapeParameters + kNumDofs * f + k];
        v = std::clamp(v, -limit, limit);
      }
    out->shape = HandShape::FromLogVector(x.shape.ToLogVector() + ds);
    if (!out->shape.IsValid(nullptr)) return false;
    out->poses.resize(n_);
    for (int f = 0; f < n_; ++f) {
      const Dofs pose_step = delta.segment(kNumShapeParameters + kNumDofs * f, kNumDofs);
      out->poses[f] = ApplyStep(x.poses[f], pose_step);
    }
    last_step_ = ds.cwiseAbs().maxCoeff();
    return true;
  }

  void OnIteration(const ShapeAndPoses& x, const LeastSquaresIteration& it) override {
    if (records_ == nullptr) return;
    FitIteration record;
    record.start_objective = it.start_cost;
    record.objective = it.cost;
    record.step = it.accepted ? last_step_ : 0.0;
    record.scale = x.shape.scale;
    records_->push_back(record);
  }

 private:
  FitContext& fit_;
  std::vector<FitIteration>* records_;
  const int n_;
  double last_step_ = 0.0;
};

}  // namespace

int RefineFramePose(const HandModel& model, const Skeleton& sk, const FitOptions& options,
                    int steps, PointFrame* frame, Dofs* pose, std::vector<WorldGaussian>* work) {
  FramePoseProblem problem(model, sk, options, frame, work);
  LeastSquaresOptions o;
  o.max_iterations = steps;
  o.max_attempts = 6;
  o.initial_damping = 1e-3;
  o.damping_increase = 10;
  o.damping_decrease = 0.3;
  o.min_damping = 1e-6;
  o.diagonal_floor = 1e-6;
  const Status status = MinimizeLeastSquares(o, &problem, pose, nullptr);
  GH_CHECK(status.ok(), status.message());
  return problem.evaluations;
}

std::string FitContext::JointSteps(int iterations, HandShape* shape, std::vector<Dofs>* p,
                                   double* current, std::vector<FitIteration>* records) {
  if (iterations == 0) return "finished 0 iterations";
  JointProblem problem(this, records);
  ShapeAndPoses x{*shape, *p};
  LeastSquaresOptions o;
  o.max_iterations = iterations;
  o.max_attempts = 10;
  o.initial_damping = 1e-3;
  // Each step starts from a small damping: the correspondences and tip targets were just
  // re-found, so a step that failed on the last ones says little about this one.
  o.iteration_start_max_damping = 1e-2;
  o.damping_increase = 10;
  o.damping_decrease = 0.3;
  o.min_damping = 1e-7;
  o.diagonal_floor = 1e-12;
  LeastSquaresSummary summary;
  const Status status = MinimizeLeastSquares(o, &problem, &x, &summary);
  GH_CHECK(status.ok(), status.message());
  *shape = std::move(x.shape);
  *p = std::move(x.poses);
  *current = summary.final_cost;
  if (summary.termination == LeastSquaresTermination::kNoImprovingStep)
    return "converged after " + std::to_string(summary.iterations) +
           " iterations (no improving step)";
  return "finished " + std::to_string(iterations) + " iterations";
}

void FitFromStarts(FitContext* fit, std::vector<ScaleCandidate> searched, HandShape* shape,
                   double* current, FitSummary* out) {
  const FitOptions& options = fit->options;
  fit->FindAllTargets(*shape, fit->poses);
  // A candidate's cost after a few steps ranks the pose basins its re-tracking found as much
  // as its scale, and a close second often converges lower.
  std::sort(searched.begin(), searched.end(),
            [](const ScaleCandidate& a, const ScaleCandidate& b) { return a.cost < b.cost; });
  std::vector<ScaleCandidate> starts = {{0.0, *shape, fit->poses}};
  for (const ScaleCandidate& c : searched)
    if (static_cast<int>(starts.size()) < options.final_starts &&
        std::abs(c.shape.scale - shape->scale) > 1e-9)
      starts.push_back(c);
  double best_final = std::numeric_limits<double>::infinity();
  HandShape best_shape = *shape;
  std::vector<Dofs> best_final_poses = fit->poses;
  for (ScaleCandidate& start : starts) {
    fit->FindAllTargets(start.shape, start.poses);
    double c = fit->TotalCost(start.shape, start.poses);
    std::vector<FitIteration> records;
    const std::string message =
        fit->JointSteps(options.iterations, &start.shape, &start.poses, &c, &records);
    if (c < best_final) {
      best_final = c;
      best_shape = start.shape;
      best_final_poses = start.poses;
      out->initial_objective = records.empty() ? c : records.front().start_objective;
      out->iterations = records;
      out->message = message;
    }
  }
  *shape = best_shape;
  fit->poses = best_final_poses;
  *current = best_final;
  out->final_objective = *current;
}

}  // namespace gausshand

#include "gausshand/detection/pose_fit.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "gausshand/core/rotation.h"
#include "gausshand/optimizer/least_squares.h"

namespace gausshand {

bool PoseFitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { return Invalid(error, "pose fit options: " + m); };
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(prior_weight >= 0)) return fail("prior_weight must be >= 0");
  if (!AllFinite(prior)) return fail("prior must be finite");
  if (!(initial_lambda > 0)) return fail("initial_lambda must be > 0");
  if (!(function_tolerance >= 0)) return fail("function_tolerance must be >= 0");
  return true;
}

PoseFitOptions DetectionPoseFitDefaults() {
  PoseFitOptions o;
  for (int f = 1; f < kNumFingers; ++f) {
    const int k = FingerDof(f);
    o.prior[k] = 0.6;
    o.prior[k + 2] = 0.8;
    o.prior[k + 3] = 0.5;
  }
  return o;
}

bool DetectionFitOptions::IsValid(std::string* error) const {
  if (!fit.IsValid(error)) return false;
  if (!(palm_weight >= 0 && fingertip_weight >= 0 && base_weight >= 0 && forearm_weight >= 0))
    return Invalid(error, "detection fit options: weights must be >= 0");
  if (min_points < 1) return Invalid(error, "detection fit options: min_points must be >= 1");
  return true;
}

PointTarget JointTarget(const Skeleton& skeleton, int joint, const Eigen::Vector3d& target_m, double weight) {
  PoseKinematics rest;
  skeleton.Compute(Dofs::Zero(), &rest);
  const HandJoints joints = ComputeJoints(skeleton, rest, DefaultJointRadii());
  PointTarget t;
  t.bone = BoneOfJoint(joint);
  t.point_in_bone = rest.world_from_bone[t.bone].inverse() * joints.positions[joint];
  t.target_m = target_m;
  t.weight = weight;
  return t;
}

namespace {

// A pose and its forward kinematics (the problem's parameters, so that the kinematics of an
// accepted candidate are not computed again).
struct PosedDofs {
  Dofs dofs = Dofs::Zero();
  PoseKinematics kin;
};

// The columns of a point Jacobian on bone b that can be non-zero, ascending: the translation,
// the global rotation and the DOFs of the bone's chain (at most 10 of the 26).
const std::array<std::vector<int>, kNumBones>& MovingDofs() {
  static const std::array<std::vector<int>, kNumBones> table = [] {
    std::array<std::vector<int>, kNumBones> t;
    for (int b = 0; b < kNumBones; ++b) {
      t[b] = {0, 1, 2, 3, 4, 5};
      for (int k = 6; k < kNumDofs; ++k)
        for (int a = b; a > 0; a = BoneParent(a))
          if (BoneOfDof(k) == a) t[b].push_back(k);
    }
    return t;
  }();
  return table;
}

// sum_t w_t |T_bone(t) p_t - target_t|^2 + prior_weight sum_{k >= 6} (theta_k - prior_k)^2,
// on the 26 DOFs, rotations stepped as left increments (ApplyStep), finger DOFs clamped into
// their limits when `respect_limits`.
class PointFitProblem : public LeastSquaresProblem<PosedDofs, kNumDofs> {
 public:
  PointFitProblem(const Skeleton& skeleton, const std::vector<PointTarget>& targets,
                  const PoseFitOptions& options)
      : skeleton_(skeleton), targets_(targets), options_(options) {}

  // The cost at x (x.kin computed); *sum_sq_m2: the unweighted sum of squared distances.
  double Cost(const PosedDofs& x, double* sum_sq_m2) const {
    double c = 0, sq = 0;
    for (const PointTarget& t : targets_) {
      const double e2 = (x.kin.world_from_bone[t.bone] * t.point_in_bone - t.target_m).squaredNorm();
      c += t.weight * e2;
      sq += e2;
    }
    for (int i = 6; i < kNumDofs; ++i)
      c += options_.prior_weight * (x.dofs[i] - options_.prior[i]) * (x.dofs[i] - options_.prior[i]);
    if (sum_sq_m2) *sum_sq_m2 = sq;
    return c;
  }

  double Linearize(const PosedDofs& x, NormalEquations* eq) override {
    eq->A.setZero();
    eq->g.setZero();
    // A += w J^T J and g += w J^T r over the Jacobian's non-zero columns only (the upper
    // triangle, mirrored below): a tenth of the dense product's work.
    for (const PointTarget& t : targets_) {
      const Eigen::Vector3d p = x.kin.world_from_bone[t.bone] * t.point_in_bone;
      skeleton_.PointJacobian(x.kin, t.bone, p, &jp_);
      const Eigen::Vector3d r = p - t.target_m;
      const std::vector<int>& cols = MovingDofs()[t.bone];
      for (size_t a = 0; a < cols.size(); ++a) {
        const int i = cols[a];
        const Eigen::Vector3d wj = t.weight * jp_.col(i);
        eq->g[i] += wj.dot(r);
        for (size_t b = a; b < cols.size(); ++b) eq->A(i, cols[b]) += wj.dot(jp_.col(cols[b]));
      }
    }
    for (int i = 0; i < kNumDofs; ++i)
      for (int j = 0; j < i; ++j) eq->A(i, j) = eq->A(j, i);
    for (int i = 6; i < kNumDofs; ++i) {
      eq->A(i, i) += options_.prior_weight;
      eq->g[i] += options_.prior_weight * (x.dofs[i] - options_.prior[i]);
    }
    return Cost(x, nullptr);
  }
  double Evaluate(const PosedDofs& x) override { return Cost(x, nullptr); }
  bool Plus(const PosedDofs& x, const Vector& delta, PosedDofs* out) override {
    out->dofs = ApplyStep(x.dofs, delta);
    if (options_.respect_limits) out->dofs = skeleton_.Clamp(out->dofs);
    skeleton_.Compute(out->dofs, &out->kin);
    return true;
  }

 private:
  const Skeleton& skeleton_;
  const std::vector<PointTarget>& targets_;
  const PoseFitOptions& options_;
  Eigen::Matrix<double, 3, kNumDofs> jp_;
};

}  // namespace

LeastSquaresOptions PoseFitOptions::Solver() const {
  LeastSquaresOptions o;
  o.max_iterations = max_iterations;
  o.max_attempts = 10;
  o.initial_damping = initial_lambda;
  o.damping_increase = 4;
  o.damping_increase_invalid = 10;
  o.damping_decrease = 1;
  o.damping_decrease_divisor = 3;
  o.min_damping = 1e-12;
  o.damping_form = DampingForm::kMarquardt;
  o.diagonal_floor = 1e-9;
  o.function_tolerance = function_tolerance;
  return o;
}

Status FitPoseToPoints(const Skeleton& skeleton, const std::vector<PointTarget>& targets,
                       const PoseFitOptions& options, Dofs* pose, PoseFitSummary* summary) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (targets.empty()) return Status::Error("pose fit: no targets");
  if (!AllFinite(*pose)) return Status::Error("pose fit: the start pose is not finite");
  for (const PointTarget& t : targets) {
    if (t.bone < 0 || t.bone >= kNumBones) return Status::Error("pose fit: target bone out of range");
    if (!t.point_in_bone.allFinite() || !t.target_m.allFinite() || !(t.weight >= 0))
      return Status::Error("pose fit: target is not finite or has a negative weight");
  }
  PointFitProblem problem(skeleton, targets, options);
  PosedDofs x;
  x.dofs = options.respect_limits ? skeleton.Clamp(*pose) : *pose;
  skeleton.Compute(x.dofs, &x.kin);
  LeastSquaresSummary ls;
  GH_RETURN_IF_ERROR(MinimizeLeastSquares(options.Solver(), &problem, &x, &ls));
  PoseFitSummary s;
  s.iterations = ls.iterations;
  s.initial_cost = ls.initial_cost;
  double sq = 0;
  s.final_cost = problem.Cost(x, &sq);
  s.rms_error_m = std::sqrt(sq / targets.size());
  s.termination = ls.termination;
  s.converged = ls.converged();
  s.message = s.converged ? "converged" : "iteration limit reached";
  *pose = x.dofs;
  if (summary) *summary = s;
  return Status::Ok();
}

namespace {

// Weighted rigid alignment (Kabsch/Umeyama without scale): R, t minimizing
// sum w |R a + t - b|^2.
void WeightedKabsch(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                    const std::vector<double>& w, Eigen::Matrix3d* R, Eigen::Vector3d* t) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  double ws = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ca += w[i] * a[i];
    cb += w[i] * b[i];
    ws += w[i];
  }
  ca /= ws;
  cb /= ws;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) S += w[i] * (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  *R = svd.matrixV() * D * svd.matrixU().transpose();
  *t = cb - *R * ca;
}

// Finger configurations tried as starts: open, half curled, fist (radians).
Dofs FingerConfiguration(int which) {
  Dofs d = Dofs::Zero();
  const double mcp[3] = {0.0, 0.6, 1.2}, pip[3] = {0.0, 0.8, 1.5}, dip[3] = {0.0, 0.5, 0.9};
  for (int f = 1; f < kNumFingers; ++f) {
    const int k = FingerDof(f);
    d[k] = mcp[which];
    d[k + 2] = pip[which];
    d[k + 3] = dip[which];
  }
  d[8] = 0.4 * which;
  d[9] = 0.4 * which;
  return d;
}

}  // namespace

Status FitPoseToDetections(const Skeleton& skeleton, const HandDetections& detections,
                           const DetectionFitOptions& options, Dofs* pose, PoseFitSummary* summary) {
  std::vector<Dofs> poses;
  std::vector<PoseFitSummary> summaries;
  GH_RETURN_IF_ERROR(FitPosesToDetections(skeleton, detections, options, &poses, &summaries));
  *pose = poses.front();
  if (summary) *summary = summaries.front();
  return Status::Ok();
}

Status FitPosesToDetections(const Skeleton& skeleton, const HandDetections& detections,
                            const DetectionFitOptions& options, std::vector<Dofs>* poses,
                            std::vector<PoseFitSummary>* summaries) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!detections.palm.found) return Status::Error("detection fit: no palm detected");

  std::vector<PointTarget> targets;
  targets.push_back(JointTarget(skeleton, kPalm, detections.palm.position_m,
                                options.palm_weight * std::max(0.2, detections.palm.confidence)));
  int num_points = 1;
  PoseKinematics rest;
  skeleton.Compute(Dofs::Zero(), &rest);
  const HandJoints rest_joints = ComputeJoints(skeleton, rest, DefaultJointRadii());
  auto bone_point = [&](int bone, const Eigen::Vector3d& world_rest, const Eigen::Vector3d& target, double w) {
    PointTarget t;
    t.bone = bone;
    t.point_in_bone = rest.world_from_bone[bone].inverse() * world_rest;
    t.target_m = target;
    t.weight = w;
    return t;
  };
  for (int f = 0; f < kNumFingers; ++f) {
    const PartDetection& tip = detections.fingertips[f];
    if (tip.found) {
      targets.push_back(JointTarget(skeleton, FingertipJoints()[f], tip.position_m,
                                    options.fingertip_weight * tip.confidence));
      ++num_points;
    }
    const PartDetection& base = detections.finger_bases[f];
    if (base.found) {
      const int proximal = f == 0 ? kThumbProximal : kIndexProximal + 5 * (f - 1);
      const Eigen::Vector3d at = f == 0 ? rest_joints.positions[proximal]
                                        : 0.5 * (rest_joints.positions[proximal] + rest_joints.positions[proximal + 1]);
      targets.push_back(bone_point(BoneOfJoint(proximal), at, base.position_m, options.base_weight * base.confidence));
      ++num_points;
    }
    const PartDetection& centre = detections.tip_centres[f];
    if (centre.found) {
      // The tip part's centre: the DIP joint (thumb: middle of the distal phalanx).
      const Eigen::Vector3d at =
          f == 0 ? 0.5 * (rest_joints.positions[kThumbDistal] + rest_joints.positions[kThumbTip])
                 : rest_joints.positions[kIndexDistal + 5 * (f - 1)];
      const int bone = f == 0 ? BoneOfJoint(kThumbDistal) : BoneOfJoint(kIndexDistal + 5 * (f - 1));
      targets.push_back(bone_point(bone, at, centre.position_m, options.base_weight * centre.confidence));
    }
  }
  if (detections.forearm.found && options.forearm_weight > 0) {
    const Eigen::Vector3d at = rest.world_from_bone[0] * Eigen::Vector3d(0, 0, options.forearm_distance_m);
    targets.push_back(bone_point(0, at, detections.forearm.position_m,
                                 options.forearm_weight * detections.forearm.confidence));
  }
  if (num_points < options.min_points)
    return Status::Error("detection fit: only " + std::to_string(num_points) + " points detected, need " +
                         std::to_string(options.min_points));

  std::vector<std::pair<Dofs, PoseFitSummary>> results;
  for (int config = 0; config < 3; ++config) {
    Dofs start = FingerConfiguration(config);
    PoseKinematics kin;
    skeleton.Compute(start, &kin);
    std::vector<Eigen::Vector3d> a, b;
    std::vector<double> w;
    for (const PointTarget& t : targets) {
      a.push_back(kin.world_from_bone[t.bone] * t.point_in_bone);
      b.push_back(t.target_m);
      w.push_back(std::max(t.weight, 1e-6));
    }
    Eigen::Matrix3d R;
    Eigen::Vector3d tr;
    WeightedKabsch(a, b, w, &R, &tr);
    // At zero global DOFs the wrist frame is the camera frame, so x = R x0 + t.
    start.segment<3>(0) = tr;
    start.segment<3>(3) = LogSO3(R);
    PoseFitSummary s;
    GH_RETURN_IF_ERROR(FitPoseToPoints(skeleton, targets, options.fit, &start, &s));
    results.push_back({start, s});
  }
  // Best first; ties keep the start order.
  std::stable_sort(results.begin(), results.end(),
                   [](const auto& a, const auto& b) { return a.second.final_cost < b.second.final_cost; });
  poses->clear();
  summaries->clear();
  for (const auto& [p, s] : results) {
    poses->push_back(p);
    summaries->push_back(s);
  }
  return Status::Ok();
}

}  // namespace gausshand

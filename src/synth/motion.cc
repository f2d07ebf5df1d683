#include "gausshand/synth/motion.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gausshand/core/rotation.h"
#include "gausshand/optimizer/least_squares.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/synth/sensor_noise.h"

namespace gausshand {
namespace {

constexpr double kDeg = M_PI / 180.0;

enum Kind {
  kAdbadd, kFingercount, kFingerwave, kFlexex1, kPinch, kRandom, kTigergrasp, kFast, kGestures, kPoses
};

// Finger angles in degrees: MCP flexion, MCP abduction, PIP flexion, DIP flexion (the DOF
// order of one finger). Positive abduction moves a finger towards the thumb.
struct FingerAngles {
  double mcp, abd, pip, dip;
};
constexpr FingerAngles kStraight[5] = {{0, 0, 0, 0}, {4, 6, 4, 2}, {4, 0, 4, 2}, {4, -5, 4, 2}, {4, -10, 4, 2}};
constexpr FingerAngles kTogether[5] = {{0, 0, 0, 0}, {4, -7, 4, 2}, {4, -2, 4, 2}, {4, 5, 4, 2}, {4, 10, 4, 2}};
constexpr FingerAngles kSpread[5] = {{0, 0, 0, 0}, {4, 16, 4, 2}, {4, 3, 4, 2}, {4, -13, 4, 2}, {4, -20, 4, 2}};
constexpr FingerAngles kCurled[5] = {{0, 0, 0, 0}, {82, 0, 100, 62}, {85, 0, 100, 65}, {85, -2, 98, 62}, {82, -4, 95, 60}};
constexpr FingerAngles kClaw[5] = {{0, 0, 0, 0}, {8, 4, 95, 75}, {8, 0, 98, 78}, {8, -4, 95, 75}, {8, -8, 92, 72}};
constexpr FingerAngles kRelaxed[5] = {{0, 0, 0, 0}, {35, 2, 45, 28}, {40, 0, 50, 30}, {45, -3, 55, 32}, {50, -6, 55, 32}};
constexpr FingerAngles kPinchIndex = {38, 4, 48, 28};  // start of the IK for pinch / ok

// Thumb angles (degrees): CMC flexion, CMC abduction, MCP flexion, IP flexion.
constexpr double kThumbOpen[4] = {0, 10, 0, 5};

void SetFinger(int finger, const FingerAngles& a, Dofs* d) {
  const int k = FingerDof(finger);
  (*d)[k + 0] = a.mcp * kDeg;
  (*d)[k + 1] = a.abd * kDeg;
  (*d)[k + 2] = a.pip * kDeg;
  (*d)[k + 3] = a.dip * kDeg;
}
void SetThumb(const double a[4], Dofs* d) {
  for (int i = 0; i < 4; ++i) (*d)[6 + i] = a[i] * kDeg;
}

// The thumb tip's offset from `target_wrist` (a fixed point in the wrist frame) or, when
// target_finger > 0, from that finger's tip, over the DOFs in `free`, with a prior
// kPrior |q - q_start|^2 that keeps them near their start ((m/rad)^2: millimetres matter
// more than degrees); Plus clamps into the limits.
class ThumbContactProblem : public LeastSquaresProblem<Dofs> {
 public:
  static constexpr double kPrior = 2e-4;
  ThumbContactProblem(const Skeleton& skeleton, const std::vector<int>& free, int target_finger,
                      const Eigen::Vector3d& target_wrist, const Dofs& start)
      : skeleton_(skeleton),
        free_(free),
        target_finger_(target_finger),
        target_wrist_(target_wrist),
        start_(start) {}

  int NumTangent() const override { return static_cast<int>(free_.size()); }
  double Linearize(const Dofs& dofs, NormalEquations* eq) override {
    const Eigen::Vector3d r = Residual(dofs, true);
    const int n = NumTangent();
    Eigen::MatrixXd J(3, n);
    Eigen::VectorXd q(n), q0(n);
    for (int i = 0; i < n; ++i) {
      J.col(i) = j_thumb_.col(free_[i]) - j_target_.col(free_[i]);
      q[i] = dofs[free_[i]];
      q0[i] = start_[free_[i]];
    }
    eq->A = J.transpose() * J + kPrior * Eigen::MatrixXd::Identity(n, n);
    eq->g = J.transpose() * r + kPrior * (q - q0);
    return r.squaredNorm() + kPrior * (q - q0).squaredNorm();
  }
  double Evaluate(const Dofs& dofs) override {
    double prior = 0;
    for (int k : free_) prior += (dofs[k] - start_[k]) * (dofs[k] - start_[k]);
    return Residual(dofs, false).squaredNorm() + kPrior * prior;
  }
  bool Plus(const Dofs& dofs, const Eigen::VectorXd& step, Dofs* out) override {
    const DofLimits& limits = skeleton_.definition().limits;
    *out = dofs;
    for (size_t i = 0; i < free_.size(); ++i) {
      const int k = free_[i];
      (*out)[k] = std::clamp(dofs[k] + step[i], limits.lower[k], limits.upper[k]);
    }
    return true;
  }

 private:
  // Thumb tip minus target; with `jacobians`, their point Jacobians into j_thumb_, j_target_.
  Eigen::Vector3d Residual(const Dofs& dofs, bool jacobians) {
    skeleton_.Compute(dofs, &kin_);
    const Eigen::Vector3d tip = skeleton_.Fingertip(kin_, 0);
    if (jacobians) skeleton_.PointJacobian(kin_, DistalBone(0), tip, &j_thumb_);
    Eigen::Vector3d target = target_wrist_;
    if (jacobians) j_target_.setZero();
    if (target_finger_ > 0) {
      target = skeleton_.Fingertip(kin_, target_finger_);
      if (jacobians)
        skeleton_.PointJacobian(kin_, DistalBone(target_finger_), target, &j_target_);
    }
    return tip - target;
  }

  const Skeleton& skeleton_;
  const std::vector<int>& free_;
  const int target_finger_;
  const Eigen::Vector3d target_wrist_;
  const Dofs start_;
  PoseKinematics kin_;
  Eigen::Matrix<double, 3, kNumDofs> j_thumb_, j_target_;
};

// Damped Gauss-Newton inverse kinematics (ThumbContactProblem): every step is taken (a
// fixed Levenberg damping of 1e-6), at most 60, until a step is shorter than 1e-7.
void SolveThumbContact(const Skeleton& skeleton, const std::vector<int>& free, int target_finger,
                       const Eigen::Vector3d& target_wrist, Dofs* dofs) {
  ThumbContactProblem problem(skeleton, free, target_finger, target_wrist, *dofs);
  LeastSquaresOptions o;
  o.max_iterations = 60;
  o.max_attempts = 1;
  o.monotonic = false;
  o.damping_form = DampingForm::kLevenberg;
  o.initial_damping = 1e-6;
  o.parameter_tolerance = 1e-7;
  LeastSquaresSummary summary;
  const Status status = MinimizeLeastSquares(o, &problem, dofs, &summary);
  GH_CHECK(status.ok(), status.message());
}

// Fingertip-independent points of a pose in the wrist frame.
Eigen::Vector3d JointAt(const Skeleton& skeleton, const Dofs& dofs, int joint) {
  Dofs d = dofs;
  d.head<6>().setZero();
  return ComputeJoints(skeleton, d).positions[joint];
}

// Thumb resting over the middle phalanx of the given fingers (a fist's thumb).
void ThumbOver(const Skeleton& skeleton, const std::vector<int>& fingers, double lift_m, Dofs* dofs) {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  for (int f : fingers) {
    const int pip = FingertipJoints()[f] - 2;  // intermediate joint (PIP)
    target += 0.5 * (JointAt(skeleton, *dofs, pip) + JointAt(skeleton, *dofs, pip + 1));
  }
  target /= static_cast<double>(fingers.size());
  // In a fist the middle phalanges run back towards the wrist in front of the palm; the
  // thumb lies on their outside, further along the palm normal (-Y of the wrist frame).
  const double scale =
      (JointAt(skeleton, Dofs::Zero(), kMiddleProximal) - JointAt(skeleton, Dofs::Zero(), kWrist)).norm() / 0.0917;
  target += Eigen::Vector3d(0, -lift_m * std::min(std::max(scale, 0.5), 2.0), 0);
  const double start[4] = {25, 20, 30, 20};
  SetThumb(start, dofs);
  SolveThumbContact(skeleton, {6, 7, 8, 9}, 0, target, dofs);
}

// Thumb folded across the palm to the base of the ring finger (count 4).
void ThumbInPalm(const Skeleton& skeleton, Dofs* dofs) {
  const Eigen::Vector3d base = JointAt(skeleton, *dofs, kRingProximal);
  const double hand = (JointAt(skeleton, *dofs, kMiddleProximal) - JointAt(skeleton, *dofs, kWrist)).norm();
  const Eigen::Vector3d target = base + Eigen::Vector3d(0, -0.22 * hand, 0.15 * hand);
  const double start[4] = {40, 30, 40, 30};
  SetThumb(start, dofs);
  SolveThumbContact(skeleton, {6, 7, 8, 9}, 0, target, dofs);
}

void ThumbToTip(const Skeleton& skeleton, int finger, Dofs* dofs) {
  const double start[4] = {30, 35, 20, 15};
  SetThumb(start, dofs);
  const int k = FingerDof(finger);
  SolveThumbContact(skeleton, {6, 7, 8, 9, k, k + 2, k + 3}, finger, Eigen::Vector3d::Zero(), dofs);
}

Dofs Lerp(const Dofs& a, const Dofs& b, double s) { return a + s * (b - a); }
double Smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

// Joint-coupled prior: per-finger curl with DIP ~ 2/3 PIP, neighbouring fingers correlated,
// abduction shrinking with curl.
Dofs SamplePrior(const Skeleton& skeleton, SynthRandom* rng) {
  Dofs d = Dofs::Zero();
  double prev_curl = rng->Uniform();
  for (int f = 1; f < kNumFingers; ++f) {
    double curl = rng->Uniform();
    if (f > 1) curl = 0.55 * prev_curl + 0.45 * curl;
    const double r = rng->Uniform();
    if (r < 0.25) curl *= 0.15;                       // often straight
    else if (r > 0.85) curl = 0.85 + 0.15 * curl;     // or fully curled
    prev_curl = curl;
    const int k = FingerDof(f);
    const double pip = curl * 100.0 + 8.0 * rng->Gaussian();
    d[k + 0] = (curl * 80.0 + 10.0 * rng->Gaussian()) * kDeg;
    d[k + 1] = ((1.0 - curl) * (kStraight[f].abd + rng->Uniform(-8.0, 8.0))) * kDeg;
    d[k + 2] = pip * kDeg;
    d[k + 3] = (0.66 * pip + 5.0 * rng->Gaussian()) * kDeg;
  }
  d[6] = rng->Uniform(-10.0, 50.0) * kDeg;
  d[7] = rng->Uniform(0.0, 50.0) * kDeg;
  d[8] = rng->Uniform(0.0, 50.0) * kDeg;
  d[9] = rng->Uniform(0.0, 60.0) * kDeg;
  return skeleton.Clamp(d);
}

Eigen::Vector3d RandomVector(SynthRandom* rng, const Eigen::Vector3d& amplitude) {
  return Eigen::Vector3d(rng->Uniform(-1, 1) * amplitude.x(), rng->Uniform(-1, 1) * amplitude.y(),
                         rng->Uniform(-1, 1) * amplitude.z());
}

}  // namespace

const std::vector<std::string>& MotionNames() {
  static const std::vector<std::string> names = {"adbadd", "fingercount", "fingerwave", "flexex1",
                                                 "pinch", "random", "tigergrasp", "fast",
                                                 "gestures", "poses"};
  return names;
}

const std::vector<std::string>& StaticGestureNames() {
  static const std::vector<std::string> names = {"open", "fist", "point", "v_sign", "pinch",
                                                 "thumbs_up", "ok", "count_0", "count_1",
                                                 "count_2", "count_3", "count_4", "count_5"};
  return names;
}

Eigen::Matrix3d BasePalmRotation() {
  Eigen::Matrix3d R;
  R << -1, 0, 0,  //
      0, 0, 1,    //
      0, 1, 0;
  return R;
}

Status GestureDofs(const Skeleton& skeleton, const std::string& name, Dofs* dofs) {
  GH_CHECK(dofs != nullptr, "dofs output is null");
  Dofs d = Dofs::Zero();
  // extended[f]: finger f (1..4) straight, else curled.
  auto fingers = [&](bool i, bool m, bool r, bool l, bool spread) {
    const bool ext[5] = {false, i, m, r, l};
    for (int f = 1; f < kNumFingers; ++f)
      SetFinger(f, ext[f] ? (spread ? kStraight[f] : kTogether[f]) : kCurled[f], &d);
  };
  if (name == "open" || name == "count_5") {
    fingers(true, true, true, true, true);
    SetThumb(kThumbOpen, &d);
  } else if (name == "fist" || name == "count_0") {
    fingers(false, false, false, false, false);
    ThumbOver(skeleton, {1, 2}, 0.016, &d);
  } else if (name == "point" || name == "count_1") {
    fingers(true, false, false, false, false);
    ThumbOver(skeleton, {2}, 0.016, &d);
  } else if (name == "v_sign" || name == "count_2") {
    fingers(true, true, false, false, true);
    if (name == "v_sign") {
      SetFinger(1, {4, 14, 4, 2}, &d);
      SetFinger(2, {4, -8, 4, 2}, &d);
    }
    ThumbOver(skeleton, {3}, 0.016, &d);
  } else if (name == "count_3") {
    fingers(true, true, true, false, true);
    ThumbOver(skeleton, {4}, 0.015, &d);
  } else if (name == "count_4") {
    fingers(true, true, true, true, true);
    ThumbInPalm(skeleton, &d);
  } else if (name == "thumbs_up") {
    fingers(false, false, false, false, false);
    const double thumb[4] = {-10, 30, 0, 0};
    SetThumb(thumb, &d);
  } else if (name == "pinch") {
    for (int f = 2; f < kNumFingers; ++f) SetFinger(f, kRelaxed[f], &d);
    SetFinger(1, kPinchIndex, &d);
    ThumbToTip(skeleton, 1, &d);
  } else if (name == "ok") {
    for (int f = 2; f < kNumFingers; ++f) SetFinger(f, kStraight[f], &d);
    SetFinger(1, {45, 4, 55, 35}, &d);
    ThumbToTip(skeleton, 1, &d);
  } else {
    return Status::Error("unknown gesture '" + name + "'");
  }
  *dofs = skeleton.Clamp(d);
  return Status::Ok();
}

Status LoadAnimbankPoses(const std::string& pose_path, const std::string& model_json_path,
                         std::vector<Dofs>* poses) {
  GH_CHECK(poses != nullptr, "poses output is null");
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(model_json_path, &text));
  struct Joint {
    int parent, child;
    Eigen::Quaterniond frame;
  };
  std::vector<Joint> joints;
  std::vector<Eigen::Quaterniond> rest;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    for (const auto& jj : j.at("joints")) {
      const auto& q = jj.at("jointframe");
      joints.push_back({jj.at("rbi0").get<int>(), jj.at("rbi1").get<int>(),
                        Eigen::Quaterniond(q.at(3).get<double>(), q.at(0).get<double>(),
                                           q.at(1).get<double>(), q.at(2).get<double>())
                            .normalized()});
    }
    for (const auto& p : j.at("pose"))
      rest.push_back(Eigen::Quaterniond(p.at(6).get<double>(), p.at(3).get<double>(),
                                        p.at(4).get<double>(), p.at(5).get<double>())
                         .normalized());
  } catch (const std::exception& e) {
    return Status::Error(model_json_path + ": " + e.what());
  }
  if (joints.size() != 16 || rest.size() != 17)
    return Status::Error(model_json_path + ": expected 16 joints and a 17-bone rest pose");
  for (const Joint& jt : joints)
    if (jt.parent < 0 || jt.parent >= 17 || jt.child < 0 || jt.child >= 17)
      return Status::Error(model_json_path + ": joint bodies out of range");

  // Joint angles: M = jointframe^T R_parent^T R_child = R_y(a) R_x(f).
  auto angles = [&](const std::vector<Eigen::Quaterniond>& q, int joint, double* flex, double* abd) {
    const Joint& jt = joints[joint];
    const Eigen::Matrix3d M =
        (jt.frame.conjugate() * q[jt.parent].conjugate() * q[jt.child]).toRotationMatrix();
    *abd = std::atan2(-M(2, 0), M(0, 0));
    *flex = std::atan2(-M(1, 2), M(1, 1));
  };
  std::array<double, 16> rest_abd{}, rest_flex{};
  for (int j = 0; j < 16; ++j) angles(rest, j, &rest_flex[j], &rest_abd[j]);

  std::ifstream in(pose_path);
  if (!in) return Status::Error(pose_path + ": cannot open");
  const Skeleton skeleton(DefaultRightHandDefinition());
  poses->clear();
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::vector<double> v;
    double x;
    while (ss >> x) v.push_back(x);
    if (v.empty()) continue;
    if (v.size() != 17 * 7)
      return Status::Error(pose_path + ":" + std::to_string(line_no) + ": expected 119 numbers, got " +
                           std::to_string(v.size()));
    std::vector<Eigen::Quaterniond> q(17);
    for (int b = 0; b < 17; ++b) {
      q[b] = Eigen::Quaterniond(v[b * 7 + 6], v[b * 7 + 3], v[b * 7 + 4], v[b * 7 + 5]);
      if (!(q[b].norm() > 0.5)) return Status::Error(pose_path + ":" + std::to_string(line_no) + ": bad quaternion");
      q[b].normalize();
    }
    Dofs d = Dofs::Zero();
    double f, a;
    // Thumb: joints 1 (CMC), 2 (MCP, about y), 3 (IP, about y). The animbank's CMC axes
    // are swapped relative to ours; this assignment (chosen among all sign/axis choices)
    // best matches the bank's thumb segment directions (mean 19 degrees, see docs/synth.md).
    angles(q, 1, &f, &a);
    d[6] = -(a - rest_abd[1]);
    d[7] = f - rest_flex[1];
    angles(q, 2, &f, &a);
    d[8] = -(a - rest_abd[2]);
    angles(q, 3, &f, &a);
    d[9] = -(a - rest_abd[3]);
    // Fingers: joints 4 + 3 (finger - 1) + {MCP, PIP, DIP}.
    for (int finger = 1; finger < kNumFingers; ++finger) {
      const int j = 4 + 3 * (finger - 1);
      const int k = FingerDof(finger);
      angles(q, j, &f, &a);
      d[k + 0] = f;
      d[k + 1] = a - rest_abd[j];
      angles(q, j + 1, &f, &a);
      d[k + 2] = f;
      angles(q, j + 2, &f, &a);
      d[k + 3] = f;
    }
    if (!d.allFinite()) return Status::Error(pose_path + ":" + std::to_string(line_no) + ": non-finite pose");
    poses->push_back(skeleton.Clamp(d));
  }
  if (poses->empty()) return Status::Error(pose_path + ": no poses");
  return Status::Ok();
}

bool MotionOptions::IsValid(std::string* error) const {
  if (std::find(MotionNames().begin(), MotionNames().end(), motion) == MotionNames().end()) {
    std::string list;
    for (const auto& n : MotionNames()) list += (list.empty() ? "" : ", ") + n;
    return Invalid(error, "unknown motion '" + motion + "' (valid: " + list + ")");
  }
  if (!(fps > 0.0 && fps <= 1000.0)) return Invalid(error, "fps must be in (0, 1000]");
  if (!(gesture_hold_min_s > 0.0 && gesture_hold_max_s >= gesture_hold_min_s && gesture_hold_max_s <= 600.0))
    return Invalid(error, "gesture holds need 0 < min <= max <= 600 s");
  if (!centre_m.allFinite() || !(centre_m.z() > 0.15))
    return Invalid(error, "centre_m must be finite with z > 0.15 m");
  for (const Dofs& d : pose_bank)
    if (!d.allFinite()) return Invalid(error, "pose bank holds a non-finite pose");
  return true;
}

Status MotionGenerator::Create(const Skeleton& skeleton, const MotionOptions& options,
                               MotionGenerator* generator) {
  GH_CHECK(generator != nullptr, "generator output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("motion options: " + error);
  MotionGenerator g;
  g.options_ = options;
  g.skeleton_ = skeleton;
  g.kind_ = static_cast<int>(std::find(MotionNames().begin(), MotionNames().end(), options.motion) -
                             MotionNames().begin());
  g.palm_in_wrist_ = JointAt(skeleton, Dofs::Zero(), kPalm);
  SynthRandom rng(SynthRandom::Mix(options.seed, 0x6d6f74696f6eull + g.kind_));

  GH_RETURN_IF_ERROR(GestureDofs(skeleton, "open", &g.open_));
  GH_RETURN_IF_ERROR(GestureDofs(skeleton, "fist", &g.fist_));
  g.claw_ = Dofs::Zero();
  for (int f = 1; f < kNumFingers; ++f) SetFinger(f, kClaw[f], &g.claw_);
  const double claw_thumb[4] = {20, 25, 35, 50};
  SetThumb(claw_thumb, &g.claw_);
  g.claw_ = skeleton.Clamp(g.claw_);
  for (int f = 1; f < kNumFingers; ++f) {
    Dofs d = Dofs::Zero();
    for (int o = 1; o < kNumFingers; ++o) SetFinger(o, o == f ? kPinchIndex : kStraight[o], &d);
    if (f > 1) SetFinger(f, {45, 0, 50, 30}, &d);
    ThumbToTip(skeleton, f, &d);
    g.pinch_[f - 1] = skeleton.Clamp(d);
  }

  // Global drift: translation (m) and rotation (rad) per axis.
  Eigen::Vector3d amp_t(0.025, 0.02, 0.03), amp_r(0.15, 0.22, 0.15);
  double period_lo = 3.0, period_hi = 8.0;
  if (g.kind_ == kFast) {
    amp_t = Eigen::Vector3d(0.09, 0.06, 0.08);
    amp_r = Eigen::Vector3d(0.6, 0.8, 0.7);
    period_lo = 0.8;
    period_hi = 2.0;
  } else if (g.kind_ == kPoses) {
    amp_t = Eigen::Vector3d(0.02, 0.02, 0.03);
    amp_r = Eigen::Vector3d(0.1, 0.1, 0.1);
  }
  for (int axis = 0; axis < 6; ++axis)
    for (int w = 0; w < 2; ++w) {
      Wave& wave = g.drift_[axis][w];
      const double amp = axis < 3 ? amp_t[axis] : amp_r[axis - 3];
      wave.amplitude = amp * (w == 0 ? 0.7 : 0.3);
      wave.omega = 2.0 * M_PI / rng.Uniform(period_lo, period_hi) * (w == 0 ? 1.0 : 1.7);
      wave.phase = rng.Uniform(0.0, 2.0 * M_PI);
    }
  g.period_s_ = rng.Uniform(1.8, 2.6);
  g.phase_ = rng.Uniform(0.0, 2.0 * M_PI);

  auto add_key = [&](const Dofs& fingers, double hold, double blend, const std::string& gesture) {
    Key k;
    k.time_s = g.keys_.empty() ? 0.0 : g.keys_.back().time_s + g.keys_.back().hold_s + g.keys_.back().blend_s;
    k.hold_s = hold;
    k.blend_s = blend;
    k.fingers = fingers;
    k.gesture = gesture;
    g.keys_.push_back(k);
    return &g.keys_.back();
  };
  switch (g.kind_) {
    case kFingercount:
      for (int c = 0; c <= 5; ++c) {
        Dofs d;
        GH_RETURN_IF_ERROR(GestureDofs(skeleton, "count_" + std::to_string(c), &d));
        add_key(d, rng.Uniform(0.7, 1.0), c == 5 ? 0.9 : 0.45, "");
      }
      break;
    case kPinch:
      for (int f = 0; f < 4; ++f) {
        add_key(g.open_, rng.Uniform(0.2, 0.4), 0.5, "");
        add_key(g.pinch_[f], rng.Uniform(0.4, 0.7), 0.5, "");
      }
      break;
    case kRandom:
    case kFast:
      for (int i = 0; i < 400; ++i) add_key(SamplePrior(skeleton, &rng), rng.Uniform(0.0, 0.3), rng.Uniform(0.5, 0.9), "");
      break;
    case kGestures:
      for (const std::string& name : StaticGestureNames()) {
        Dofs d;
        GH_RETURN_IF_ERROR(GestureDofs(skeleton, name, &d));
        Key* k = add_key(d, rng.Uniform(options.gesture_hold_min_s, options.gesture_hold_max_s),
                         rng.Uniform(0.4, 0.6), name);
        if (name == "thumbs_up")  // turn the hand so the thumb points up in the image
          k->rotation = Eigen::Vector3d(0, 0, skeleton.handedness() == Handedness::kRight ? -1.3 : 1.3);
      }
      break;
    case kPoses:
      for (int i = 0; i < 400; ++i) {
        const Dofs d = options.pose_bank.empty()
                           ? SamplePrior(skeleton, &rng)
                           : options.pose_bank[static_cast<size_t>(rng.Next() % options.pose_bank.size())];
        Key* k = add_key(skeleton.Clamp(d), 0.1, 0.3, "");
        k->rotation = RandomVector(&rng, Eigen::Vector3d(0.6, 0.8, 0.7));
        k->offset_m = RandomVector(&rng, Eigen::Vector3d(0.04, 0.04, 0.05));
      }
      break;
    default:
      break;
  }
  if (!g.keys_.empty()) g.loop_s_ = g.keys_.back().time_s + g.keys_.back().hold_s + g.keys_.back().blend_s;
  *generator = std::move(g);
  return Status::Ok();
}

void MotionGenerator::SampleKeys(double t, Dofs* fingers, Eigen::Vector3d* rotation,
                                 Eigen::Vector3d* offset, std::string* gesture) const {
  t = std::fmod(t, loop_s_);
  // Last key whose start is <= t.
  size_t i = 0;
  size_t lo = 0, hi = keys_.size();
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (keys_[mid].time_s <= t) lo = mid;
    else hi = mid;
  }
  i = lo;
  const Key& a = keys_[i];
  const Key& b = keys_[(i + 1) % keys_.size()];
  const double u = t - a.time_s;
  if (u <= a.hold_s) {
    *fingers = a.fingers;
    *rotation = a.rotation;
    *offset = a.offset_m;
    *gesture = a.gesture;
    return;
  }
  const double s = Smoothstep((u - a.hold_s) / a.blend_s);
  *fingers = Lerp(a.fingers, b.fingers, s);
  *rotation = a.rotation + s * (b.rotation - a.rotation);
  *offset = a.offset_m + s * (b.offset_m - a.offset_m);
  gesture->clear();
}

MotionSample MotionGenerator::Sample(int frame) const {
  GH_CHECK(frame >= 0, "frame must be >= 0");
  const double t = frame / options_.fps;
  MotionSample out;
  Dofs d = Dofs::Zero();
  Eigen::Vector3d key_rotation = Eigen::Vector3d::Zero(), key_offset = Eigen::Vector3d::Zero();
  const double cycle = 0.5 - 0.5 * std::cos(2.0 * M_PI * t / period_s_ + phase_);
  switch (kind_) {
    case kAdbadd: {
      Dofs together = Dofs::Zero(), spread = Dofs::Zero();
      for (int f = 1; f < kNumFingers; ++f) {
        SetFinger(f, kTogether[f], &together);
        SetFinger(f, kSpread[f], &spread);
      }
      const double thumb_in[4] = {5, 0, 5, 5}, thumb_out[4] = {-10, 40, 0, 0};
      SetThumb(thumb_in, &together);
      SetThumb(thumb_out, &spread);
      d = Lerp(together, spread, cycle);
      break;
    }
    case kFlexex1: d = Lerp(open_, fist_, cycle); break;
    case kTigergrasp: d = Lerp(open_, claw_, cycle); break;
    case kFingerwave: {
      d = open_;
      for (int f = 0; f < kNumFingers; ++f) {
        // Little finger leads; the wave travels towards the thumb.
        const double a = 0.5 - 0.5 * std::cos(2.0 * M_PI * t / period_s_ + phase_ - 0.9 * (4 - f));
        const int k = FingerDof(f);
        if (f == 0) {
          d[k + 0] += 0.5 * a * 40 * kDeg;
          d[k + 2] += a * 40 * kDeg;
          d[k + 3] += a * 50 * kDeg;
        } else {
          d[k + 0] += a * 75 * kDeg;
          d[k + 2] += a * 85 * kDeg;
          d[k + 3] += a * 55 * kDeg;
        }
      }
      break;
    }
    default: {
      std::string gesture;
      SampleKeys(t, &d, &key_rotation, &key_offset, &gesture);
      if (kind_ == kGestures) out.gesture = gesture;
    }
  }
  d = skeleton_.Clamp(d);

  Eigen::Matrix<double, 6, 1> drift = Eigen::Matrix<double, 6, 1>::Zero();
  for (int axis = 0; axis < 6; ++axis)
    for (const Wave& w : drift_[axis]) drift[axis] += w.amplitude * std::sin(w.omega * t + w.phase);
  const Eigen::Matrix3d R = ExpSO3(drift.tail<3>() + key_rotation) * BasePalmRotation();
  const Eigen::Vector3d palm = options_.centre_m + drift.head<3>() + key_offset;
  d.head<3>() = palm - R * palm_in_wrist_;
  d.segment<3>(3) = LogSO3(R);
  out.dofs = d;
  return out;
}

}  // namespace gausshand

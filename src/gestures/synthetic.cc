#include "gausshand/gestures/synthetic.h"

#include <cmath>
#include <map>
#include <random>

#include "gausshand/core/rotation.h"
#include "gausshand/core/status.h"

namespace gausshand {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Degrees: thumb (CMC flexion, CMC abduction, MCP, IP), then index, middle, ring, little
// (MCP flexion, MCP abduction, PIP, DIP). Positive abduction turns a finger towards the
// little finger. Typical values from hand-posture studies, not tuned to any generator.
struct PoseRow {
  const char* name;
  double d[20];
};
const PoseRow kPoses[] = {
    {"open", {-10, 25, 5, 5, /**/ 5, -8, 5, 5, /**/ 5, 0, 5, 5, /**/ 5, 6, 5, 5, /**/ 5, 12, 5, 5}},
    {"fist", {45, 10, 45, 35, /**/ 85, 0, 100, 65, /**/ 88, 0, 100, 65, /**/ 88, 0, 100, 65,
              /**/ 88, 0, 100, 65}},
    {"point", {40, 10, 45, 35, /**/ 5, 0, 5, 5, /**/ 88, 0, 100, 65, /**/ 88, 0, 100, 65,
               /**/ 88, 0, 100, 65}},
    {"v_sign", {40, 10, 45, 35, /**/ 5, -12, 5, 5, /**/ 5, 8, 5, 5, /**/ 88, 0, 100, 65,
                /**/ 88, 0, 100, 65}},
    {"three", {40, 10, 45, 35, /**/ 5, -10, 5, 5, /**/ 5, 0, 5, 5, /**/ 5, 8, 5, 5,
               /**/ 88, 0, 100, 65}},
    {"four", {50, 5, 40, 30, /**/ 5, -8, 5, 5, /**/ 5, 0, 5, 5, /**/ 5, 6, 5, 5,
              /**/ 5, 12, 5, 5}},
    {"pinch", {40, 20, 0, 15, /**/ 50, 0, 60, 35, /**/ 80, 0, 95, 60, /**/ 85, 0, 100, 65,
               /**/ 88, 0, 100, 65}},
    {"thumbs_up", {-15, 20, 0, 0, /**/ 85, 0, 100, 65, /**/ 88, 0, 100, 65,
                   /**/ 88, 0, 100, 65, /**/ 88, 0, 100, 65}},
    {"ok", {40, 20, 0, 15, /**/ 50, 0, 60, 35, /**/ 8, 2, 8, 5, /**/ 8, 8, 8, 5,
            /**/ 8, 14, 8, 5}},
};

const PoseRow* FindPose(const std::string& name) {
  for (const PoseRow& r : kPoses)
    if (name == r.name) return &r;
  return nullptr;
}

// Smooth 0 -> 1 ramp.
double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

Eigen::Vector3d CommandDirection(const std::string& command) {
  if (command.size() >= 7 && command.compare(command.size() - 7, 7, "forward") == 0)
    return Eigen::Vector3d(0, 0, -1);
  if (command.size() >= 5 && command.compare(command.size() - 5, 5, "right") == 0)
    return Eigen::Vector3d(1, 0, 0);
  return Eigen::Vector3d(-1, 0, 0);
}

HandJoints Jittered(const Skeleton& skeleton, const Dofs& dofs, double jitter_m,
                    std::mt19937* rng) {
  HandJoints j = ComputeJoints(skeleton, dofs);
  std::normal_distribution<double> n(0.0, 1.0);
  if (jitter_m > 0)
    for (auto& p : j.positions) p += jitter_m * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  return j;
}

FingerDofs VaryFingers(const FingerDofs& base, double amount_rad, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, amount_rad);
  FingerDofs out = base;
  for (int k = 0; k < 20; ++k) out[k] += n(*rng);
  return out;
}

Skeleton MakeSkeleton(const PerformanceOptions& o) {
  SkeletonDefinition def = ScaleDefinition(DefaultRightHandDefinition(), o.hand_scale);
  if (o.handedness == Handedness::kLeft) def = MirrorDefinition(def);
  return Skeleton(def);
}

// The mirrored left hand needs the mirrored rotation R' = S R S with S = diag(-1, 1, 1);
// as a rotation vector v' = det(S) S v = (vx, -vy, -vz).
Eigen::Vector3d RotationFor(Handedness h, const Eigen::Vector3d& right_rotation) {
  if (h == Handedness::kRight) return right_rotation;
  return Eigen::Vector3d(right_rotation.x(), -right_rotation.y(), -right_rotation.z());
}

}  // namespace

const std::vector<std::string>& SyntheticPoseNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const PoseRow& r : kPoses) n.push_back(r.name);
    return n;
  }();
  return names;
}

FingerDofs SyntheticPoseFingerDofs(const std::string& name) {
  const PoseRow* row = FindPose(name);
  GH_CHECK(row != nullptr, "unknown synthetic pose '" + name + "'");
  FingerDofs f;
  for (int k = 0; k < 20; ++k) f[k] = row->d[k] * kDeg;
  return f;
}

Eigen::Vector3d PalmTowardsCameraRotation() {
  // At zero rotation the fingers point along -z and the palm faces -y. Rotating by pi about
  // (0, 1, 1)/sqrt(2) swaps y and z (and flips x): fingers to -y (up), palm to -z (camera).
  return kPi * Eigen::Vector3d(0, 1, 1).normalized();
}

Dofs MakeHandDofs(const Eigen::Vector3d& wrist_m, const Eigen::Vector3d& rotation,
                  const FingerDofs& fingers) {
  Dofs d;
  d.head<3>() = wrist_m;
  d.segment<3>(3) = rotation;
  d.tail<20>() = fingers;
  return d;
}

const std::vector<std::string>& RobotCommandNames() {
  static const std::vector<std::string> names = {"closed_open_forward", "closed_open_right",
                                                 "closed_open_left", "open_closed_right",
                                                 "open_closed_left"};
  return names;
}

bool PerformanceOptions::IsValid(std::string* error) const {
  if (!(fps > 0)) return Invalid(error, "fps must be > 0");
  if (!(speed > 0.1 && speed < 10)) return Invalid(error, "speed must be in (0.1, 10)");
  if (!(hand_scale > 0.3 && hand_scale < 3))
    return Invalid(error, "hand_scale must be in (0.3, 3)");
  if (!(joint_jitter_m >= 0)) return Invalid(error, "joint_jitter_m must be >= 0");
  if (!(dof_jitter_rad >= 0)) return Invalid(error, "dof_jitter_rad must be >= 0");
  if (!(move_distance_m > 0)) return Invalid(error, "move_distance_m must be > 0");
  return true;
}

SyntheticPerformance MakeRobotCommandPerformance(const std::string& command,
                                                 const PerformanceOptions& o) {
  std::string error;
  GH_CHECK(o.IsValid(&error), error);
  bool known = false;
  for (const auto& n : RobotCommandNames()) known = known || n == command;
  GH_CHECK(known, "unknown robot command '" + command + "'");
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Skeleton skeleton = MakeSkeleton(o);
  const bool closed_first = command.rfind("closed_open", 0) == 0;
  const FingerDofs open = VaryFingers(SyntheticPoseFingerDofs("open"), 0.06, &rng);
  const FingerDofs fist = VaryFingers(SyntheticPoseFingerDofs("fist"), 0.06, &rng);
  const FingerDofs& from = closed_first ? fist : open;
  const FingerDofs& to = closed_first ? open : fist;
  // Placement: wrist below the image centre, 0.4-0.55 m away; small random tilt.
  const Eigen::Vector3d direction = CommandDirection(command);
  const double distance = o.move_distance_m * (0.7 + 0.6 * u(rng));
  Eigen::Vector3d start(-0.04 + 0.08 * u(rng), 0.06 + 0.04 * u(rng), 0.42 + 0.12 * u(rng));
  start -= 0.5 * distance * direction;  // centre the motion in the view
  const Eigen::Vector3d tilt(0.3 * (u(rng) - 0.5), 0.3 * (u(rng) - 0.5), 0.3 * (u(rng) - 0.5));
  const Eigen::Matrix3d R = ExpSO3(tilt) * ExpSO3(PalmTowardsCameraRotation());
  const Eigen::Vector3d rotation = RotationFor(o.handedness, LogSO3(R));
  // Timeline (seconds).
  const double rest_before = 0.5 + 0.5 * u(rng);
  const double move = (0.5 + 0.4 * u(rng)) / o.speed;
  const double shape_delay = 0.3 * move * u(rng);
  const double shape = (0.3 + 0.3 * u(rng)) / o.speed;
  const double rest_after = 0.5 + 0.5 * u(rng);
  const double total = rest_before + std::max(move, shape_delay + shape) + rest_after;
  const int frames = static_cast<int>(std::ceil(total * o.fps));
  // Wobble: slow random drift of the wrist, a few mm.
  const Eigen::Vector3d wobble_phase(6.3 * u(rng), 6.3 * u(rng), 6.3 * u(rng));
  std::normal_distribution<double> n(0.0, 1.0);
  SyntheticPerformance perf;
  perf.label = command;
  perf.motion_start_frame = static_cast<int>(std::floor(rest_before * o.fps));
  perf.motion_end_frame =
      static_cast<int>(std::ceil((rest_before + std::max(move, shape_delay + shape)) * o.fps));
  for (int i = 0; i < frames; ++i) {
    const double t = i / o.fps;
    const double m = SmoothStep((t - rest_before) / move);
    const double s = SmoothStep((t - rest_before - shape_delay) / shape);
    Eigen::Vector3d wrist = start + m * distance * direction;
    for (int a = 0; a < 3; ++a) wrist[a] += 0.002 * std::sin(2.0 * t + wobble_phase[a]);
    FingerDofs fingers = (1 - s) * from + s * to;
    for (int k = 0; k < 20; ++k) fingers[k] += o.dof_jitter_rad * n(rng);
    perf.joints.push_back(
        Jittered(skeleton, MakeHandDofs(wrist, rotation, fingers), o.joint_jitter_m, &rng));
    perf.time_s.push_back(t);
  }
  return perf;
}

void MakeStaticGestureSequence(const std::vector<std::string>& poses, int hold_frames,
                               int transition_frames, const PerformanceOptions& o,
                               std::vector<HandJoints>* joints, std::vector<std::string>* labels) {
  std::string error;
  GH_CHECK(o.IsValid(&error), error);
  GH_CHECK(joints != nullptr && labels != nullptr, "outputs are null");
  GH_CHECK(hold_frames >= 1 && transition_frames >= 0, "bad frame counts");
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const Skeleton skeleton = MakeSkeleton(o);
  const Eigen::Vector3d rotation = RotationFor(o.handedness, PalmTowardsCameraRotation());
  const Eigen::Vector3d wrist(0.0, 0.08, 0.45);
  joints->clear();
  labels->clear();
  FingerDofs previous = SyntheticPoseFingerDofs(poses.empty() ? "open" : poses[0]);
  for (size_t p = 0; p < poses.size(); ++p) {
    const FingerDofs target = SyntheticPoseFingerDofs(poses[p]);
    const int transition = p == 0 ? 0 : transition_frames;
    for (int i = 0; i < transition + hold_frames; ++i) {
      const double s = transition > 0 ? SmoothStep((i + 1.0) / transition) : 1.0;
      FingerDofs fingers = (1 - s) * previous + s * target;
      for (int k = 0; k < 20; ++k) fingers[k] += o.dof_jitter_rad * n(rng);
      joints->push_back(
          Jittered(skeleton, MakeHandDofs(wrist, rotation, fingers), o.joint_jitter_m, &rng));
      labels->push_back(i < transition ? "" : poses[p]);
    }
    previous = target;
  }
}

}  // namespace gausshand

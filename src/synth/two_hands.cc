#include "gausshand/synth/two_hands.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "gausshand/core/rotation.h"
#include "gausshand/core/status.h"

namespace gausshand {

namespace {

struct PairState {
  double separation_m, right_dz_m, left_dz_m, yaw_rad;
};

constexpr std::array<const char*, 6> kPhases = {"side", "touch", "cross", "occlude", "uncross", "clap"};

// Where phase `phase` is heading, `t_s` into it.
PairState Target(int phase, double t_s) {
  const double clap_yaw = 80.0 * M_PI / 180.0;
  switch (phase) {
    case 0: return {0.24, 0.0, 0.0, 0.0};
    case 1: return {0.09, 0.0, 0.0, 0.0};
    case 2: return {-0.20, -0.04, 0.06, 0.0};
    case 3: return {-0.06, -0.05, 0.07, 0.0};
    case 4: return {0.24, -0.02, 0.03, 0.0};
    default: return {0.105 + 0.055 * std::cos(2.0 * M_PI * t_s / 0.75), 0.0, 0.0, clap_yaw};
  }
}

PairState Blend(const PairState& a, const PairState& b, double u) {
  const double s = u * u * (3.0 - 2.0 * u);  // smoothstep
  return {a.separation_m + s * (b.separation_m - a.separation_m), a.right_dz_m + s * (b.right_dz_m - a.right_dz_m),
          a.left_dz_m + s * (b.left_dz_m - a.left_dz_m), a.yaw_rad + s * (b.yaw_rad - a.yaw_rad)};
}

}  // namespace

TwoHandPlacement TwoHandChoreography(double t_s, double phase_s) {
  GH_CHECK(phase_s > 0 && std::isfinite(t_s), "two-hand choreography: need phase_s > 0 and a finite time");
  const int n = static_cast<int>(kPhases.size());
  const double t = std::max(0.0, t_s);
  const long index = static_cast<long>(std::floor(t / phase_s));
  const int phase = static_cast<int>(index % n);
  const double within = t - index * phase_s;
  // Each phase blends from where the previous one ended (the very first from its own start)
  // to its target; the clap's oscillation is blended in as its target moves.
  const int previous = (phase + n - 1) % n;
  const PairState from = index == 0 ? Target(0, 0.0) : Target(previous, phase_s);
  const PairState to = Target(phase, within);
  // The clap makes its turn in the first half and claps for the rest.
  const double u = phase == n - 1 ? std::min(1.0, 2.0 * within / phase_s) : within / phase_s;
  const PairState s = Blend(from, to, u);
  TwoHandPlacement p;
  p.separation_m = s.separation_m;
  p.right_dz_m = s.right_dz_m;
  p.left_dz_m = s.left_dz_m;
  p.yaw_rad = s.yaw_rad;
  p.phase = kPhases[phase];
  return p;
}

Dofs PlaceHandInPair(const Dofs& dofs, const Eigen::Vector3d& centre_m, const TwoHandPlacement& placement, bool left) {
  // As a right hand: turned about the palm centre (the right hand's palm towards +x, the
  // pair's middle), then moved to the image's left.
  const Eigen::Matrix3d yaw = ExpSO3(Eigen::Vector3d(0.0, -placement.yaw_rad, 0.0));
  Eigen::Vector3d t = centre_m + yaw * (dofs.head<3>() - centre_m);
  Eigen::Matrix3d R = yaw * ExpSO3(dofs.segment<3>(3));
  t += Eigen::Vector3d(-0.5 * placement.separation_m, 0.0, left ? placement.left_dz_m : placement.right_dz_m);
  if (left) {
    // The mirror image about x = centre.x: the left skeleton mirrors its geometry in the
    // wrist frame (x -> -x), so its rotation is M R M and its wrist M (t - c) + c.
    const Eigen::Matrix3d M = Eigen::Vector3d(-1.0, 1.0, 1.0).asDiagonal();
    R = M * R * M;
    t = M * (t - centre_m) + centre_m;
  }
  Dofs out = dofs;
  out.head<3>() = t;
  out.segment<3>(3) = LogSO3(R);
  return out;
}

void MergeNearer(const RasterTarget& b, int b_triangle_offset, RasterTarget* a) {
  GH_CHECK(a != nullptr && a->depth.width == b.depth.width && a->depth.height == b.depth.height,
           "MergeNearer: targets of different sizes");
  const bool attribute = !a->attribute.empty() && !b.attribute.empty();
  const bool triangle = !a->triangle.empty() && !b.triangle.empty();
  for (size_t p = 0; p < a->depth.data.size(); ++p) {
    const float zb = b.depth.data[p];
    const float za = a->depth.data[p];
    if (zb <= 0.0f || (za > 0.0f && za <= zb)) continue;
    a->depth.data[p] = zb;
    a->labels.data[p] = b.labels.data[p];
    if (attribute) a->attribute.data[p] = b.attribute.data[p];
    if (triangle) a->triangle.data[p] = b.triangle.data[p] < 0 ? -1 : b.triangle.data[p] + b_triangle_offset;
  }
}

}  // namespace gausshand

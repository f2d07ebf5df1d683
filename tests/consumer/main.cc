// Uses the installed library: forward kinematics of the default hand.
#include <cstdio>

#include <gausshand/skeleton/joints.h>
#include <gausshand/skeleton/skeleton.h>

int main() {
  const gausshand::Skeleton skeleton(gausshand::DefaultRightHandDefinition());
  const gausshand::HandJoints joints = gausshand::ComputeJoints(skeleton, gausshand::Dofs::Zero());
  const double length_m =
      (joints.positions[gausshand::kMiddleTip] - joints.positions[gausshand::kWrist]).norm();
  std::printf("wrist to middle tip: %.1f mm\n", 1000.0 * length_m);
  return length_m > 0.1 ? 0 : 1;
}

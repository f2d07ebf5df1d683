// Two hands in one synthetic sequence (`gausshand synth --hands 2`, docs/synth.md "Two
// hands"): a right and a left hand, each with its own motion of the fingers, placed by a
// choreography that cycles through the situations two-hand tracking must handle, and
// rendered together (the nearer surface wins per pixel).
//
// The scene is that of a user facing the camera: the user's right hand is on the image's
// left (camera -x), the left hand its mirror image about the plane x = centre.x. Phases, each
// `phase_s` long, blended smoothly into one another, then repeated:
//   side       side by side, 24 cm apart (palm centres)
//   touch      approaching until the hands touch (9 cm)
//   cross      the right hand passing in front of the left to the other side
//   occlude    crossed, the right hand 12 cm in front of the left, partly hiding it
//              (the pair stays beyond 0.35 m, within a Kinect v1's range)
//   uncross    back to the sides
//   clap       palms turned towards each other, coming together and apart
#pragma once

#include <string>

#include <Eigen/Core>

#include "gausshand/mesh/rasterizer.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct TwoHandPlacement {
  double separation_m = 0.24;  // palm centre distance in x (negative: crossed)
  double right_dz_m = 0.0;     // depth offsets from the motion's centre
  double left_dz_m = 0.0;
  double yaw_rad = 0.0;        // turns the palms towards each other (clap)
  std::string phase;           // the phase at this time (names above)
};

// The placement at time `t_s` (seconds) with phases `phase_s` long.
TwoHandPlacement TwoHandChoreography(double t_s, double phase_s = 1.5);

// A pose made for a single hand about `centre_m` (camera frame; MotionGenerator's palm
// centre) moved to its place in the pair: the right hand to the image's left, the left hand
// (left = true: the DOFs of a left skeleton, MirrorDefinition) to the right as the mirror
// image of where a right hand would go. Rotation about the palm centre by the yaw.
Dofs PlaceHandInPair(const Dofs& dofs, const Eigen::Vector3d& centre_m, const TwoHandPlacement& placement, bool left);

// Per pixel, the nearer of `a` and `b` (0 = empty) into `a`, with its label, attribute
// and triangle id (`b_triangle_offset` is added to b's ids). Preconditions: same size.
void MergeNearer(const RasterTarget& b, int b_triangle_offset, RasterTarget* a);

}  // namespace gausshand

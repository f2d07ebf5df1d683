// Removal of large planar surfaces (a table the forearm rests on, a wall or a desk behind
// the hand) from a depth image before the hand is looked for: such a surface touches the
// hand in depth, so a blob of connected depth would hold the hand and the surface together.
//
// RANSAC on a grid of depth samples: planes through three random samples are scored by the
// metric area of their inlier samples (each sample stands for stride^2 pixels, of area
// z^2 / (fx fy) at its depth, divided by the cosine between the plane's normal and the
// viewing ray); the best plane, refitted to its inliers by least squares, is removed when its
// area exceeds `min_area_m2` (a hand with its forearm covers about 0.03 m^2, an open hand
// alone about 0.015 m^2), and the search repeats on the remaining samples, up to
// `max_planes` times. Removing sets to 0 (no data) the pixels within `inlier_m` of a plane
// that belong to a wide region of such pixels (an opening; thin bands where another
// surface crosses the plane are kept). Deterministic (a fixed seed);
// O(iterations x samples + pixels x opening_px).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct PlaneRemovalOptions {
  int sample_stride = 6;       // pixels between samples (at 320x240; scaled with the width)
  int iterations = 40;         // RANSAC trials per plane
  double inlier_m = 0.012;     // distance to the plane that counts as on it (metres)
  double min_area_m2 = 0.08;   // smaller planes are left alone
  int max_planes = 2;
  // Only pixels on a plane that remain after an opening of the on-plane pixels by a square
  // of side 2 opening_px + 1 are removed: another surface crossing the plane (a ball or a
  // head in front of a wall) touches it along a thin band only, which is kept.
  int opening_px = 3;
  // A plane is removed only where it is big in metres: connected regions of the opened
  // on-plane pixels (with the sensor holes among them) covering less than this are kept.
  // Where a plane passes through another object (a torso's face extended through the head)
  // it meets it in a patch or a band apart from the plane's own region, and a flat hand
  // with its forearm (about 0.03 m^2) can line up with a stripe of the body behind it.
  double min_region_m2 = 0.04;
  double min_depth_m = 0.1;    // depths outside [min, max] are ignored
  double max_depth_m = 2.0;
  uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

struct RemovedPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, camera frame
  double offset_m = 0.0;                              // plane: normal . x + offset = 0
  double area_m2 = 0.0;                               // estimated area of its inliers
  int removed_pixels = 0;
};

// Removes the large planes of `depth` (metres, 0 = invalid; the size of `camera`) in place
// and returns them, largest first. With `removed_depth`, the removed pixels' depths are
// written to it (resized to the image and cleared to 0 first unless it already has the
// image's size, so that repeated calls accumulate); hand finding uses it to tell a cut along
// a removed plane from the outline of an object (image/hand_evidence.h). Preconditions: options.IsValid(),
// the image has the camera's size.
std::vector<RemovedPlane> RemoveLargePlanes(const Camera& camera, const PlaneRemovalOptions& options,
                                            DepthImage* depth, DepthImage* removed_depth = nullptr);

}  // namespace gausshand

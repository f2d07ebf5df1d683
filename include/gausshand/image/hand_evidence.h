// Hand-likeness of a depth region: cheap shape evidence that a candidate region of a depth
// image (a connected blob cut to a depth band and at the wrist, image/segmentation.h) is a
// hand and not another object. The segmenter scores every candidate with it and tracks the
// best, not the nearest (docs/hand_finding.md).
//
// Evidence, all in metres at the region's depth:
// - size: the area of the region's surface seen by the camera (sum over pixels of
//   z^2 / (fx fy)) and the palm radius, the largest distance transform value (a hand's
//   palm is a disc of radius about 3-5 cm; a head, a torso or a wall is larger);
// - fingers: on circles about the palm centre (radii palm_disc_factor, + finger_ring_step,
//   ... palm radii), the arcs inside the region between min_finger_width_m and
//   max_finger_width_m long are finger crossings; the finger count is the largest number
//   seen on each of finger_min_rings neighbouring circles (a finger crosses several, the
//   corner of a box, a cup or a ragged patch fewer; a box, a cup, a ball or a head has none);
// - forearm: the fraction of the candidate's pixels the wrist cut removed (an arm goes on
//   past the hand; objects end);
// - the image border: objects partly outside the image (a desk edge, a box at the
//   border) touch it along a long stretch, a hand rarely;
// - continuity: closeness of the region's centroid to where the hand is expected.
// The distance transform and the finger circles are computed on a 2x2-downsampled grid of
// the region's bounding box, closed by one cell (so that one-cell holes are not edges), with
// 3-4 chamfer distances; a measurement costs O(pixels).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct HandEvidenceOptions {
  // Hard limits: outside them a region is not a hand (score -infinity).
  double min_area_m2 = 0.002;  // a fist seen from the side is about 0.004 m^2
  double max_area_m2 = 0.030;  // an open hand facing the camera is about 0.015 m^2
  double min_palm_radius_m = 0.02;
  double max_palm_radius_m = 0.055;
  // Fingers: arcs on finger_rings circles of radii (palm_disc_factor + k finger_ring_step)
  // palm radii about the palm centre.
  double palm_disc_factor = 1.4;
  double finger_ring_step = 0.25;
  int finger_rings = 6;
  int finger_min_rings = 3;  // a finger crosses this many neighbouring circles
  double min_finger_width_m = 0.006;
  double max_finger_width_m = 0.028;
  // Score = finger_weight * min(fingers, max_counted_fingers) + forearm_weight [forearm]
  //       + continuity_weight * exp(-d^2 / (2 continuity_sigma_m^2)) - border_weight * b,
  // where [forearm] is 1 when the wrist cut removed at least min_forearm_fraction and at
  // most max_forearm_fraction of the candidate (more is a wall or a table), d the distance of the
  // centroid from the expected hand centre and b = clamp((contact - border_contact_free) /
  // border_contact_span, 0, 1), contact being the region's pixels on the image border per pixel of
  // its bounding box's half perimeter.
  double finger_weight = 0.5;
  int max_counted_fingers = 3;
  double forearm_weight = 0.75;
  double min_forearm_fraction = 0.15;
  double max_forearm_fraction = 0.7;
  double continuity_weight = 2.0;
  double continuity_sigma_m = 0.05;
  double border_weight = 2.0;
  double border_contact_free = 0.15;
  double border_contact_span = 0.35;
  // A region whose outline runs along a removed plane (a removed pixel within 2 pixels and
  // jump_m in depth: the surface went on into the plane) for more than this fraction of its
  // outline gets no forearm credit: what
  // plane removal leaves of an object standing on a table or in front of a wall (a torso
  // above the table, a cup, a box) is long and cut like a forearm; a hand there must show
  // fingers.
  double max_plane_contact = 0.05;
  double plane_contact_jump_m = 0.03;

  bool IsValid(std::string* error) const;
};

// The measurements of one region and its score (see HandEvidenceOptions).
struct HandEvidence {
  int pixel_count = 0;
  double area_m2 = 0.0;
  double palm_radius_m = 0.0;
  Eigen::Vector3d palm_centre_m = Eigen::Vector3d::Zero();  // camera frame
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();     // camera frame, mean 3D point
  int fingers = 0;
  double forearm_fraction = 0.0;  // removed by the wrist cut / (kept + removed)
  double border_contact = 0.0;
  double plane_contact = 0.0;    // outline pixels next to a removed plane / outline pixels
  double continuity = 0.0;       // exp(-d^2 / (2 sigma^2)); 0 without an expected centre
  bool within_limits = false;    // area and palm radius within the hard limits
  double score = 0.0;            // -infinity when !within_limits
  std::string Describe() const;  // one line: the measurements and the score
};

// Measures and scores regions; keeps its work buffers between calls (one per thread).
class HandEvidenceMeter {
 public:
  // `pixels`: the region, indices y * width + x into `depth` (metres, valid depth at every
  // one; at least one pixel), either all of it (`step` 1) or the pixels whose x and y are
  // even (`step` 2; each stands for 2x2 pixels); `removed_pixels`: how many (of the same
  // kind) the wrist cut took from the candidate; `expected_centre_m`: where the hand is expected
  // (camera frame), or null; `removed_by_planes`: the depth of the pixels plane removal set
  // to no data, 0 elsewhere (the image's size), or null (no plane contact). Precondition: depth has the
  // camera's size.
  void Measure(const DepthImage& depth, const Camera& camera, const std::vector<int>& pixels,
               int step, int removed_pixels, const Eigen::Vector3d* expected_centre_m,
               const HandEvidenceOptions& options, HandEvidence* evidence,
               const DepthImage* removed_by_planes = nullptr);

 private:
  std::vector<int> grid_;             // chamfer distances (0 outside the region) on the 2x2 grid
  std::vector<int> closed_;           // the grid dilated by one cell (for the closing)
  std::vector<int> ring_counts_;      // finger crossings per circle
  std::vector<uint8_t> ring_inside_;  // samples of one circle inside the region

  // Measure's steps on grid_ (gw x gh cells of 2x2 pixels from pixel (x0, y0), one empty
  // cell of margin). Plane contact: the fraction of outline cells (a 4-neighbour cell
  // outside the region) with a pixel removed by a plane within 2 pixels and
  // plane_contact_jump_m in depth of the cell's.
  double PlaneContact(const DepthImage& depth, const DepthImage& removed_by_planes, int x0, int y0, int gw, int gh,
                      double plane_contact_jump_m) const;
  // Closes grid_ and turns it into chamfer 3-4 distances to the outside; returns the cell
  // farthest from it (the palm centre) and its distance in *best_distance.
  int CloseAndChamfer(int gw, int gh, int* best_distance);
  // The fingers: arcs crossing finger_min_rings neighbouring circles about cell (pcx, pcy).
  int CountFingers(double palm_radius_m, int pcx, int pcy, int gw, int gh, double cell_m,
                   const HandEvidenceOptions& options);
};

}  // namespace gausshand

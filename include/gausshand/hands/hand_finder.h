// Finding every hand in a depth frame (docs/two_hands.md, "Hand finding"): the first stage
// when more than one hand may be in view.
//
// 1. Density clustering in two steps, after the two-hand systems this project descends
//    from: the valid depth points (every `stride`-th pixel in x and y, back-projected to
//    the camera frame) are clustered by DBSCAN with a fine radius (points with at least
//    `fine_min_points` neighbours within `fine_radius_m` are core points; clusters are
//    the core points reachable from one another, with the border points they reach; the
//    rest is noise: flying pixels, speckle). A hand's fingers are often cut from its palm
//    by depth jumps, so the fine clusters' centroids are clustered again with the coarse
//    radius `coarse_radius_m` (single linkage); fine clusters below `min_fine_points` are
//    noise. The fine step's neighbours are found on a voxel grid of the fine radius (each
//    pair of neighbouring voxels compared once), the coarse step's with a k-d tree
//    (nanoflann) over the centroids.
// 2. Clusters whose surface area (the sum over their pixels of z^2 / (fx fy)) is at least
//    `min_cluster_area_m2` are candidate regions. Each is handed, as a depth image of its
//    own pixels, to the one-hand segmenter (image/segmentation.h), which cuts it to a depth
//    band behind its nearest point, cuts the forearm at the wrist and scores it as a hand
//    (image/hand_evidence.h). A hand found is taken out of its cluster with its depth band
//    and the cluster searched again, so that two hands joined through the arms and the body
//    (one cluster) are both found.
// 3. A region with the area of two hands (`split_min_area_m2`) is split in two by 2-means
//    on its 3D points (seeded at the ends of its principal axis); the split is kept when
//    both halves score as hands and better than the region as one: hands that touch or
//    overlap.
// The hands found are returned best score first, at most `max_hands`.
//
// Each candidate region is segmented in its own crop (its bounding box with a margin, the
// camera's principal point moved), at the cost of its size rather than the frame's; the
// results are those of segmenting the whole frame.
// Cost: O(points log points) for the clustering, one pass over the stride cells that hold
// clustered points, then one segmentation per candidate (docs/two_hands.md, "Measured").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/image/segmentation.h"

namespace gausshand {

struct HandFinderOptions {
  SegmentationOptions segmentation;  // depth range, band, forearm cut, scoring (per region)
  int stride = 3;                    // sample every stride-th pixel in x and y (at 320x240)
  double fine_radius_m = 0.02;       // step 1: DBSCAN radius (about 2.5 samples at 0.5 m)
  int fine_min_points = 4;           // step 1: neighbours (itself included) of a core point
  int min_fine_points = 3;           // smaller fine clusters are noise
  double coarse_radius_m = 0.07;     // step 2: fine clusters whose centroids are this close join
  double min_cluster_area_m2 = 0.002;  // smaller clusters are not candidates (a fist ~0.004)
  int max_hands = 2;
  // Step 3: a region (the depth band the segmenter kept) of at least this area that is not
  // a hand, or is a hand of at least this area, is tried as two touching hands (an open
  // hand facing the camera is about 0.015 m^2).
  double split_min_area_m2 = 0.03;
  bool split_touching = true;

  bool IsValid(std::string* error) const;
};

// One density cluster (a candidate region before segmentation).
struct DensityCluster {
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  // camera frame
  double area_m2 = 0.0;
  int pixel_count = 0;  // full-resolution pixels assigned to it
  int x_begin = 0, y_begin = 0, x_end = 0, y_end = 0;
};

// One hand found.
struct FoundHand {
  HandSegmentation segmentation;  // its mask (wrist cut), region mask, score, centroid
  int cluster = -1;               // index into HandFinding::clusters
  bool split = false;             // separated from a touching hand (step 3)
};

struct HandFinding {
  std::vector<DensityCluster> clusters;  // largest first
  std::vector<FoundHand> hands;          // best score first
  Image<int16_t> cluster_labels;         // per pixel: cluster index, -1 none
};

// Finds hands; keeps work buffers across frames (one instance per thread).
class HandFinder {
 public:
  HandFinder();
  ~HandFinder();
  HandFinder(const HandFinder&) = delete;
  HandFinder& operator=(const HandFinder&) = delete;

  // `hints` (may be empty): where hands are expected (the previous poses' wrists); the hint
  // nearest a region's centroid, within segmentation.hint_radius_m, guides its wrist cut
  // and continuity. `removed_by_planes` as for HandSegmenter::Segment (may be null).
  // Errors only for bad input (size mismatch, invalid options); no hand is not an error.
  Status Find(const DepthImage& depth, const Camera& camera, const HandFinderOptions& options,
              const std::vector<WristHint>& hints, HandFinding* out,
              const DepthImage* removed_by_planes = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gausshand

// Quadtree decomposition of a segmented depth image into 2D Gaussians carrying depth
// (Sridhar et al. CVPR 2015, Sec. 4; docs/design.md "The image: quadtree Gaussians").
//
// Square root cells of `max_cell_px` tile the hand's bounding box on a fixed image-aligned
// grid (so the decomposition is stable from frame to frame). A cell is split into four while
// it is larger than `min_cell_px` and either the depth spread (max - min) of its hand pixels
// exceeds `max_depth_spread_m` or it is only partly covered by the hand. A leaf whose hand
// pixels cover at least `min_valid_fraction` of it becomes an isotropic 2D Gaussian: mean at
// the hand pixels' centroid (pixel centres, x right, y down), sigma `sigma_scale` times the
// cell side, depth the hand pixels' mean depth (metres). A 320x240 hand gives a few hundred.
//
// Optional per-Gaussian hand-part probabilities (from a per-pixel classifier, averaged over
// the leaf's hand pixels) let the energy weight model/image pairs by part agreement.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/parts.h"
#include "gausshand/image/image.h"
#include "gausshand/image/segmentation.h"

namespace gausshand {

struct QuadtreeOptions {
  int max_cell_px = 16;              // root cell side (power of two)
  int min_cell_px = 2;               // smallest cell side (power of two)
  double max_depth_spread_m = 0.015; // split cells whose depth spread exceeds this
  double min_valid_fraction = 0.5;   // leaves with fewer hand pixels are dropped
  double sigma_scale = 0.5;          // sigma = sigma_scale * cell side (pixels)
  bool IsValid(std::string* error) const;
};

// One image Gaussian.
struct ImageGaussian {
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();  // pixel coordinates
  double sigma_px = 1.0;                             // isotropic standard deviation, pixels
  double depth_m = 0.0;                              // mean depth of the cell's hand pixels
  int x = 0, y = 0, size_px = 1;                     // the leaf cell (top-left, side)
  int pixel_count = 0;                               // hand pixels in the cell
};

// Per-pixel hand-part probabilities (kNumParts per pixel, row-major, pixel-major):
// data[(y * width + x) * kNumParts + part]. Produced by a part classifier (issue 5).
struct PartProbabilityImage {
  int width = 0;
  int height = 0;
  std::vector<float> data;
};

struct ImageGaussians {
  std::vector<ImageGaussian> gaussians;
  // Empty, or one probability vector per Gaussian (sums to 1).
  std::vector<std::array<float, kNumParts>> part_probabilities;
  // Self-overlap sum over Gaussians of D_jj = pi sigma_j^2 (normalizer of E_sim).
  double self_overlap = 0.0;
};

// Decomposes the hand pixels of `segmentation` (over `depth`) into Gaussians; `out` keeps its
// capacity across calls. Precondition: segmentation.mask has the size of `depth`. An
// empty segmentation gives no Gaussians. O(hand pixels * tree levels).
void DecomposeDepth(const DepthImage& depth, const HandSegmentation& segmentation,
                    const QuadtreeOptions& options, ImageGaussians* out);

// Fills out->part_probabilities with each leaf's average over its hand pixels.
// Error when the probability image does not match the mask's size.
Status AttachPartProbabilities(const PartProbabilityImage& probabilities,
                               const HandSegmentation& segmentation, ImageGaussians* out);

}  // namespace gausshand

// Colour views as sums of 2D Gaussians (docs/multiview.md; Sridhar et al. ICCV 2013, 3DV
// 2014): a quadtree over the hand's region of a calibrated colour view whose leaves are
// cells of near-uniform colour, each one an isotropic 2D Gaussian carrying its mean colour.
// This is what the colour term of the energy (energy/color_energy.h) compares the projected
// model Gaussians with, as ImageGaussians (image/quadtree.h) are for depth.
//
// Colours are RGB in [0, 1], the colour space of the model Gaussians' `color`
// (model/hand_model.h). Pixel coordinates are the colour view's own (its Camera).
//
// The region comes from one of two places: the depth camera's hand segmentation carried
// into the view (ProjectDepthRegionToView: depth + colour tracking, and the skin samples of
// a learned skin model), or the view's own skin probabilities (FindSkinRegion: colour
// only). The quadtree then follows DecomposeDepth (image/quadtree.h): root cells of
// `max_cell_px` on a fixed image-aligned grid, split into four while larger than
// `min_cell_px` and either only partly inside the region or of a colour spread above
// `max_color_spread`; a leaf with at least `min_valid_fraction` of its pixels in the region
// is a Gaussian.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/image/skin_model.h"

namespace gausshand {

// One colour image Gaussian: a quadtree leaf.
struct ColorImageGaussian {
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();  // pixel coordinates in the view
  double sigma_px = 1.0;                               // isotropic standard deviation, pixels
  Eigen::Vector3d color = Eigen::Vector3d::Zero();     // mean RGB of the leaf's pixels, [0, 1]
  double skin = 0.0;      // mean skin probability of the leaf's pixels, [0, 1]
  int x = 0, y = 0, size_px = 1;  // the leaf cell (top-left, side)
  int pixel_count = 0;            // pixels of the hand's region in the cell
};

// The decomposition of one colour view.
struct ColorImageGaussians {
  int width = 0, height = 0;  // the view's image size
  std::vector<ColorImageGaussian> gaussians;
  // Sum over Gaussians of D_jj = pi sigma_j^2 (normaliser of the colour similarity).
  double self_overlap = 0.0;
};

// A region of a colour view: the pixels to decompose (1 = in, 0 = out) and their bounding
// box [begin, end). Empty (pixel_count 0) when nothing is in it. The functions below fill
// the box and count; for a mask made by hand, SetRegionBox does.
struct ColorRegion {
  Image<uint8_t> mask;  // the view's size
  int x_begin = 0, y_begin = 0, x_end = 0, y_end = 0;
  int pixel_count = 0;
};

// Sets region->x_begin ... y_end and pixel_count from region->mask (values 0 or 1).
void SetRegionBox(ColorRegion* region);

struct RegionProjectionOptions {
  // A hand pixel is hidden in the view when a non-hand depth pixel lands on it nearer to
  // the colour camera by more than this (metres): an object between the hand and the view.
  double occlusion_margin_m = 0.02;
  // Each depth pixel is drawn as a square of its footprint in the view times this (> 1
  // closes the gaps between neighbouring points on surfaces seen more obliquely).
  double splat_scale = 1.5;
  int close_px = 1;   // morphological closing (fills pinholes); 0 = none
  int margin_px = 0;  // dilation after it (the tracking region's margin); 0 = none
  bool IsValid(std::string* error) const;
};

// Carries the depth camera's hand region into a colour view: each pixel of `hand_mask`
// (over `depth`, metres, 0 = none) is back-projected with `depth_camera`, moved by
// CameraFromDepth(depth_camera, color_camera) and projected with `color_camera`, drawn as a
// square splat (footprint f_c z_d / (f_d z_c) pixels, times splat_scale) with a z-buffer in
// which the other valid depth pixels compete (occlusion); then closed and dilated.
// Occluders are looked for around the hand (its box in the depth image grown by half its
// size each side) and no farther than 10 cm behind its farthest point: the colour cameras
// are assumed to look at the hand from the depth camera's side, not from behind it.
// Points less than 1 cm in front of the colour camera are skipped. Errors: a mask or depth
// image not of the depth camera's size, invalid cameras or options.
// Keeps its work buffers between calls; one instance per thread.
class RegionProjector {
 public:
  Status Project(const DepthImage& depth, const Image<uint8_t>& hand_mask, const Camera& depth_camera,
                 const Camera& color_camera, const RegionProjectionOptions& options, ColorRegion* out);

 private:
  struct Splat {
    int u0, u1, v0, v1;  // pixel range in the view, inclusive
    float z;             // depth in the colour camera (metres)
    bool hand;
  };
  std::vector<Splat> splats_;
  std::vector<float> hand_z_, other_z_;  // z-buffers of the region of interest
  std::vector<uint8_t> scratch_;
  Image<uint8_t> crop_, filtered_;
};

// One RegionProjector::Project with buffers of its own.
Status ProjectDepthRegionToView(const DepthImage& depth, const Image<uint8_t>& hand_mask,
                                const Camera& depth_camera, const Camera& color_camera,
                                const RegionProjectionOptions& options, ColorRegion* out);

struct SkinRegionOptions {
  double threshold = 0.5;        // skin pixels: P(skin) >= threshold
  int max_components = 2;        // keep the largest 4-connected skin components (hand, forearm)
  int min_component_pixels = 40; // ... with at least this many pixels (at 320x240)
  int margin_px = 2;             // dilation of the kept components (pixels)
  bool IsValid(std::string* error) const;
};

// The skin region of a colour view for colour-only tracking: pixels with P(skin) >=
// threshold, the `max_components` largest 4-connected components of at least
// `min_component_pixels`, dilated by `margin_px`. An image without skin gives an empty
// region (not an error). `probability` (optional) receives the per-pixel probabilities of
// the whole view. Keeps its work buffers between calls; one instance per thread.
class SkinRegionFinder {
 public:
  // With `window` (optional, image/segmentation.h; clipped to the image): only the pixels
  // of the window grown by margin_px are looked at, and the region is cut to the window.
  // With every component kept (max_components at least their number, min_component_pixels
  // 1) that is the whole view's region cut to the window, at the window's cost.
  Status Find(const ColorImage& image, const SkinModel& skin, const SkinRegionOptions& options, ColorRegion* out,
              Image<float>* probability = nullptr, const PixelWindow* window = nullptr);

 private:
  struct Run {
    int y, x0, x1;  // row and [x0, x1) of skin pixels in the scanned box
    int parent;     // union-find over runs
  };
  std::vector<Run> runs_;
  std::vector<int> row_runs_;  // runs of row y: [row_runs_[y], row_runs_[y + 1])
  std::vector<int> sizes_, order_;
  std::vector<uint8_t> keep_, scratch_;
  Image<uint8_t> kept_, dilated_;
};

// One SkinRegionFinder::Find of the whole view with buffers of its own.
Status FindSkinRegion(const ColorImage& image, const SkinModel& skin, const SkinRegionOptions& options,
                      ColorRegion* out, Image<float>* probability = nullptr);

struct ColorQuadtreeOptions {
  int max_cell_px = 16;  // root cell side (power of two)
  int min_cell_px = 2;   // smallest cell side (power of two)
  // Split cells whose colour spread exceeds this: the RMS distance of the cell's pixel
  // colours to their mean, sqrt(var R + var G + var B), colours in [0, 1]. 0.1 lies between
  // the spread of one surface under sensor noise (sigma 3 levels: 0.02) and the contrast of
  // skin with a background (light skin against mid grey: 0.5).
  double max_color_spread = 0.1;
  double min_valid_fraction = 0.5;  // leaves with fewer region pixels are dropped
  double sigma_scale = 0.5;         // sigma = sigma_scale * cell side (pixels)
  bool IsValid(std::string* error) const;
};

// Decomposes one colour view; keeps its work buffers between calls (no allocation once
// grown). One instance per thread.
class ColorDecomposer {
 public:
  // Decomposes the pixels of `region` in `image` into `out` (capacity kept). Each leaf's
  // mean is the centroid of its region pixels (pixel centres), `color` their mean RGB in
  // [0, 1], `skin` their mean P(skin) under `skin`, sigma sigma_scale * side; self_overlap
  // the sum of pi sigma^2. An empty region gives no Gaussians. Errors: an empty image, a
  // region mask not of the image's size, invalid options (out is then emptied).
  // Cost: one pass over the region's bounding box plus the tree over 2 x 2 cell sums.
  Status Decompose(const ColorImage& image, const ColorRegion& region, const SkinModel& skin,
                   const ColorQuadtreeOptions& options, ColorImageGaussians* out);

 private:
  std::vector<float> sums_;  // per min cell of the grid: count, x, y, r, g, b, rr, gg, bb, skin
};

// One call of ColorDecomposer::Decompose with buffers of its own.
Status DecomposeColor(const ColorImage& image, const ColorRegion& region, const SkinModel& skin,
                      const ColorQuadtreeOptions& options, ColorImageGaussians* out);

}  // namespace gausshand

// The hand region of a depth frame: the pixels the part classifier looks at. A simple,
// fast segmentation by a depth band behind the nearest surface (the hand is assumed to be
// the object nearest to the camera), limited to a ball around that nearest surface, and
// to the depth-connected component (neighbours closer in depth than jump_m) that holds
// most of the nearest surface, so a wall behind the hand or an object beside it drops out.
// The forearm is kept (the forest labels it). The forest's features read
// pixels outside the region as background (a large constant depth), exactly as in
// training, so the same function must be used to prepare training and test frames.
#pragma once

#include <cstdint>
#include <string>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct HandRegionOptions {
  double min_depth_m = 0.1;  // valid depth range; outside it pixels are ignored
  double max_depth_m = 1.5;
  // Depth band kept behind the nearest surface (metres).
  double band_m = 0.18;
  // The "nearest surface" is the depth below which this many valid pixels lie (a robust
  // minimum that ignores isolated flying pixels).
  int nearest_min_pixels = 30;
  // Pixels farther than this (3D distance, metres) from the nearest surface's point are
  // dropped (clutter at the same depth elsewhere in the image).
  double max_radius_m = 0.30;
  // Keep only the depth-connected component holding the nearest surface (4-neighbours
  // whose depths differ by less than jump_m are connected).
  bool connected = true;
  double jump_m = 0.03;
  // Fewer region pixels than this means "no hand".
  int min_region_pixels = 40;

  bool IsValid(std::string* error) const;
};

// A binary mask (1 = hand region) of the depth image's size, its bounding box and counts.
struct HandRegion {
  Image<uint8_t> mask;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // bounding box, inclusive-exclusive: [x0, x1) x [y0, y1)
  int num_pixels = 0;
  double nearest_depth_m = 0.0;
  bool empty() const { return num_pixels == 0; }
};

// Computes the hand region of `depth` (metres, 0 = invalid). Returns an error when the
// image is empty or its size disagrees with `camera`, or when fewer than
// min_region_pixels pixels qualify ("no hand"; `region` is then empty but sized).
// With `within` (the depth image's size), only pixels where it is non-zero are looked at:
// e.g. the hand the segmentation chose (HandSegmentation::region_mask), so that the nearest
// surface is the hand's, not a nearer object's.
Status FindHandRegion(const DepthImage& depth, const Camera& camera,
                      const HandRegionOptions& options, HandRegion* region,
                      const Image<uint8_t>* within = nullptr);

// Wraps an externally computed mask (e.g. the tracker's segmentation) as a HandRegion:
// fills the bounding box and counts. Pixels with mask != 0 and valid depth are kept.
Status HandRegionFromMask(const DepthImage& depth, const Image<uint8_t>& mask, HandRegion* region);

}  // namespace gausshand

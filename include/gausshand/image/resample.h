// Working resolution: depth cameras such as the RealSense SR305 deliver 640x480, while the
// tracker's budgets and the forest's training are for 320x240 (docs/design.md "Budgets"). A
// depth image is reduced by an integer factor n with a camera to match, so that metric
// results (joints in metres, camera frame) do not depend on the input resolution.
#pragma once

#include <string>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct DownsampleOptions {
  // Only pixels within this depth of the block's nearest valid pixel are averaged, so a
  // block on a finger's edge takes the finger's depth instead of a "flying pixel" between
  // the finger and the background.
  double edge_m = 0.02;
  // A block is valid when more than this fraction of its pixels are valid (> 0).
  double min_valid_fraction = 0.5;
  bool IsValid(std::string* error) const;
};

// The smallest integer factor n >= 1 with width / n <= max_width (max_width >= 1).
int DownsampleFactor(int width, int max_width);

// Reduces `depth` (metres, 0 = invalid), seen by `camera`, by `factor` (1..16): output pixel
// (x, y) summarizes the input block [n x, n x + n) x [n y, n y + n) as described in
// DownsampleOptions; a trailing partial block is dropped. `out_camera` is `camera` with
// size floor(w / n) x floor(h / n), fx / n, fy / n and centre (c + 0.5) / n - 0.5 (pixel
// centres at integer coordinates), so Unproject of an output pixel lands at the centre of
// its input block. Errors: sizes not matching the camera, factor out of range, image
// smaller than one block, invalid options. `out` and `out_camera` may not alias the inputs.
Status DownsampleDepth(const DepthImage& depth, const Camera& camera, int factor,
                       const DownsampleOptions& options, DepthImage* out, Camera* out_camera);

}  // namespace gausshand

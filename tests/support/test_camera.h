// Test support: a pinhole camera written in one line, for the tests that need intrinsics
// other than Camera's defaults (the Dexter 1's, 320 x 240).
#pragma once

#include "gausshand/image/camera.h"

namespace gausshand {

// A camera of `width` x `height` pixels with focal lengths (fx, fy) and principal point
// (cx, cy) in pixels; every other field keeps Camera's default.
inline Camera PinholeCamera(int width, int height, double fx, double fy, double cx, double cy) {
  Camera c;
  c.width = width, c.height = height;
  c.fx = fx, c.fy = fy;
  c.cx = cx, c.cy = cy;
  return c;
}

}  // namespace gausshand

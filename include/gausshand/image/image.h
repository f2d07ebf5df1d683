// Images and frames. A DepthImage holds metres as float (0 = no data); a ColorImage holds
// 8-bit RGB; a LabelImage holds one hand-part id per pixel (core/parts.h). A Frame is what
// the tracker consumes: one depth image with its camera, optional colour views, a time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"

namespace gausshand {

// Row-major single-plane image of T. Pixel (x, y) is data[y * width + x].
template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, T fill = T()) : width(w), height(h), data(static_cast<size_t>(w) * h, fill) {}
  bool empty() const { return width == 0 || height == 0; }
  T& at(int x, int y) { return data[static_cast<size_t>(y) * width + x]; }
  const T& at(int x, int y) const { return data[static_cast<size_t>(y) * width + x]; }
  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

using DepthImage = Image<float>;      // metres, 0 = invalid
using LabelImage = Image<uint8_t>;    // part ids
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};
using ColorImage = Image<Rgb>;

struct ColorView {
  Camera camera;
  ColorImage image;
};

struct Frame {
  int index = 0;
  double time_s = 0.0;
  Camera depth_camera;
  DepthImage depth;
  std::vector<ColorView> color_views;  // optional
  // The depth (metres) of the pixels plane removal set to no data, 0 elsewhere
  // (ReduceToWorkingResolution, image/plane_removal.h); empty when none were removed, else
  // the depth image's size.
  DepthImage removed_by_planes;

  // Checks sizes against the cameras and that depths are finite and >= 0.
  Status Validate() const;
};

}  // namespace gausshand

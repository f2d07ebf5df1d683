#include "gausshand/image/resample.h"

#include <cmath>
#include <limits>
#include <string>

namespace gausshand {

bool DownsampleOptions::IsValid(std::string* error) const {
  if (!(edge_m > 0 && edge_m < 1.0))
    return Invalid(error, "downsample options: edge_m must be in (0, 1) m");
  if (!(min_valid_fraction >= 0 && min_valid_fraction < 1.0))
    return Invalid(error, "downsample options: min_valid_fraction must be in [0, 1)");
  return true;
}

int DownsampleFactor(int width, int max_width) {
  if (max_width < 1 || width <= max_width) return 1;
  return (width + max_width - 1) / max_width;
}

Status DownsampleDepth(const DepthImage& depth, const Camera& camera, int factor,
                       const DownsampleOptions& options, DepthImage* out, Camera* out_camera) {
  GH_CHECK(out != nullptr && out_camera != nullptr, "downsample outputs are null");
  GH_CHECK(out != &depth && out_camera != &camera, "downsample outputs alias the inputs");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (factor < 1 || factor > 16)
    return Status::Error("downsample: factor must be in 1..16, is " + std::to_string(factor));
  if (depth.width != camera.width || depth.height != camera.height ||
      depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return Status::Error("downsample: depth image " + std::to_string(depth.width) + "x" +
                         std::to_string(depth.height) + " does not match camera '" + camera.name + "' (" +
                         std::to_string(camera.width) + "x" + std::to_string(camera.height) + ")");
  const int w = depth.width / factor, h = depth.height / factor;
  if (w < 1 || h < 1)
    return Status::Error("downsample: " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                         " image is smaller than one " + std::to_string(factor) + "x" +
                         std::to_string(factor) + " block");
  *out_camera = camera;
  out_camera->width = w;
  out_camera->height = h;
  out_camera->fx = camera.fx / factor;
  out_camera->fy = camera.fy / factor;
  out_camera->cx = (camera.cx + 0.5) / factor - 0.5;
  out_camera->cy = (camera.cy + 0.5) / factor - 0.5;
  *out = DepthImage(w, h, 0.0f);
  if (factor == 1) {
    out->data = depth.data;
    return Status::Ok();
  }
  const int block = factor * factor;
  const float edge = static_cast<float>(options.edge_m);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int valid = 0;
      float nearest = std::numeric_limits<float>::infinity();
      for (int j = 0; j < factor; ++j) {
        const float* row = &depth.data[static_cast<size_t>(y * factor + j) * depth.width + x * factor];
        for (int i = 0; i < factor; ++i) {
          if (!(row[i] > 0) || !std::isfinite(row[i])) continue;
          ++valid;
          nearest = std::min(nearest, row[i]);
        }
      }
      if (valid == 0 || valid <= options.min_valid_fraction * block) continue;
      double sum = 0;
      int count = 0;
      for (int j = 0; j < factor; ++j) {
        const float* row = &depth.data[static_cast<size_t>(y * factor + j) * depth.width + x * factor];
        for (int i = 0; i < factor; ++i) {
          if (row[i] > 0 && std::isfinite(row[i]) && row[i] <= nearest + edge) {
            sum += row[i];
            ++count;
          }
        }
      }
      out->at(x, y) = static_cast<float>(sum / count);
    }
  }
  return Status::Ok();
}

}  // namespace gausshand

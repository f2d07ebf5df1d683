#include "image/mask_filter.h"

#include <algorithm>

namespace gausshand::image_internal {
namespace {

// One pass of the separable filter along rows (stride 1) or columns (stride width), with a
// running count of ones in the window so that the cost does not depend on the radius.
void FilterLine(const uint8_t* in, int n, int stride, int radius, bool dilate, uint8_t* out) {
  int ones = 0;
  for (int i = 0; i < std::min(radius, n); ++i) ones += in[static_cast<size_t>(i) * stride] != 0;
  for (int i = 0; i < n; ++i) {
    const int add = i + radius, remove = i - radius - 1;
    if (add < n) ones += in[static_cast<size_t>(add) * stride] != 0;
    if (remove >= 0) ones -= in[static_cast<size_t>(remove) * stride] != 0;
    const int window = std::min(n - 1, i + radius) - std::max(0, i - radius) + 1;
    out[static_cast<size_t>(i) * stride] = dilate ? ones > 0 : ones == window;
  }
}

}  // namespace

void FilterMask(const Image<uint8_t>& in, int radius, bool dilate, std::vector<uint8_t>* scratch,
                Image<uint8_t>* out) {
  out->width = in.width;
  out->height = in.height;
  out->data.resize(in.data.size());
  if (radius <= 0) {
    for (size_t i = 0; i < in.data.size(); ++i) out->data[i] = in.data[i] != 0;
    return;
  }
  scratch->resize(in.data.size());
  for (int y = 0; y < in.height; ++y) {
    const size_t row = static_cast<size_t>(y) * in.width;
    FilterLine(&in.data[row], in.width, 1, radius, dilate, &(*scratch)[row]);
  }
  for (int x = 0; x < in.width; ++x)
    FilterLine(&(*scratch)[x], in.height, in.width, radius, dilate, &out->data[x]);
}

}  // namespace gausshand::image_internal

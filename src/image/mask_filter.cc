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
  const int w = in.width, h = in.height;
  for (int y = 0; y < h; ++y) {
    const size_t row = static_cast<size_t>(y) * w;
    FilterLine(&in.data[row], w, 1, radius, dilate, &(*scratch)[row]);
  }
  // Columns: a running count per column over rows [y - radius, y + radius], row by row so
  // that memory is read in order.
  std::vector<int> ones(w, 0);
  auto row_of = [&](int y) { return &(*scratch)[static_cast<size_t>(y) * w]; };
  for (int y = 0; y < std::min(radius, h); ++y) {
    const uint8_t* r = row_of(y);
    for (int x = 0; x < w; ++x) ones[x] += r[x];
  }
  for (int y = 0; y < h; ++y) {
    if (y + radius < h) {
      const uint8_t* r = row_of(y + radius);
      for (int x = 0; x < w; ++x) ones[x] += r[x];
    }
    if (y - radius - 1 >= 0) {
      const uint8_t* r = row_of(y - radius - 1);
      for (int x = 0; x < w; ++x) ones[x] -= r[x];
    }
    const int window = std::min(h - 1, y + radius) - std::max(0, y - radius) + 1;
    uint8_t* o = &out->data[static_cast<size_t>(y) * w];
    if (dilate) {
      for (int x = 0; x < w; ++x) o[x] = ones[x] > 0;
    } else {
      for (int x = 0; x < w; ++x) o[x] = ones[x] == window;
    }
  }
}

}  // namespace gausshand::image_internal

// Private helpers of the image module: square-window filters of binary masks (dilation and
// erosion), shared by the skin model's learning and the colour regions.
#pragma once

#include <cstdint>
#include <vector>

#include "gausshand/image/image.h"

namespace gausshand::image_internal {

// out(x, y) = max (dilate = true) or min (false) of `in` over the square window of half side
// `radius` about (x, y), clipped at the image border (outside pixels are ignored). Values
// are 0 or 1. `scratch` and `out` keep their capacity; `out` may not alias `in`.
void FilterMask(const Image<uint8_t>& in, int radius, bool dilate, std::vector<uint8_t>* scratch,
                Image<uint8_t>* out);

}  // namespace gausshand::image_internal

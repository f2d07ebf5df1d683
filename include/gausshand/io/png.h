// PNG images of the sequence format (docs/sequences.md "Layout"): 16-bit single-channel
// depth (stored value * depth_unit_m = metres, 0 = no data), 8-bit single-channel hand-part
// labels and 8-bit RGB colour views. Readers check the bit depth, channel count and,
// when asked, the size, and every error names the file. Writers are atomic: the image is
// encoded in memory and then written with WriteFileAtomically, so a failure never leaves
// a half-written PNG in place of an earlier good one.
#pragma once

#include <string>

#include "gausshand/core/status.h"
#include "gausshand/image/image.h"

namespace gausshand {

// Reads a 16-bit single-channel PNG into `*depth` in metres: value * depth_unit_m; value 0
// (no data) stays 0. Rejects 8-bit, multi-channel, unreadable or truncated files, and,
// when expected_width/expected_height are > 0, a different size.
// Precondition: depth_unit_m > 0.
Status ReadDepthPng(const std::string& path, double depth_unit_m, DepthImage* depth,
                    int expected_width = 0, int expected_height = 0);

// Encodes `depth` (metres) as 16-bit PNG bytes: value = round(depth / depth_unit_m),
// clamped to 0..65535; non-finite or non-positive depths become 0 (no data).
Status EncodeDepthPng(const DepthImage& depth, double depth_unit_m, std::string* png_bytes);
// EncodeDepthPng, then writes `path` atomically. Error names the file.
Status WriteDepthPng(const std::string& path, const DepthImage& depth, double depth_unit_m);

// 8-bit single-channel label PNG (hand-part ids, core/parts.h). Same checks as depth.
Status ReadLabelPng(const std::string& path, LabelImage* labels, int expected_width = 0,
                    int expected_height = 0);
Status WriteLabelPng(const std::string& path, const LabelImage& labels);

// 8-bit RGB colour PNG (an 8-bit grey PNG is accepted and expanded to RGB; alpha is
// dropped). Pixels are in R, G, B order in memory.
Status ReadColorPng(const std::string& path, ColorImage* image, int expected_width = 0,
                    int expected_height = 0);
Status WriteColorPng(const std::string& path, const ColorImage& image);

}  // namespace gausshand

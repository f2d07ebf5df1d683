// libFuzzer harness: depth, label and colour PNG readers (io/png.h). A decoded image must
// have the size it claims and finite, non-negative depths.
#include <cmath>
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/io/png.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  const std::string path = fuzz::WriteScratchFile("frame.png", data, size);
  DepthImage depth;
  Status status = ReadDepthPng(path, 0.001, &depth);
  fuzz::CheckStatus(status, path);
  if (status.ok()) {
    if (depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
      fuzz::FuzzFail("depth size mismatch");
    for (float d : depth.data)
      if (!std::isfinite(d) || d < 0.0f) fuzz::FuzzFail("bad depth value");
  }
  status = ReadDepthPng(path, 0.001, &depth, 320, 240);
  fuzz::CheckStatus(status, path);
  if (status.ok() && (depth.width != 320 || depth.height != 240)) fuzz::FuzzFail("size check");
  LabelImage labels;
  status = ReadLabelPng(path, &labels);
  fuzz::CheckStatus(status, path);
  if (status.ok() && labels.data.size() != static_cast<size_t>(labels.width) * labels.height)
    fuzz::FuzzFail("label size mismatch");
  ColorImage color;
  status = ReadColorPng(path, &color);
  fuzz::CheckStatus(status, path);
  if (status.ok() && color.data.size() != static_cast<size_t>(color.width) * color.height)
    fuzz::FuzzFail("colour size mismatch");
  return 0;
}

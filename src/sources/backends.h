// The backends behind OpenFrameSource (gausshand/sources/frame_source.h), one file each,
// and the small pieces they share. Private to the sources module.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "gausshand/sources/frame_source.h"

namespace gausshand {
namespace sources_internal {

// "pngdir:FOLDER" (pngdir_source.cc).
Status OpenPngDirSource(const std::string& folder, const FrameSourceOptions& options,
                        std::unique_ptr<FrameSource>* source);
#ifdef GAUSSHAND_WITH_FREENECT
// "kinect1[:N]" (freenect_source.cc).
Status OpenFreenectSource(int device_index, const FrameSourceOptions& options,
                          std::unique_ptr<FrameSource>* source);
#endif
#ifdef GAUSSHAND_WITH_OPENNI2
// "openni2[:FILE.oni]" (openni2_source.cc); `file` empty: the first device.
Status OpenOpenNI2Source(const std::string& file, const FrameSourceOptions& options,
                         std::unique_ptr<FrameSource>* source);
#endif

// Frames lost between two delivered ones whose device clock (or counter) advanced by
// `elapsed` with a nominal `period` per frame: round(elapsed / period) - 1, at least 0.
inline int64_t FramesLostInGap(double elapsed, double period) {
  if (!(period > 0) || !(elapsed > 0)) return 0;
  const int64_t steps = std::llround(elapsed / period);
  return steps > 1 ? steps - 1 : 0;
}

// The steady-clock time `seconds` from now.
inline std::chrono::steady_clock::time_point DeadlineAfter(double seconds) {
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(seconds));
}

// "2.0 s" for messages.
std::string SecondsText(double seconds);

}  // namespace sources_internal
}  // namespace gausshand

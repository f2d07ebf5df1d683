// The backends behind OpenFrameSource (gausshand/sources/frame_source.h), one file each,
// and the small pieces they share. Private to the sources module.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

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

// What every backend does with the frames it delivers and at its end: index counting,
// the Frame's fields, finished() and end_reason(), dropped_frames().
class SourceBase : public FrameSource {
 public:
  bool finished() const override { return finished_; }
  std::string end_reason() const override { return end_reason_; }
  int dropped_frames() const override { return static_cast<int>(dropped_); }

 protected:
  // Fills *frame with the next frame: index, time_s, the depth camera and depth; no colour
  // views, nothing removed by planes.
  void Deliver(double time_s, const Camera& camera, DepthImage depth, Frame* frame) {
    frame->index = delivered_++;
    frame->time_s = time_s;
    frame->depth_camera = camera;
    frame->depth = std::move(depth);
    frame->color_views.clear();
    frame->removed_by_planes = DepthImage();
  }
  // Ends the source (Next() without a frame); returns Ok for `return Finish(...)`.
  Status Finish(const std::string& reason) {
    finished_ = true;
    end_reason_ = reason;
    return Status::Ok();
  }
  int delivered() const { return delivered_; }
  void AddDropped(int64_t frames) { dropped_ += frames; }

 private:
  int delivered_ = 0;
  int64_t dropped_ = 0;
  bool finished_ = false;
  std::string end_reason_;
};

// Creates an S, opens it with S::Open(args...) and hands it over when that succeeds.
template <class S, class... Args>
Status OpenAs(std::unique_ptr<FrameSource>* source, const Args&... args) {
  auto opened = std::make_unique<S>();
  GH_RETURN_IF_ERROR(opened->Open(args...));
  *source = std::move(opened);
  return Status::Ok();
}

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

// FrameSource: where depth frames come from, behind one small interface, so that the
// tracker, `gausshand live` and the Python bindings read a sequence folder on disk, a
// folder another program is writing, or a live camera the same way.
//
//   std::unique_ptr<FrameSource> source;
//   Status s = OpenFrameSource("kinect1", {}, &source);   // or a folder, "openni2:FILE.oni"
//   Frame frame;
//   while ((s = source->Next(&frame)).ok() && !source->finished()) tracker->track(frame);
//
// Every backend reports failures (no device, a recording that ends early, a wrong pixel
// format, a frame that arrives too late) as a Status naming the source and the problem;
// none of them throws or aborts on bad input.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct FrameSourceOptions {
  // Seconds Next() waits for a frame before it reports a timeout (live backends and
  // watched folders; reading a finished recording never waits).
  double timeout_s = 2.0;
  // Live backends: replay at the recording's own rate (true) or as fast as possible.
  bool real_time = false;
  bool IsValid(std::string* error) const;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // What the source is, for messages: "sequence /path", "kinect1 #0", "openni2 file.oni".
  virtual std::string description() const = 0;
  // The depth camera (intrinsics, size, depth unit); valid after a successful open.
  virtual const Camera& depth_camera() const = 0;

  // The next frame: depth in metres (0 = no data), the depth camera filled in, index
  // counting frames delivered from 0, time_s the frame's own timestamp in seconds (from
  // the device clock or the recording; monotonic). When the source has no more frames
  // (the end of a recording, a camera unplugged), returns Ok with finished() true and
  // leaves *frame untouched. A frame lost on the way (a gap in the device's frame
  // counter) is counted in dropped_frames(), not reported as an error.
  virtual Status Next(Frame* frame) = 0;
  // True once the source has delivered its last frame.
  virtual bool finished() const = 0;
  // Frames the device produced that never reached Next() (gaps in its counter).
  virtual int dropped_frames() const { return 0; }

  // Stops the device / closes files. Idempotent; the destructor calls it.
  virtual void Close() {}
};

// A sequence folder (FORMATS.md): frames 0..frame_count-1 in order, time_s = i / fps.
Status OpenSequenceSource(const std::string& folder, const FrameSourceOptions& options,
                          std::unique_ptr<FrameSource>* source);

// Opens a source by name, as `gausshand live --source` takes it:
//   a folder holding sequence.json    the sequence
//   "kinect1" or "kinect1:N"          Kinect v1 number N through libfreenect
//   "openni2" or "openni2:FILE.oni"   the first OpenNI2 device, or a recording
//   "pngdir:FOLDER"                   16-bit depth PNGs another program writes into FOLDER
// Backends not compiled in (AvailableFrameSources()) give an error saying so.
Status OpenFrameSource(const std::string& name, const FrameSourceOptions& options,
                       std::unique_ptr<FrameSource>* source);

// The backends this build has: always "sequence" (and "pngdir"); "kinect1" and "openni2"
// when libfreenect and OpenNI2 were found at build time.
std::vector<std::string> AvailableFrameSources();

}  // namespace gausshand

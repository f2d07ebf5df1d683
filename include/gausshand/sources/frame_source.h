// FrameSource: where depth frames come from, behind one small interface, so that the
// tracker, `gausshand live` and the Python bindings read a sequence folder on disk, a
// folder another program is writing, or a live camera the same way.
//
//   std::unique_ptr<FrameSource> source;
//   Status s = OpenFrameSource("kinect1", {}, &source);   // or a folder, "openni2:FILE.oni"
//   Frame frame;
//   while ((s = source->Next(&frame)).ok() && !source->finished()) tracker->track(frame);
//   if (!s.ok()) ...;  // an error; otherwise source->end_reason() says why it ended
//
// Every backend reports failures (no device, a corrupt recording, a wrong pixel format, a
// frame that arrives too late) as a Status naming the source and the problem; none of them
// throws or aborts on bad input. The backends, their names, units, intrinsics, timestamps
// and how each is tested without hardware: docs/sources.md.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct FrameSourceOptions {
  // Seconds Next() waits for a frame before it reports a timeout (live backends and
  // watched folders; reading a sequence folder never waits).
  double timeout_s = 2.0;
  // Recordings (openni2:FILE.oni): true replays at the recording's own rate, false as fast
  // as the reader asks. kinect1: true drops the oldest queued frame when the reader falls
  // behind, false holds the device's thread until the reader takes a frame (the camera
  // then drops frames itself); either way a lost frame is a gap in the device's
  // timestamps, counted in dropped_frames(). libfreenect's playback library, fakenect,
  // always replays at the recording's rate. OpenNI2 devices keep only their newest frame
  // whatever this says.
  bool real_time = false;
  // pngdir: the depth camera (intrinsics, size, depth_unit_m). Unset: the first camera
  // of FOLDER/sequence.json, which must then exist.
  std::optional<Camera> camera;
  // pngdir: frames per second, for time_s = (number - first number) / fps, when FOLDER has
  // no sequence.json (whose fps wins otherwise).
  double fps = 30.0;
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
  // the device clock or the recording, 0 at the first frame; increasing). When the
  // source has no more frames (the end of a recording, a camera unplugged, Close()),
  // returns Ok, leaves *frame untouched and finished() becomes true: finished() turns
  // true in the call that delivers nothing, never together with a frame. A frame lost on
  // the way (a gap in the device's frame counter or timestamps) is counted in
  // dropped_frames(), not reported as an error. Not thread-safe: one reader.
  virtual Status Next(Frame* frame) = 0;
  // True once a Next() call found no more frames (see Next); then every further Next()
  // returns Ok without a frame.
  virtual bool finished() const = 0;
  // Why the source finished, for messages ("end of the sequence", "the device stopped
  // sending frames: unplugged, or the end of a fakenect recording"); empty before.
  virtual std::string end_reason() const { return finished() ? "finished" : ""; }
  // Frames the device produced that never reached Next() (gaps in its counter).
  virtual int dropped_frames() const { return 0; }

  // Stops the device / closes files; Next() then finishes. Idempotent; the destructor
  // calls it.
  virtual void Close() {}
};

// A sequence folder (docs/sequences.md): frames 0..frame_count-1 in order, time_s = i / fps.
Status OpenSequenceSource(const std::string& folder, const FrameSourceOptions& options,
                          std::unique_ptr<FrameSource>* source);

// Opens a source by name, as `gausshand live --source` takes it:
//   a folder holding sequence.json    the sequence
//   "kinect1" or "kinect1:N"          Kinect v1 number N through libfreenect
//   "openni2" or "openni2:FILE.oni"   the first OpenNI2 device, or a recording
//   "pngdir:FOLDER"                   16-bit depth PNGs another program writes into FOLDER
// Backends not compiled in (AvailableFrameSources()) give an error saying so; a name that
// is none of these is taken as a sequence folder.
Status OpenFrameSource(const std::string& name, const FrameSourceOptions& options,
                       std::unique_ptr<FrameSource>* source);

// The backends this build has: always "sequence" and "pngdir"; "kinect1" and "openni2"
// when libfreenect and OpenNI2 were found at build time (GAUSSHAND_WITH_FREENECT,
// GAUSSHAND_WITH_OPENNI2).
std::vector<std::string> AvailableFrameSources();

}  // namespace gausshand

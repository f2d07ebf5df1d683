// Test support: writes a fakenect recording (the playback format of libfreenect's fakenect
// library, libfreenect's fakenect/record.c) from a sequence folder, so that the kinect1
// frame source and `gausshand live` run on a known scene without a Kinect.
//
// The recording is what a Kinect v1 at the sequence camera's position would have recorded:
// for each 640x480 Kinect pixel, the sequence frame's depth along the same ray (the Kinect's
// default intrinsics, kinect_depth.h), stored as the raw 11-bit value of that depth, the
// only depth mode Debian's fakenect (libfreenect 0.5) replays. Frames are 30 Hz apart on
// the 60 MHz device clock whatever the sequence's fps, as a Kinect records them. Layout:
//   OUT/INDEX.txt               one file name per line, in playback order
//   OUT/d-<time>-<ticks>.pgm    "P5 640 480 65535\n" then 640x480 uint16 raw values in
//                               the machine's byte order (record.c writes the buffer as is)
// Play it back with FAKENECT_PATH=OUT and fakenect's libfreenect.so first in the library
// path (tests/sources/CMakeLists.txt).
#pragma once

#include <string>

#include "gausshand/core/status.h"
#include "gausshand/image/image.h"

namespace gausshand {

// Writes the first min(max_frames, frame_count) frames of `sequence_folder` (all when
// max_frames < 0) to `out_dir` (created; an earlier INDEX.txt is replaced). INDEX.txt is
// written last. Errors name the file.
Status WriteFakenectRecording(const std::string& sequence_folder, const std::string& out_dir,
                              int max_frames);

// The depth in metres that the recording's Kinect sees at its pixel (u, v): the depth of
// `frame` (in frame.depth_camera) at the pixel nearest to the same ray, 0 outside it.
double DepthAlongKinectRay(const Frame& frame, int u, int v);

// The file name of depth frame i of a recording (INDEX.txt line i + 1 when no lines were
// removed).
std::string FakenectDepthFileName(int i);

}  // namespace gausshand

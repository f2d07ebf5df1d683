#include "sources/fakenect_recording.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "gausshand/core/file_util.h"
#include "gausshand/io/sequence.h"
#include "sources/kinect_depth.h"

namespace gausshand {

double DepthAlongKinectRay(const Frame& frame, int u, int v) {
  const double f = kinect::FocalLengthPx(kinect::kDefaultReferenceDistanceMm,
                                         kinect::kDefaultReferencePixelSizeMm);
  const Camera& camera = frame.depth_camera;
  const long us = std::lround((u - kinect::kCx) / f * camera.fx + camera.cx);
  const long vs = std::lround((v - kinect::kCy) / f * camera.fy + camera.cy);
  if (us < 0 || vs < 0 || us >= frame.depth.width || vs >= frame.depth.height) return 0.0;
  return frame.depth.at(static_cast<int>(us), static_cast<int>(vs));
}

std::string FakenectDepthFileName(int i) {
  // record.c's "%c-%f-%u.%s": wall time of the recording (here 1 s + i / 30 Hz) and the
  // device timestamp (60 MHz ticks, 30 Hz apart).
  const double time_s = 1.0 + i / kinect::kFramesPerSecond;
  const auto ticks = static_cast<uint32_t>(
      1000 + std::llround(i * kinect::kTicksPerSecond / kinect::kFramesPerSecond));
  char name[64];
  std::snprintf(name, sizeof(name), "d-%f-%u.pgm", time_s, static_cast<unsigned>(ticks));
  return name;
}

Status WriteFakenectRecording(const std::string& sequence_folder, const std::string& out_dir,
                              int max_frames) {
  SequenceReader reader;
  GH_RETURN_IF_ERROR(reader.Open(sequence_folder));
  GH_RETURN_IF_ERROR(CreateDirectories(out_dir));
  const int frames =
      max_frames < 0 ? reader.frame_count() : std::min(max_frames, reader.frame_count());
  std::string index;
  std::vector<uint16_t> raw(static_cast<size_t>(kinect::kWidth) * kinect::kHeight);
  for (int i = 0; i < frames; ++i) {
    Frame frame;
    GH_RETURN_IF_ERROR(reader.ReadFrame(i, &frame));
    for (int v = 0; v < kinect::kHeight; ++v)
      for (int u = 0; u < kinect::kWidth; ++u)
        raw[static_cast<size_t>(v) * kinect::kWidth + u] =
            static_cast<uint16_t>(kinect::MetresToRaw(DepthAlongKinectRay(frame, u, v)));
    std::string pgm = "P5 640 480 65535\n";
    const size_t header = pgm.size();
    pgm.resize(header + raw.size() * sizeof(uint16_t));
    std::memcpy(&pgm[header], raw.data(), raw.size() * sizeof(uint16_t));
    const std::string name = FakenectDepthFileName(i);
    GH_RETURN_IF_ERROR(WriteFileAtomically((std::filesystem::path(out_dir) / name).string(), pgm,
                                           Durability::kNoFsync));
    index += name + "\n";
  }
  return WriteFileAtomically((std::filesystem::path(out_dir) / "INDEX.txt").string(), index,
                             Durability::kNoFsync);
}

}  // namespace gausshand

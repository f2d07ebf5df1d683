// The kinect1 FrameSource without a Kinect: libfreenect's playback library (fakenect,
// swapped in for libfreenect.so by LD_LIBRARY_PATH, tests/sources/CMakeLists.txt) replays a
// recording that the test writes from a synthetic sequence (fakenect_recording.h). Checks
// the depth (within the 11-bit format's quantization), the count, the device timestamps,
// dropped frames from gaps in them, a recording that ends early (a camera unplugged), a
// corrupt recording and Close(). ctest runs each test in a process of its own, as fakenect
// keeps one recording per process.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "gausshand/io/sequence.h"
#include "gausshand/sources/frame_source.h"
#include "sources/fakenect_recording.h"
#include "sources/kinect_depth.h"
#include "support/test_folder.h"

namespace gausshand {
namespace {

constexpr int kSequenceFrames = 6;

// A tilted plane 0.6..1.3 m away that moves 2 cm per frame, with a hole of no data.
std::string WriteScene(const std::string& root) {
  const std::string folder = root + "/seq";
  SequenceInfo info;
  info.fps = 20.0;  // the recording is at the Kinect's 30 Hz whatever this says
  SequenceWriter writer;
  EXPECT_TRUE(writer.Create(folder, info).ok());
  const Camera& camera = info.depth_camera();
  for (int i = 0; i < kSequenceFrames; ++i) {
    DepthImage depth(camera.width, camera.height, 0.0f);
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const bool hole = std::abs(x - 100) < 12 && std::abs(y - 80) < 9;
        depth.at(x, y) = hole ? 0.0f : 0.6f + 0.0015f * x + 0.001f * y + 0.02f * i;
      }
    EXPECT_TRUE(writer.WriteFrame(i, depth, nullptr, {}).ok());
  }
  EXPECT_TRUE(writer.Finish({}).ok());
  return folder;
}

// Half the step between neighbouring raw values at depth z (the quantization), plus what
// the sequence's own 1 mm PNG steps and float rounding add.
double Tolerance(double z) {
  const double step =
      kinect::RawToMetres(kinect::MetresToRaw(z) + 1) - kinect::RawToMetres(kinect::MetresToRaw(z));
  return 0.5 * std::abs(step) + 1e-5;
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void WriteLines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path, std::ios::trunc);
  for (const std::string& line : lines) out << line << "\n";
}

FrameSourceOptions Patient() {
  FrameSourceOptions options;
  options.timeout_s = 20.0;  // fakenect replays at 30 Hz; never this slow, even under ASan
  return options;
}

class KinectPlayback : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing_support::FreshTestFolder("sources_kinect1");
    sequence_ = WriteScene(root_);
    recording_ = root_ + "/fakenect";
  }
  void UseRecording(const std::string& folder) {
    ASSERT_EQ(setenv("FAKENECT_PATH", folder.c_str(), 1), 0);
  }
  std::string root_, sequence_, recording_;
};

TEST(KinectDepth, RawConversionRoundTripsWithinItsQuantization) {
  for (double z = 0.45; z < 4.0; z += 0.01) {
    const int raw = kinect::MetresToRaw(z);
    ASSERT_LT(raw, kinect::kRawNoData);
    EXPECT_NEAR(kinect::RawToMetres(raw), z, Tolerance(z)) << z;
  }
  EXPECT_EQ(kinect::MetresToRaw(0.0), kinect::kRawNoData);
  EXPECT_EQ(kinect::RawToMetres(kinect::kRawNoData), 0.0);
  EXPECT_EQ(kinect::RawToMetres(1500), 0.0);  // past the fit's pole: no data, not negative
  EXPECT_NEAR(kinect::FocalLengthPx(120.0, 0.1042), 575.8, 0.1);
}

TEST_F(KinectPlayback, RecordingThatEndsEarlyGivesItsFramesThenFinishes) {
  // 4 of the sequence's 6 frames: the playback ends as if the camera were unplugged.
  ASSERT_TRUE(WriteFakenectRecording(sequence_, recording_, 4).ok());
  UseRecording(recording_);
  std::unique_ptr<FrameSource> source;
  const Status opened = OpenFrameSource("kinect1", Patient(), &source);
  ASSERT_TRUE(opened.ok()) << opened.message();
  EXPECT_NE(source->description().find("raw 11-bit depth, default intrinsics"), std::string::npos)
      << source->description();
  const Camera& camera = source->depth_camera();
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.height, 480);
  EXPECT_NEAR(camera.fx, 575.8, 0.1);
  EXPECT_DOUBLE_EQ(camera.cx, 320.0);

  SequenceReader reader;
  ASSERT_TRUE(reader.Open(sequence_).ok());
  Frame frame;
  Status s;
  int delivered = 0;
  while ((s = source->Next(&frame)).ok() && !source->finished()) {
    ASSERT_LT(delivered, 4);
    EXPECT_EQ(frame.index, delivered);
    EXPECT_NEAR(frame.time_s, delivered / 30.0, 1e-9);
    ASSERT_EQ(frame.depth.width, 640);
    ASSERT_EQ(frame.depth.height, 480);
    EXPECT_NEAR(frame.depth_camera.fx, camera.fx, 1e-12);
    Frame truth;
    ASSERT_TRUE(reader.ReadFrame(delivered, &truth).ok());
    int checked = 0, holes = 0;
    for (int v = 0; v < 480; v += 3)
      for (int u = 0; u < 640; u += 3) {
        const double expected = DepthAlongKinectRay(truth, u, v);
        const double got = frame.depth.at(u, v);
        if (expected == 0.0) {
          ASSERT_EQ(got, 0.0) << u << "," << v;
          ++holes;
        } else {
          ASSERT_NEAR(got, expected, Tolerance(expected))
              << u << "," << v << " frame " << delivered;
        }
        ++checked;
      }
    EXPECT_GT(holes, 0);
    EXPECT_GT(checked - holes, 30000);
    ++delivered;
  }
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(delivered, 4);
  EXPECT_TRUE(source->finished());
  EXPECT_NE(source->end_reason().find("unplugged"), std::string::npos) << source->end_reason();
  EXPECT_EQ(source->dropped_frames(), 0);
  Frame untouched;
  untouched.index = 5;
  ASSERT_TRUE(source->Next(&untouched).ok());
  EXPECT_EQ(untouched.index, 5);
  source->Close();
  source->Close();
}

TEST_F(KinectPlayback, GapsInTheDeviceTimestampsAreDroppedFrames) {
  ASSERT_TRUE(WriteFakenectRecording(sequence_, recording_, -1).ok());
  std::vector<std::string> lines = ReadLines(recording_ + "/INDEX.txt");
  ASSERT_EQ(lines.size(), static_cast<size_t>(kSequenceFrames));
  EXPECT_EQ(lines[2], FakenectDepthFileName(2));
  lines.erase(lines.begin() + 1, lines.begin() + 3);  // frames 1 and 2 never arrive
  WriteLines(recording_ + "/INDEX.txt", lines);
  UseRecording(recording_);
  std::unique_ptr<FrameSource> source;
  ASSERT_TRUE(OpenFrameSource("kinect1:0", Patient(), &source).ok());
  Frame frame;
  std::vector<double> times;
  Status s;
  while ((s = source->Next(&frame)).ok() && !source->finished()) times.push_back(frame.time_s);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(times.size(), 4u);
  EXPECT_NEAR(times[1], 3 / 30.0, 1e-9);  // the device's clock, not the arrival
  EXPECT_EQ(source->dropped_frames(), 2);
}

TEST_F(KinectPlayback, CloseStopsThePlaybackAndIsIdempotent) {
  ASSERT_TRUE(WriteFakenectRecording(sequence_, recording_, -1).ok());
  UseRecording(recording_);
  std::unique_ptr<FrameSource> source;
  ASSERT_TRUE(OpenFrameSource("kinect1", Patient(), &source).ok());
  Frame frame;
  ASSERT_TRUE(source->Next(&frame).ok());
  ASSERT_FALSE(source->finished());
  source->Close();
  source->Close();
  frame.index = 33;
  ASSERT_TRUE(source->Next(&frame).ok());
  EXPECT_TRUE(source->finished());
  EXPECT_EQ(frame.index, 33);
  EXPECT_EQ(source->end_reason(), "closed");
}

TEST_F(KinectPlayback, AMissingDeviceIsAClearError) {
  ASSERT_TRUE(WriteFakenectRecording(sequence_, recording_, 2).ok());
  UseRecording(recording_);
  std::unique_ptr<FrameSource> source;
  const Status s = OpenFrameSource("kinect1:1", Patient(), &source);  // fakenect has one
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("kinect1 #1: no such Kinect v1 (1 connected)"), std::string::npos)
      << s.message();
}

TEST_F(KinectPlayback, CorruptRecordingsAreClearErrorsNotAnExit) {
  ASSERT_TRUE(WriteFakenectRecording(sequence_, recording_, 3).ok());
  const std::string index = recording_ + "/INDEX.txt";
  const std::vector<std::string> good = ReadLines(index);
  UseRecording(recording_);
  std::unique_ptr<FrameSource> source;
  auto expect_error = [&](const std::string& part) {
    const Status s = OpenFrameSource("kinect1", Patient(), &source);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find(part), std::string::npos) << s.message();
  };

  WriteLines(index, {good[0], "this is not a frame", good[2]});
  expect_error(index + ":2: not a fakenect index line");
  WriteLines(index, {good[0], "d-1.5-3000-missing.pgm"});
  expect_error(index + ":2: " + recording_ + "/d-1.5-3000-missing.pgm: missing");
  WriteLines(index, {});
  expect_error("no depth frames");

  WriteLines(index, good);
  const std::string second = recording_ + "/" + good[1];
  std::filesystem::resize_file(second, std::filesystem::file_size(second) - 1000);
  expect_error(second + ": truncated: 613400 bytes of depth data, expected 614400");
  std::ofstream(second, std::ios::trunc) << "P5 640 480 65535";  // no newline after the header
  expect_error(second + ": no PGM/PPM header line");

  std::filesystem::remove(index);
  expect_error(index + ": cannot open");
}

}  // namespace
}  // namespace gausshand

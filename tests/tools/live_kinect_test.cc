// `gausshand live --source kinect1` without a Kinect: a fakenect recording written from a
// short synthetic sequence (tests/sources/fakenect_recording.h) is played back by
// libfreenect's fakenect library (first in the library path, set by ctest) and tracked
// headless and in the window under Xvfb. Every recorded frame is read and tracked or
// dropped (a camera source is not lossless), the hand is found, the end of the recording (the camera "unplugged") ends the run cleanly, and the
// window's picture shows the model over the Kinect's depth.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "sources/fakenect_recording.h"
#include "tools/live_test_util.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

// What `live` printed at the end: "R frames read, T tracked (...), D dropped by the
// tracker". A camera source (fakenect plays at the recording's 30 Hz) is not lossless: a
// tracker slowed by a loaded machine drops frames, so the tests check that every frame was
// read and that the tracked and dropped ones add up, not that none was dropped.
struct LiveCounts {
  int read = -1, tracked = -1, dropped = -1;
};
LiveCounts ParseLiveCounts(const std::string& printed) {
  LiveCounts c;
  // The summary line starts after "<source>: " and names the counts in this order.
  const size_t read_at = printed.find(" frames read, ");
  const size_t start = printed.rfind(' ', read_at == std::string::npos ? 0 : read_at - 1);
  if (read_at != std::string::npos && start != std::string::npos) {
    const std::string line = printed.substr(start + 1);
    int with_hand = 0;
    if (std::sscanf(line.c_str(), "%d frames read, %d tracked (%d with the hand), %d dropped by the tracker", &c.read,
                    &c.tracked, &with_hand, &c.dropped) != 4)
      c = LiveCounts();
  }
  EXPECT_EQ(c.tracked + c.dropped, c.read) << printed;
  EXPECT_GE(c.tracked, 1) << printed;
  return c;
}

// Under tools/test.sh --sanitize: fakenect finds the end of a PGM header with strchr on a
// buffer that is not NUL-terminated; without a 0 byte in the depth values ASan's
// strict_string_checks reports the read past it (inside libfreenect's fakenect, not ours).
// The `live` processes these tests start run with that one check off.
std::string FakenectAsanOptions() {
  const char* current = std::getenv("ASAN_OPTIONS");
  return std::string(current ? current : "") + ":strict_string_checks=0";
}

TEST(LiveKinect, TracksAFakenectRecordingToItsEnd) {
  const fs::path dir = EmptyTempFolder("gausshand_live_kinect");
  const std::string seq = WriteLiveSequence(dir, 10);
  ASSERT_FALSE(seq.empty());
  const std::string recording = (dir / "fakenect").string();
  const int frames = 8;
  const Status written = WriteFakenectRecording(seq, recording, frames);
  ASSERT_TRUE(written.ok()) << written.message();
  // The live process gets FAKENECT_PATH: fakenect plays this recording.
  const std::string out = (dir / "out").string();
  std::string printed;
  const std::string command = "FAKENECT_PATH=" + recording + " ASAN_OPTIONS=\"" + FakenectAsanOptions() + "\" " +
                              testing_support::CliPath() + " live --source kinect1 --headless --out " + out;
  const int code = testing_support::RunCommand(command, &printed);
  ASSERT_EQ(code, 0) << printed;
  const LiveCounts counts = ParseLiveCounts(printed);
  EXPECT_EQ(counts.read, frames) << printed;
  std::vector<PoseRecord> records;
  const Status read = ReadPosesJsonl(out + "/poses.jsonl", &records);
  ASSERT_TRUE(read.ok()) << read.message();
  ASSERT_EQ(static_cast<int>(records.size()), counts.tracked) << printed;
  int with_hand = 0;
  for (const PoseRecord& r : records) with_hand += !r.hands.empty();
  EXPECT_GE(with_hand, counts.tracked - 1) << printed;
  fs::remove_all(dir);
}

// The window under a virtual X server on the same kind of recording: the picture of frame 4
// has the depth with the model and skeleton over it.
TEST(LiveKinect, WindowShowsTheModelOverTheKinectDepthUnderXvfb) {
  if (!XvfbAvailable()) GTEST_SKIP() << "Xvfb is not installed (tools/setup.sh installs xvfb): the window is not tested";
  const fs::path dir = EmptyTempFolder("gausshand_live_kinect_window");
  const std::string seq = WriteLiveSequence(dir, 8);
  ASSERT_FALSE(seq.empty());
  const std::string recording = (dir / "fakenect").string();
  const Status written = WriteFakenectRecording(seq, recording, 6);
  ASSERT_TRUE(written.ok()) << written.message();
  const std::string shot = (dir / "window.png").string();
  // LiveWindowCommand sets ASAN_OPTIONS for the window; fakenect needs the same check off.
  const std::string command = "FAKENECT_PATH=" + recording + " " + LiveWindowCommand("kinect1", shot, 4);
  std::string printed;
  ASSERT_EQ(testing_support::RunCommand(command, &printed), 0) << command << "\n" << printed;
  EXPECT_EQ(ParseLiveCounts(printed).read, 6) << printed;
  ExpectModelOverDepth(shot);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

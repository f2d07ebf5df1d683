// `gausshand live --source kinect1` without a Kinect: a fakenect recording written from a
// short synthetic sequence (tests/sources/fakenect_recording.h) is played back by
// libfreenect's fakenect library (first in the library path, set by ctest) and tracked
// headless and in the window under Xvfb. Every recorded frame is read and tracked or
// dropped (a camera source is not lossless), the hand is found, the end of the recording (the camera "unplugged") ends the run cleanly, and the
// window's picture shows the model over the Kinect's depth.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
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
  const std::regex pattern(R"((\d+) frames read, (\d+) tracked .*?, (\d+) dropped by the tracker)");
  std::smatch m;
  if (std::regex_search(printed, m, pattern)) {
    c.read = std::stoi(m[1]);
    c.tracked = std::stoi(m[2]);
    c.dropped = std::stoi(m[3]);
  }
  EXPECT_EQ(c.tracked + c.dropped, c.read) << printed;
  EXPECT_GE(c.tracked, 1) << printed;
  return c;
}

TEST(LiveKinect, TracksAFakenectRecordingToItsEnd) {
  const fs::path dir = EmptyTempFolder("gausshand_live_kinect");
  const std::string seq = WriteLiveSequence(dir, 10);
  ASSERT_FALSE(seq.empty());
  const std::string recording = (dir / "fakenect").string();
  const int frames = 8;
  const Status written = WriteFakenectRecording(seq, recording, frames);
  ASSERT_TRUE(written.ok()) << written.message();
  // The live process inherits FAKENECT_PATH: fakenect plays this recording.
  ASSERT_EQ(setenv("FAKENECT_PATH", recording.c_str(), 1), 0);
  const std::string out = (dir / "out").string();
  std::string printed;
  const int code = RunLive("kinect1", "--headless --out " + out, &printed);
  unsetenv("FAKENECT_PATH");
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
  const std::string command = "FAKENECT_PATH=" + recording + " " + LiveWindowCommand("kinect1", shot, 4);
  std::string printed;
  ASSERT_EQ(testing_support::RunCommand(command, &printed), 0) << command << "\n" << printed;
  EXPECT_EQ(ParseLiveCounts(printed).read, 6) << printed;
  ExpectModelOverDepth(shot);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

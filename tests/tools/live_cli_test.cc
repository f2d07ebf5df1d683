// `gausshand live` end to end on a short synthetic sequence: --headless tracks every frame
// of a recording (the poses equal `track`'s), --record writes the frames back exactly, the
// bridge sends the mapped gesture events to a slow mock robot without holding the tracker,
// bad sources, folders and mapping files fail with one line and exit code 1, and the window
// under Xvfb draws the depth with the model over it (docs/live.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bridge/mock_robot.h"
#include "gausshand/bridge/mapping.h"
#include "gausshand/io/png.h"
#include "tools/live_test_util.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 12;

TEST(LiveCli, HeadlessTracksEveryFrameAndRecordsThem) {
  const fs::path dir = EmptyTempFolder("gausshand_live_cli");
  const std::string seq = WriteLiveSequence(dir, kFrames);
  ASSERT_FALSE(seq.empty());
  const std::string out = (dir / "out").string(), rec = (dir / "rec").string();
  std::string printed;
  ASSERT_EQ(RunLive(seq, "--headless --out " + out + " --record " + rec, &printed), 0) << printed;
  EXPECT_NE(printed.find("12 frames read, 12 tracked"), std::string::npos) << printed;
  EXPECT_NE(printed.find("0 dropped by the tracker"), std::string::npos) << printed;
  ExpectPosesForEveryFrame(seq, out);
  ExpectRecordingEquals(seq, rec);
  EXPECT_TRUE(fs::exists(fs::path(out) / "summary.json"));

  // The same tracker on the same frames in the same order: the poses of `track`.
  ASSERT_TRUE(CliSucceeds("track " + seq + " --out " + (dir / "track").string() + " --quiet", &printed));
  std::vector<PoseRecord> live, track;
  ASSERT_TRUE(ReadPosesJsonl(out + "/poses.jsonl", &live).ok());
  ASSERT_TRUE(ReadPosesJsonl((dir / "track" / "poses.jsonl").string(), &track).ok());
  ASSERT_EQ(live.size(), track.size());
  int hands = 0;
  for (size_t i = 0; i < live.size(); ++i) {
    ASSERT_EQ(live[i].hands.size(), track[i].hands.size()) << "frame " << i;
    for (size_t h = 0; h < live[i].hands.size(); ++h, ++hands)
      EXPECT_EQ(live[i].hands[h].dofs, track[i].hands[h].dofs) << "frame " << i;
    EXPECT_EQ(live[i].events.size(), track[i].events.size()) << "frame " << i;
  }
  EXPECT_GT(hands, kFrames / 2);
  fs::remove_all(dir);
}

TEST(LiveCli, BadSourcesAndFilesFailWithOneLine) {
  const fs::path dir = EmptyTempFolder("gausshand_live_cli_bad");
  const std::string seq = WriteLiveSequence(dir, 2);
  ASSERT_FALSE(seq.empty());
  fs::create_directories(dir);
  const std::string bad_mapping = (dir / "bad_mapping.json").string();
  std::ofstream(bad_mapping) << R"({"format": "gausshand.bridge_mapping", "version": 1, "target": {"protocol": "carrier-pigeon"}})";
  const std::string out = (dir / "out").string();
  struct Case {
    std::string source, args, expected;
  };
  const std::vector<Case> cases = {
      {(dir / "missing").string(), "--headless", (dir / "missing").string()},
      {"kinect9", "--headless", "kinect9"},
      {seq, "--headless --bridge " + bad_mapping, bad_mapping + ": target.protocol"},
      {seq, "--headless --bridge " + (dir / "none.json").string(), (dir / "none.json").string()},
      {seq, "--headless --hand both", "--hand"},
      {seq, "--headless --window-scale 0", "--window-scale"},
      {seq, "--headless --gestures off --bridge " + bad_mapping, "--bridge"},
  };
  for (const Case& c : cases) {
    std::string printed;
    EXPECT_EQ(RunLive(c.source, c.args + " --out " + out, &printed), 1) << c.args << ": " << printed;
    EXPECT_EQ(printed.rfind("gausshand live: ", 0), 0u) << printed;
    EXPECT_NE(printed.find(c.expected), std::string::npos) << c.args << ": " << printed;
    EXPECT_EQ(std::count(printed.begin(), printed.end(), '\n'), 1) << printed;
    EXPECT_FALSE(fs::exists(fs::path(out) / "poses.jsonl")) << c.args;
  }
  // A window without a display is an error, not an abort of the GUI toolkit.
  std::string printed;
  EXPECT_EQ(testing_support::RunCommand("env -u DISPLAY -u WAYLAND_DISPLAY " + testing_support::CliPath() +
                                            " live --source " + seq + " --out " + out,
                                        &printed),
            1)
      << printed;
  EXPECT_NE(printed.find("no display"), std::string::npos) << printed;
  fs::remove_all(dir);
}

// The bridge on the tracker's gesture events: every static gesture start becomes a command
// for a robot that takes 200 ms to ack each one. The run tracks every frame anyway, the robot
// gets commands in increasing order and the newest one last (the queue drains at the end).
TEST(LiveCli, BridgeSendsGestureCommandsToASlowRobot) {
  const fs::path dir = EmptyTempFolder("gausshand_live_cli_bridge");
  const std::string seq = WriteLiveSequence(dir, 40);
  ASSERT_FALSE(seq.empty());
  testing_support::MockRobot::Options slow;
  slow.ack_delay = std::chrono::milliseconds(200);
  testing_support::MockRobot robot(slow);
  ASSERT_TRUE(robot.Start());
  BridgeMapping mapping;
  mapping.target.host = "127.0.0.1";
  mapping.target.port = robot.port();
  BridgeRule rule;
  rule.event = GestureEventType::kStart;
  rule.gesture = "*";
  rule.command = "show";
  rule.arguments_json = R"({"what":"gesture"})";
  mapping.rules.push_back(rule);
  const std::string mapping_path = (dir / "robot.json").string();
  std::ofstream(mapping_path) << SerializeBridgeMapping(mapping);
  const std::string out = (dir / "out").string();
  std::string printed;
  ASSERT_EQ(RunLive(seq, "--headless --out " + out + " --bridge " + mapping_path, &printed), 0) << printed;
  ExpectPosesForEveryFrame(seq, out);
  std::vector<PoseRecord> records;
  ASSERT_TRUE(ReadPosesJsonl(out + "/poses.jsonl", &records).ok());
  std::vector<std::string> starts;  // the gesture of every start event, in order
  for (const PoseRecord& r : records)
    for (const GestureEvent& e : r.events)
      if (e.type == "gesture_start") starts.push_back(e.name);
  ASSERT_FALSE(starts.empty()) << "the synthetic gestures motion gave no gesture_start event";
  EXPECT_NE(printed.find("bridge tcp 127.0.0.1:" + std::to_string(robot.port()) + ": " +
                         std::to_string(starts.size()) + " commands"),
            std::string::npos)
      << printed;
  ASSERT_TRUE(robot.WaitForCommands(1));
  const std::vector<BridgeCommand> received = robot.received();
  for (size_t i = 1; i < received.size(); ++i) EXPECT_GT(received[i].sequence, received[i - 1].sequence);
  EXPECT_EQ(received.back().sequence, starts.size());
  EXPECT_EQ(received.back().event.name, starts.back());
  EXPECT_EQ(received.back().name, "show");
  EXPECT_EQ(received.back().arguments_json, R"({"what":"gesture"})");
  EXPECT_TRUE(robot.bad_lines().empty());
  fs::remove_all(dir);
}

// The window under a virtual X server: `live` (no --headless) draws frame 5 and writes it
// with --screenshot; the picture has the depth (grey), the model Gaussians (red) and the
// skeleton (yellow) over it.
TEST(LiveWindow, ShowsTheModelOverTheDepthUnderXvfb) {
  if (!XvfbAvailable()) GTEST_SKIP() << "Xvfb is not installed (tools/setup.sh installs xvfb): the window is not tested";
  const fs::path dir = EmptyTempFolder("gausshand_live_window");
  const std::string seq = WriteLiveSequence(dir, 8);
  ASSERT_FALSE(seq.empty());
  const std::string shot = (dir / "window.png").string();
  const std::string command = LiveWindowCommand(seq, shot, 5);
  std::string printed;
  ASSERT_EQ(testing_support::RunCommand(command, &printed), 0) << command << "\n" << printed;
  EXPECT_NE(printed.find("8 frames read, 8 tracked"), std::string::npos) << printed;
  ExpectModelOverDepth(shot);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

// `gausshand track` end to end on a short synthetic sequence: poses.jsonl carries, per hand,
// the state of every shipped static gesture (FORMATS.md "gestures") unless --gestures off,
// summary.json is written, and a bad --gestures value fails with a message.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "gausshand/io/poses.h"
#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

using testing_support::RunCommand;

TEST(TrackCli, WritesGesturesUnlessOff) {
  const fs::path dir = fs::path(::testing::TempDir()) / "gausshand_track_cli";
  fs::remove_all(dir);
  const std::string cli = testing_support::CliPath();
  const std::string seq = (dir / "seq").string();
  std::string out;
  ASSERT_EQ(RunCommand(cli + " synth --out " + seq + " --motion gestures --frames 12 --seed 3 --quiet", &out), 0)
      << out;
  ASSERT_EQ(RunCommand(cli + " track " + seq + " --out " + (dir / "on").string() + " --quiet", &out), 0) << out;
  ASSERT_EQ(RunCommand(cli + " track " + seq + " --out " + (dir / "off").string() + " --quiet --gestures off", &out),
            0)
      << out;
  std::vector<PoseRecord> on, off;
  ASSERT_TRUE(ReadPosesJsonl((dir / "on" / "poses.jsonl").string(), &on).ok());
  ASSERT_TRUE(ReadPosesJsonl((dir / "off" / "poses.jsonl").string(), &off).ok());
  ASSERT_EQ(on.size(), 12u);
  ASSERT_EQ(off.size(), 12u);
  EXPECT_TRUE(fs::exists(dir / "on" / "summary.json"));
  int hands = 0;
  for (size_t i = 0; i < on.size(); ++i) {
    ASSERT_EQ(on[i].hands.size(), off[i].hands.size());
    for (size_t h = 0; h < on[i].hands.size(); ++h) {
      ++hands;
      EXPECT_GE(on[i].hands[h].gestures.size(), 13u) << "frame " << i;  // the shipped rules
      for (const GestureScore& g : on[i].hands[h].gestures) {
        EXPECT_FALSE(g.name.empty());
        EXPECT_GE(g.score, 0.0);
        EXPECT_LE(g.score, 1.0);
      }
      EXPECT_TRUE(off[i].hands[h].gestures.empty());
      // Same poses either way.
      EXPECT_EQ(on[i].hands[h].dofs, off[i].hands[h].dofs);
    }
    EXPECT_TRUE(off[i].events.empty());
  }
  EXPECT_GT(hands, 0);
  EXPECT_NE(RunCommand(cli + " track " + seq + " --out " + (dir / "bad").string() + " --gestures maybe", &out), 0);
  EXPECT_NE(out.find("--gestures"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

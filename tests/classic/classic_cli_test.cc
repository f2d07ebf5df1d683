// `gausshand track --method classic` and `gausshand eval` on its output, end to end on a
// short synthetic `gestures` sequence: poses.jsonl carries "skeleton": false hands with a
// palm, fingertips and the classical gestures, summary.json is written, --overlay draws
// pictures, eval prints the fingertip detection; bad --method values and flags of the
// model method fail with a one-line message.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gausshand/classic/classic_tracker.h"
#include "gausshand/core/file_util.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"
#include "support/test_paths.h"
#include "tools/cli_test_util.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

TEST(ClassicCli, TrackAndEval) {
  if (testing_support::CliPath().empty()) GTEST_SKIP() << "the gausshand program is not built";
  const fs::path dir = EmptyTempFolder("gausshand_classic_cli");
  const std::string seq = (dir / "seq").string(), out_dir = (dir / "classic").string();
  std::string out;
  ASSERT_TRUE(
      CliSucceeds("synth --out " + seq + " --motion gestures --frames 20 --seed 3 --quiet", &out));
  ASSERT_TRUE(
      CliSucceeds("track " + seq + " --out " + out_dir + " --method classic --overlay", &out));
  EXPECT_NE(out.find("classic: hand found in 20/20 frames"), std::string::npos) << out;
  std::vector<PoseRecord> poses;
  ASSERT_TRUE(ReadPosesJsonl(out_dir + "/poses.jsonl", &poses).ok());
  ASSERT_EQ(poses.size(), 20u);
  for (const PoseRecord& r : poses) {
    ASSERT_EQ(r.hands.size(), 1u) << "frame " << r.frame;
    const TrackedHand& h = r.hands[0];
    EXPECT_FALSE(h.skeleton);
    ASSERT_TRUE(h.palm.has_value());
    EXPECT_GT(h.palm->z(), 0.3);
    EXPECT_LE(h.fingertips.size(), 5u);
    ASSERT_EQ(h.gestures.size(), ClassicGestureNames().size());
    EXPECT_EQ(h.gestures[0].name, "open");
    EXPECT_EQ(h.handedness, "right");
    EXPECT_EQ(r.timing_ms.count("total"), 1u);
  }
  // The sequence starts open: five fingertips, and "open" spotted after the start latency.
  EXPECT_EQ(poses[15].hands[0].fingertips.size(), 5u);
  EXPECT_TRUE(poses[15].hands[0].gestures[0].active);
  EXPECT_TRUE(fs::exists(dir / "classic" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "classic" / "overlay" / "000019.png"));
  // eval scores the fingertips instead of failing.
  ASSERT_TRUE(CliSucceeds(
      "eval --gt " + seq + " --pred " + out_dir + " --out " + out_dir + "/report.json", &out));
  EXPECT_NE(out.find("fingertip detection at 20 mm: precision"), std::string::npos) << out;
  EXPECT_NE(out.find("n/a (no skeleton"), std::string::npos) << out;
  std::string text;
  ASSERT_TRUE(ReadFile(out_dir + "/report.json", &text).ok());
  const nlohmann::json report = nlohmann::json::parse(text);
  EXPECT_EQ(report["frames_without_skeleton"].get<int>(), 20);
  EXPECT_EQ(report["fingertip_detection"]["ground_truth_tips"].get<int>(), 100);
  EXPECT_GT(report["fingertip_detection"]["recall"].get<double>(), 0.8);
  EXPECT_GT(report["fingertip_detection"]["precision"].get<double>(), 0.9);
  // --gestures off: no gestures or events.
  ASSERT_TRUE(CliSucceeds("track " + seq + " --out " + (dir / "off").string() +
                              " --method classic --quiet --gestures off",
                          &out));
  std::vector<PoseRecord> off;
  ASSERT_TRUE(ReadPosesJsonl((dir / "off" / "poses.jsonl").string(), &off).ok());
  for (const PoseRecord& r : off) {
    EXPECT_TRUE(r.events.empty());
    for (const TrackedHand& h : r.hands) EXPECT_TRUE(h.gestures.empty());
  }
  // Bad values and the model method's flags: one line naming the flag.
  EXPECT_NE(RunCli("track " + seq + " --out " + (dir / "bad").string() + " --method contour", &out),
            0);
  EXPECT_NE(out.find("--method: must be model or classic, not 'contour'"), std::string::npos)
      << out;
  EXPECT_NE(RunCli("track " + seq + " --out " + (dir / "bad").string() +
                       " --method classic --init-pose-from-gt",
                   &out),
            0);
  EXPECT_NE(out.find("--init-pose-from-gt"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "bad" / "poses.jsonl"));
  fs::remove_all(dir);
}

// Two hands: `track --hands 2`, classical and model-based, on a two-hand sequence. Every
// record holds at most two hands with distinct ids; the classical mode labels the hand on
// the image's left right (the camera faces the user) with its palm near the right hand's
// ground truth; and every gesture event names the id of a hand of its record, so that its
// handedness is that hand's "handedness" (the events themselves carry only the id, as
// ../shared/FORMATS.md has them). Both hands have events.
TEST(TwoHandCli, EventsCarryEachHandsId) {
  if (testing_support::CliPath().empty()) GTEST_SKIP() << "the gausshand program is not built";
  const fs::path dir = EmptyTempFolder("gausshand_two_hand_cli");
  const std::string seq = (dir / "seq").string();
  std::string out;
  ASSERT_TRUE(CliSucceeds("synth --out " + seq + " --hands 2 --motion gestures --frames 60 --seed 5 --quiet", &out));
  std::vector<GroundTruthFrame> truth;
  ASSERT_TRUE(ReadGroundTruthJsonl(seq + "/groundtruth.jsonl", &truth).ok());
  for (const std::string& method : {std::string("classic"), std::string("model")}) {
    SCOPED_TRACE(method);
    const std::string run = (dir / method).string();
    ASSERT_TRUE(CliSucceeds("track " + seq + " --out " + run + " --method " + method + " --hands 2 --quiet", &out));
    std::vector<PoseRecord> records;
    ASSERT_TRUE(ReadPosesJsonl(run + "/poses.jsonl", &records).ok());
    ASSERT_EQ(records.size(), 60u);
    std::set<int> ids_with_events;
    int right_near = 0, two_hand_frames = 0;
    for (const PoseRecord& r : records) {
      ASSERT_LE(r.hands.size(), 2u);
      std::map<int, std::string> labels;
      for (const TrackedHand& h : r.hands) labels[h.id] = h.handedness;
      ASSERT_EQ(labels.size(), r.hands.size()) << "frame " << r.frame << ": ids repeat";
      for (const GestureEvent& e : r.events) {
        ASSERT_EQ(labels.count(e.hand), 1u) << "frame " << r.frame << ": event of hand " << e.hand;
        ids_with_events.insert(e.hand);
      }
      if (method != "classic" || r.hands.size() != 2) continue;
      ++two_hand_frames;
      EXPECT_NE(r.hands[0].handedness, r.hands[1].handedness) << "frame " << r.frame;
      for (const TrackedHand& h : r.hands) {
        if (h.handedness != "right") continue;
        for (const GroundTruthHand& g : truth[r.frame].hands)
          if (g.handedness == "right" && h.palm && (g.joints[kPalm] - *h.palm).norm() < 0.04) ++right_near;
      }
    }
    EXPECT_EQ(ids_with_events.size(), 2u);
    if (method == "classic") {
      EXPECT_GE(two_hand_frames, 50);
      EXPECT_GE(right_near, two_hand_frames * 9 / 10);
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand

#include "gausshand/tracker/multi_hand.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "gausshand/io/sequence.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/synth/synthesizer.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

TEST(MultiHandTracker, TracksARightAndALeftHandWithStableIdsAndLabels) {
  SynthOptions o;
  o.out_folder = (std::filesystem::temp_directory_path() / ("gausshand_multi_hand_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(o.out_folder);
  o.mesh_path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
  o.motion = "random";
  o.frames = 14;  // side by side (the choreography's first phase)
  o.seed = 21;
  o.hands = 2;
  o.write_labels = false;
  SynthSummary summary;
  ASSERT_TRUE(SynthesizeSequence(o, nullptr, &summary).ok());
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(o.out_folder).ok());
  std::vector<GroundTruthFrame> gt;
  ASSERT_TRUE(reader.ReadGroundTruth(&gt).ok());

  HandModel model;
  ASSERT_TRUE(LoadHandModel(testing_support::ModelsDir() + "/hand_sog.json", &model).ok());
  std::unique_ptr<MultiHandTracker> tracker;
  ASSERT_TRUE(MultiHandTracker::Create(model, MultiHandOptions(), nullptr, &tracker).ok());
  std::set<int> ids;
  int two_hand_frames = 0;
  double error_sum = 0.0;
  int errors = 0;
  Frame frame;
  for (int i = 0; i < o.frames; ++i) {
    ASSERT_TRUE(reader.ReadFrame(i, &frame).ok());
    const MultiTrackResult r = tracker->track(frame);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_EQ(r.hands_found, 2) << "frame " << i;
    if (i < 2) {
      EXPECT_TRUE(r.hands.empty()) << "not established yet, frame " << i;
      continue;
    }
    ASSERT_EQ(r.hands.size(), 2u) << "frame " << i;
    ++two_hand_frames;
    for (const HandTrackResult& h : r.hands) {
      ids.insert(h.id);
      // The ground-truth hand it is nearest (world = camera frame here).
      const GroundTruthHand& a = gt[i].hands[0];
      const GroundTruthHand& b = gt[i].hands[1];
      const Eigen::Vector3d palm = h.result.joints.positions[kPalm];
      const GroundTruthHand& truth = (palm - a.joints[kPalm]).norm() < (palm - b.joints[kPalm]).norm() ? a : b;
      EXPECT_EQ(HandednessName(h.handedness), truth.handedness) << "frame " << i << " id " << h.id;
      if (!h.result.tracked) continue;
      double e = 0.0;
      for (int j : FingertipJoints()) e += (h.result.joints.positions[j] - truth.joints[j]).norm();
      error_sum += e / kNumFingers, ++errors;
    }
  }
  EXPECT_EQ(ids.size(), 2u);  // two ids over the whole sequence: no new identity
  EXPECT_EQ(two_hand_frames, o.frames - 2);
  ASSERT_GT(errors, 2 * (o.frames - 2) * 3 / 4);
  EXPECT_LT(error_sum / errors, 0.025);  // metres, mean fingertip error
  // Bad input is an error, not a crash.
  Frame bad = frame;
  bad.depth.data[5] = std::nanf("");
  EXPECT_FALSE(tracker->track(bad).status.ok());
  std::filesystem::remove_all(o.out_folder);
}

}  // namespace
}  // namespace gausshand

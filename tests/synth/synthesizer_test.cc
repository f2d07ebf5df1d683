#include "gausshand/synth/synthesizer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "gausshand/core/file_util.h"
#include "gausshand/core/parts.h"
#include "gausshand/io/sequence.h"
#include "gausshand/skeleton/joints.h"
#include "support/test_camera.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

std::string TempFolder(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("gausshand_synth_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  return p.string();
}

SynthOptions SmallOptions(const std::string& out) {
  SynthOptions o;
  o.out_folder = out;
  o.mesh_path = DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight);
  o.motion = "gestures";
  o.frames = 6;
  o.seed = 17;
  o.noise.model = NoiseModel::kKinect1;
  o.color_cameras = 1;
  o.depth_camera = PinholeCamera(160, 120, 112.25, 115.25, 80, 60);
  o.depth_camera.depth_unit_m = 0.0001;
  o.scene.clutter.wall = true;
  return o;
}

TEST(SynthesizerTest, WritesAReadableSequenceDeterministically) {
  const SynthOptions probe = SmallOptions("x");
  if (!std::filesystem::exists(probe.mesh_path)) GTEST_SKIP() << "hand mesh missing: " << probe.mesh_path;
  const std::string a = TempFolder("a"), b = TempFolder("b");
  SynthSummary summary;
  int frames_seen = 0;
  ASSERT_TRUE(SynthesizeSequence(SmallOptions(a), [&](const SynthFrame&) { ++frames_seen; }, &summary).ok());
  EXPECT_EQ(frames_seen, 6);
  ASSERT_TRUE(SynthesizeSequence(SmallOptions(b), nullptr, &summary).ok());
  EXPECT_GT(summary.mean_hand_pixels, 300);

  // Same seed, same bytes, file by file.
  int compared = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(entry.path(), a);
    std::string ca, cb;
    ASSERT_TRUE(ReadFile(entry.path().string(), &ca).ok());
    ASSERT_TRUE(ReadFile((std::filesystem::path(b) / rel).string(), &cb).ok()) << rel;
    EXPECT_EQ(ca, cb) << rel;
    ++compared;
  }
  EXPECT_EQ(compared, 1 + 1 + 6 * 3);  // sequence.json, groundtruth.jsonl, depth+labels+colour

  SequenceReader reader;
  ASSERT_TRUE(reader.Open(a).ok());
  EXPECT_EQ(reader.frame_count(), 6);
  ASSERT_EQ(reader.info().cameras.size(), 2u);
  EXPECT_EQ(reader.info().cameras[1].kind, CameraKind::kColor);
  EXPECT_GT(reader.info().cameras[1].world_from_camera.translation().norm(), 0.1);
  std::vector<GroundTruthFrame> gt;
  ASSERT_TRUE(reader.ReadGroundTruth(&gt).ok());
  ASSERT_EQ(gt.size(), 6u);
  ASSERT_EQ(gt[0].hands.size(), 1u);
  EXPECT_TRUE(gt[0].hands[0].has_dofs);
  ASSERT_TRUE(gt[0].gesture.has_value());
  EXPECT_EQ(*gt[0].gesture, "open");
  LabelImage labels;
  ASSERT_TRUE(reader.ReadLabels(3, &labels).ok());
  DepthImage depth;
  ASSERT_TRUE(reader.ReadDepth(3, &depth).ok());
  for (size_t i = 0; i < labels.data.size(); ++i) {
    EXPECT_LT(labels.data[i], kNumParts);
    if (depth.data[i] == 0) {
      EXPECT_EQ(labels.data[i], 0);
    }
  }
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(SynthesizerTest, NoHandFramesHaveClutterOnlyAndNoHandInTheGroundTruth) {
  SynthOptions o = SmallOptions(TempFolder("nohand"));
  if (!std::filesystem::exists(o.mesh_path)) GTEST_SKIP() << "hand mesh missing: " << o.mesh_path;
  o.frames = 3;
  o.color_cameras = 0;
  o.scene.clutter.head = true;
  o.scene.draw_hand = false;
  o.scene.forearm = false;
  SynthSummary summary;
  int joints_seen = 0;
  ASSERT_TRUE(SynthesizeSequence(o, [&](const SynthFrame& f) { joints_seen += f.joints != nullptr; }, &summary).ok());
  EXPECT_EQ(joints_seen, 0);
  EXPECT_EQ(summary.mean_hand_pixels, 0.0);
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(o.out_folder).ok());
  std::vector<GroundTruthFrame> gt;
  ASSERT_TRUE(reader.ReadGroundTruth(&gt).ok());
  ASSERT_EQ(gt.size(), 3u);
  for (const GroundTruthFrame& g : gt) {
    EXPECT_TRUE(g.hands.empty());
    EXPECT_FALSE(g.gesture.has_value());
  }
  Frame frame;
  ASSERT_TRUE(reader.ReadFrame(0, &frame).ok());
  int valid = 0;
  for (float z : frame.depth.data) valid += z > 0;
  EXPECT_GT(valid, 1000);  // the wall and the head and torso are there
  std::filesystem::remove_all(o.out_folder);
}

TEST(SynthesizerTest, TwoHandsARightAndALeftWithGroundTruthForBoth) {
  SynthOptions o = SmallOptions(TempFolder("two"));
  if (!std::filesystem::exists(o.mesh_path)) GTEST_SKIP() << "hand mesh missing: " << o.mesh_path;
  o.hands = 2;
  o.frames = 4;
  o.scene.clutter.wall = false;
  SynthSummary summary;
  int left_joints_seen = 0;
  ASSERT_TRUE(
      SynthesizeSequence(o, [&](const SynthFrame& f) { left_joints_seen += f.left_joints != nullptr; }, &summary).ok());
  EXPECT_EQ(left_joints_seen, 4);
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(o.out_folder).ok());
  EXPECT_EQ(reader.info().handedness, "unknown");
  std::vector<GroundTruthFrame> gt;
  ASSERT_TRUE(reader.ReadGroundTruth(&gt).ok());
  ASSERT_EQ(gt.size(), 4u);
  Frame frame;
  ASSERT_TRUE(reader.ReadFrame(0, &frame).ok());
  for (const GroundTruthFrame& g : gt) {
    ASSERT_EQ(g.hands.size(), 2u);
    EXPECT_EQ(g.hands[0].handedness, "right");
    EXPECT_EQ(g.hands[1].handedness, "left");
    // Side by side at the start: the user's right hand on the image's left, about 24 cm apart.
    const double dx = g.hands[1].joints[kPalm].x() - g.hands[0].joints[kPalm].x();
    EXPECT_NEAR(dx, 0.24, 0.05) << "frame " << g.frame;
  }
  // Both palms are on hand pixels near their ground-truth depth (the palm joint is inside the hand).
  for (const GroundTruthHand& h : gt[0].hands) {
    const Eigen::Vector3d& palm = h.joints[kPalm];
    const int x = static_cast<int>(std::lround(frame.depth_camera.fx * palm.x() / palm.z() + frame.depth_camera.cx));
    const int y = static_cast<int>(std::lround(frame.depth_camera.fy * palm.y() / palm.z() + frame.depth_camera.cy));
    ASSERT_TRUE(frame.depth.Contains(x, y)) << h.handedness;
    EXPECT_NEAR(frame.depth.at(x, y), palm.z(), 0.05) << h.handedness;
  }
  // One of the pair alone moves as in the pair.
  SynthOptions alone = o;
  alone.out_folder = TempFolder("two_left");
  alone.draw_hands = "left";
  ASSERT_TRUE(SynthesizeSequence(alone, nullptr, &summary).ok());
  SequenceReader alone_reader;
  ASSERT_TRUE(alone_reader.Open(alone.out_folder).ok());
  EXPECT_EQ(alone_reader.info().handedness, "left");
  std::vector<GroundTruthFrame> alone_gt;
  ASSERT_TRUE(alone_reader.ReadGroundTruth(&alone_gt).ok());
  ASSERT_EQ(alone_gt[2].hands.size(), 1u);
  EXPECT_EQ(alone_gt[2].hands[0].handedness, "left");
  EXPECT_LT((alone_gt[2].hands[0].joints[kPalm] - gt[2].hands[1].joints[kPalm]).norm(), 1e-9);
  std::filesystem::remove_all(alone.out_folder);
  o.hands = 3;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("hands"), std::string::npos) << error;
  std::filesystem::remove_all(o.out_folder);
}

TEST(SynthesizerTest, BadOptionsNameTheProblem) {
  SynthOptions o = SmallOptions(TempFolder("bad"));
  o.motion = "dance";
  SynthSummary summary;
  Status s = SynthesizeSequence(o, nullptr, &summary);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("dance"), std::string::npos);
  o = SmallOptions(TempFolder("bad"));
  o.mesh_path = "/nonexistent/hand.glb";
  s = SynthesizeSequence(o, nullptr, &summary);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent/hand.glb"), std::string::npos);
}

TEST(SynthesizerTest, CameraRingLooksAtTheCentre) {
  const Eigen::Vector3d centre(0, 0, 0.45);
  const std::vector<Camera> ring = ColorCameraRing(Camera(), 4, centre, 0.5);
  ASSERT_EQ(ring.size(), 4u);
  for (const Camera& c : ring) {
    const Eigen::Vector3d in_camera = c.world_from_camera.inverse() * centre;
    EXPECT_NEAR(in_camera.x(), 0.0, 1e-9);
    EXPECT_NEAR(in_camera.y(), 0.0, 1e-9);
    EXPECT_NEAR(in_camera.z(), 0.5, 1e-9);
    EXPECT_NEAR(c.world_from_camera.linear().determinant(), 1.0, 1e-9);
  }
}

}  // namespace
}  // namespace gausshand

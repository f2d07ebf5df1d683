#include "gausshand/forest/forest.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "gausshand/forest/hand_region.h"
#include "gausshand/forest/trainer.h"
#include "support/test_camera.h"

namespace gausshand {
namespace {

// A toy "hand" with a known answer: a flat plate (palm) on a forearm bar, with one finger
// (a base segment and a tip segment) sticking out of the plate's far edge, all facing the
// camera in front of a far wall, rotated in the image plane, at a random depth.
struct ToyScene {
  DepthImage depth;
  LabelImage labels;
  Camera camera;
};

ToyScene RenderToy(uint64_t seed, double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  ToyScene s;
  s.camera = PinholeCamera(160, 120, 112.0, 112.0, 80.0, 60.0);
  s.depth = DepthImage(160, 120, 0.0f);
  s.labels = LabelImage(160, 120, kPartBackground);
  const double z = 0.30 + 0.35 * U(rng);
  const double angle = (U(rng) - 0.5) * 1.2;
  const double cx = (U(rng) - 0.5) * 0.06, cy = (U(rng) - 0.5) * 0.04 + 0.02;
  const double c = std::cos(angle), sn = std::sin(angle);
  const double wall = z + 0.5;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      // Lateral position at the hand's depth, in the hand frame (a up, b across).
      const double X = (x - 80.0) * z / 112.0 - cx, Y = (y - 60.0) * z / 112.0 - cy;
      const double b = (c * X + sn * Y) / scale, a = (sn * X - c * Y) / scale;
      double d = wall;
      int label = kPartBackground;
      if (std::fabs(b) < 0.04 && a > -0.04 && a < 0.04) {  // palm plate
        d = z;
        label = kPartPalm;
      } else if (std::fabs(b) < 0.025 && a <= -0.04 && a > -0.14) {  // forearm
        d = z + 0.01 + 0.2 * b * b / 0.025;
        label = kPartForearm;
      } else if (std::fabs(b - 0.015) < 0.01 && a >= 0.04 && a < 0.08) {  // finger base
        d = z - 0.005 + 0.3 * (b - 0.015) * (b - 0.015) / 0.01;
        label = kPartIndexBase;
      } else if (std::fabs(b - 0.015) < 0.009 && a >= 0.08 && a < 0.11) {  // finger tip
        d = z - 0.006 + 0.3 * (b - 0.015) * (b - 0.015) / 0.01;
        label = kPartIndexTip;
      }
      s.depth.at(x, y) = static_cast<float>(d);
      s.labels.at(x, y) = static_cast<uint8_t>(label);
    }
  return s;
}

ForestTrainingOptions SmallOptions() {
  ForestTrainingOptions o;
  o.num_trees = 2;
  o.max_depth = 12;
  o.pixels_per_part = 60;
  o.num_candidate_features = 60;
  o.num_candidate_thresholds = 10;
  o.max_offset_m = 0.08;
  o.seed = 7;
  o.num_threads = 1;
  return o;
}

std::vector<ForestTrainingImage> ToyTrainingSet(int count, uint64_t first_seed) {
  std::vector<ForestTrainingImage> images;
  for (int i = 0; i < count; ++i) {
    const ToyScene s = RenderToy(first_seed + i);
    ForestTrainingImage im;
    EXPECT_TRUE(MakeForestTrainingImage(s.depth, s.labels, s.camera, HandRegionOptions(), 20, &im).ok());
    images.push_back(im);
  }
  return images;
}

const RandomForest& ToyForest() {
  static const RandomForest forest = [] {
    RandomForest f;
    ForestTrainingSummary summary;
    const Status st = TrainForest(ToyTrainingSet(30, 100), SmallOptions(), {"toy"}, &f, &summary);
    EXPECT_TRUE(st.ok()) << st.message();
    return f;
  }();
  return forest;
}

TEST(HandRegionTest, KeepsNearestObjectAndDropsWall) {
  const ToyScene s = RenderToy(3);
  HandRegion region;
  ASSERT_TRUE(FindHandRegion(s.depth, s.camera, HandRegionOptions(), &region).ok());
  int hand = 0, hand_in = 0, wall_in = 0;
  for (size_t i = 0; i < s.depth.data.size(); ++i) {
    if (s.labels.data[i] != kPartBackground) {
      ++hand;
      hand_in += region.mask.data[i];
    } else {
      wall_in += region.mask.data[i];
    }
  }
  EXPECT_GT(hand_in, 0.95 * hand);
  EXPECT_EQ(wall_in, 0);
  EXPECT_EQ(region.num_pixels, hand_in);
  EXPECT_LE(region.x0, region.x1);
}

TEST(HandRegionTest, DropsDisconnectedClutterAtTheSameDepth) {
  ToyScene s = RenderToy(3);
  HandRegion region;
  ASSERT_TRUE(FindHandRegion(s.depth, s.camera, HandRegionOptions(), &region).ok());
  const float z = static_cast<float>(region.nearest_depth_m + 0.02);
  // A box in the bottom-left corner, at the hand's depth, surrounded by the far wall.
  int box = 0;
  for (int y = 100; y < 118; ++y)
    for (int x = 2; x < 14; ++x)
      if (s.labels.at(x, y) == kPartBackground) {
        s.depth.at(x, y) = z;
        ++box;
      }
  ASSERT_GT(box, 50);
  HandRegion with_box;
  ASSERT_TRUE(FindHandRegion(s.depth, s.camera, HandRegionOptions(), &with_box).ok());
  EXPECT_EQ(with_box.num_pixels, region.num_pixels);
  HandRegionOptions unconnected;
  unconnected.connected = false;
  ASSERT_TRUE(FindHandRegion(s.depth, s.camera, unconnected, &with_box).ok());
  EXPECT_GT(with_box.num_pixels, region.num_pixels);  // (part of) the box is kept
}

TEST(HandRegionTest, EmptyFrameIsNoHand) {
  Camera camera;
  DepthImage depth(camera.width, camera.height, 0.0f);
  HandRegion region;
  const Status st = FindHandRegion(depth, camera, HandRegionOptions(), &region);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("no hand"), std::string::npos);
  DepthImage wrong(10, 10, 0.5f);
  EXPECT_FALSE(FindHandRegion(wrong, camera, HandRegionOptions(), &region).ok());
}

TEST(ForestTest, FeatureIsDepthInvariant) {
  // A step edge seen at two depths: the same metric offset crosses it at both.
  for (float z : {0.3f, 0.6f}) {
    Image<float> probe(200, 100, kForestBackgroundDepthM);
    const double fx = 200.0;
    const int edge = 100 + static_cast<int>(0.03 * fx / z);  // 3 cm to the right of x = 100
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < edge; ++x) probe.at(x, y) = z;
    const float s = static_cast<float>(fx / z);
    EXPECT_FLOAT_EQ(EvaluateForestFeature(probe, s, 100, 50, 0.02f, 0.0f, 0.0f, 0.0f), 0.0f);
    EXPECT_FLOAT_EQ(EvaluateForestFeature(probe, s, 100, 50, 0.04f, 0.0f, 0.0f, 0.0f),
                    kForestBackgroundDepthM - z);
  }
}

TEST(ForestTest, LearnsToyPartsOnUnseenScenes) {
  const RandomForest& forest = ToyForest();
  ASSERT_FALSE(forest.empty());
  PartConfusion confusion;
  for (int i = 0; i < 8; ++i) {
    const ToyScene s = RenderToy(5000 + i);
    HandRegion region;
    ASSERT_TRUE(FindHandRegion(s.depth, s.camera, HandRegionOptions(), &region).ok());
    PartMap map;
    ASSERT_TRUE(forest.Classify(s.depth, s.camera, region, ClassifyOptions(), &map).ok());
    AccumulateConfusion(map, s.labels, &confusion);
    // Probabilities are distributions where classified.
    const float* p = map.At((region.x0 + region.x1) / 2, (region.y0 + region.y1) / 2);
    if (p) {
      float sum = 0;
      for (int k = 0; k < kNumParts; ++k) sum += p[k];
      EXPECT_NEAR(sum, 1.0f, 1e-4);
    }
  }
  std::printf("toy forest: overall %.3f, palm %.3f, tip %.3f\n", confusion.OverallAccuracy(false),
              confusion.PartAccuracy(kPartPalm), confusion.PartAccuracy(kPartIndexTip));
  EXPECT_GT(confusion.OverallAccuracy(false), 0.9);
  for (int part : {kPartForearm, kPartPalm, kPartIndexBase, kPartIndexTip})
    EXPECT_GT(confusion.PartAccuracy(part), 0.75) << PartNames()[part];
}

TEST(ForestTest, StrideAndThreadsGiveConsistentMaps) {
  const RandomForest& forest = ToyForest();
  const ToyScene s = RenderToy(6001);
  HandRegion region;
  ASSERT_TRUE(FindHandRegion(s.depth, s.camera, HandRegionOptions(), &region).ok());
  PartMap a, b, c;
  ClassifyOptions o;
  ASSERT_TRUE(forest.Classify(s.depth, s.camera, region, o, &a).ok());
  o.num_threads = 2;
  ASSERT_TRUE(forest.Classify(s.depth, s.camera, region, o, &b).ok());
  EXPECT_EQ(a.labels.data, b.labels.data);
  EXPECT_EQ(a.probabilities, b.probabilities);
  o.num_threads = 1;
  o.stride = 2;
  ASSERT_TRUE(forest.Classify(s.depth, s.camera, region, o, &c).ok());
  int same = 0, total = 0;
  for (size_t i = 0; i < a.labels.data.size(); ++i) {
    if (!a.classified.data[i]) continue;
    EXPECT_TRUE(c.classified.data[i]);
    ++total;
    same += a.labels.data[i] == c.labels.data[i];
  }
  EXPECT_GT(same, 0.85 * total);
  // ClassifyPixel agrees with Classify.
  Image<float> probe;
  MakeProbeImage(s.depth, region, &probe);
  const int x = (region.x0 + region.x1) / 2, y = (region.y0 + region.y1) / 2;
  if (a.At(x, y)) {
    float dist[kNumParts];
    forest.ClassifyPixel(probe, s.camera.fx, x, y, dist);
    for (int k = 0; k < kNumParts; ++k) EXPECT_FLOAT_EQ(dist[k], a.At(x, y)[k]);
  }
}

TEST(ForestTest, TrainingIsDeterministicAcrossThreadCounts) {
  const std::vector<ForestTrainingImage> images = ToyTrainingSet(6, 200);
  ForestTrainingOptions o = SmallOptions();
  o.num_trees = 1;
  o.max_depth = 8;
  RandomForest a, b, c;
  ASSERT_TRUE(TrainForest(images, o, {}, &a, nullptr).ok());
  o.num_threads = 2;
  ASSERT_TRUE(TrainForest(images, o, {}, &b, nullptr).ok());
  EXPECT_EQ(a.Serialize(), b.Serialize());
  o.seed = 8;
  ASSERT_TRUE(TrainForest(images, o, {}, &c, nullptr).ok());
  EXPECT_NE(a.Serialize(), c.Serialize());
}

TEST(ForestTest, TrainingRejectsBadInput) {
  RandomForest f;
  EXPECT_FALSE(TrainForest({}, SmallOptions(), {}, &f, nullptr).ok());
  ForestTrainingOptions o = SmallOptions();
  o.max_depth = 0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_depth"), std::string::npos);
  EXPECT_FALSE(TrainForest(ToyTrainingSet(1, 1), o, {}, &f, nullptr).ok());
}

TEST(ForestTest, NaturalPriorLeavesFavourLargeParts) {
  const std::vector<ForestTrainingImage> images = ToyTrainingSet(4, 300);
  ForestTrainingOptions o = SmallOptions();
  o.num_trees = 1;
  o.max_depth = 1;  // a stump: leaves mix parts, so the prior shows
  RandomForest balanced, natural;
  ASSERT_TRUE(TrainForest(images, o, {}, &balanced, nullptr).ok());
  o.natural_prior_leaves = true;
  ASSERT_TRUE(TrainForest(images, o, {}, &natural, nullptr).ok());
  // The palm (largest part) gains probability mass in the leaf where it is present.
  double balanced_palm = 0, natural_palm = 0;
  for (int l = 0; l < balanced.trees()[0].num_leaves(); ++l) {
    balanced_palm = std::max(balanced_palm, double(balanced.trees()[0].leaves[l * kNumParts + kPartPalm]));
    natural_palm = std::max(natural_palm, double(natural.trees()[0].leaves[l * kNumParts + kPartPalm]));
  }
  EXPECT_GT(natural_palm, balanced_palm);
}

// ---- File format ----

RandomForest TinyForest() {
  ForestTree tree;
  tree.nodes.resize(3);
  tree.nodes[0].u_x = 0.01f;
  tree.nodes[0].v_y = -0.02f;
  tree.nodes[0].threshold_m = 0.05f;
  tree.nodes[0].left = 1;
  tree.nodes[1].leaf = 0;
  tree.nodes[2].leaf = 1;
  tree.leaves.assign(2 * kNumParts, 0.0f);
  tree.leaves[kPartPalm] = 0.75f;
  tree.leaves[kPartIndexTip] = 0.25f;
  tree.leaves[kNumParts + kPartForearm] = 1.0f;
  return RandomForest({tree, tree}, {"tiny test forest"});
}

TEST(ForestFileTest, RoundTrip) {
  const RandomForest& forest = ToyForest();
  RandomForest parsed;
  const Status st = RandomForest::Parse(forest.Serialize(), "toy.bin", &parsed);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(parsed.metadata().description, "toy");
  ASSERT_EQ(parsed.num_trees(), forest.num_trees());
  for (int t = 0; t < forest.num_trees(); ++t) {
    ASSERT_EQ(parsed.trees()[t].nodes.size(), forest.trees()[t].nodes.size());
    for (size_t i = 0; i < forest.trees()[t].nodes.size(); ++i) {
      EXPECT_EQ(parsed.trees()[t].nodes[i].left, forest.trees()[t].nodes[i].left);
      EXPECT_EQ(parsed.trees()[t].nodes[i].threshold_m, forest.trees()[t].nodes[i].threshold_m);
    }
    ASSERT_EQ(parsed.trees()[t].leaves.size(), forest.trees()[t].leaves.size());
    for (size_t i = 0; i < forest.trees()[t].leaves.size(); ++i)
      EXPECT_NEAR(parsed.trees()[t].leaves[i], forest.trees()[t].leaves[i], 1e-4);
  }
  // Serialization is stable after one round trip (leaves quantized once).
  RandomForest again;
  ASSERT_TRUE(RandomForest::Parse(parsed.Serialize(), "again.bin", &again).ok());
  EXPECT_EQ(again.Serialize(), parsed.Serialize());
}

TEST(ForestFileTest, SaveAndLoad) {
  const std::string path = ::testing::TempDir() + "/gausshand_forest_test.bin";
  ASSERT_TRUE(TinyForest().Save(path).ok());
  RandomForest loaded;
  ASSERT_TRUE(RandomForest::Load(path, &loaded).ok());
  EXPECT_EQ(loaded.TotalNodes(), 6);
  EXPECT_EQ(loaded.TotalLeaves(), 4);
  const Status missing = RandomForest::Load(path + ".missing", &loaded);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find(".missing"), std::string::npos);
}

// Rewrites the trailing checksum so structural errors reach the validator.
std::string Reseal(std::string bytes) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i + 8 < bytes.size(); ++i) {
    h ^= static_cast<uint8_t>(bytes[i]);
    h *= 1099511628211ull;
  }
  std::memcpy(&bytes[bytes.size() - 8], &h, 8);
  return bytes;
}

void ExpectParseError(const std::string& bytes, const std::string& needle) {
  RandomForest f;
  const Status st = RandomForest::Parse(bytes, "bad.bin", &f);
  ASSERT_FALSE(st.ok()) << "expected an error containing '" << needle << "'";
  EXPECT_NE(st.message().find("bad.bin"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find(needle), std::string::npos) << st.message();
}

TEST(ForestFileTest, RejectsMalformedFiles) {
  const RandomForest tiny = TinyForest();
  const std::string good = tiny.Serialize();
  {
    RandomForest f;
    ASSERT_TRUE(RandomForest::Parse(good, "good.bin", &f).ok());
  }
  ExpectParseError("", "magic");
  ExpectParseError("NOTAFOREST-----------------", "magic");
  ExpectParseError(good.substr(0, good.size() / 2), "checksum");
  ExpectParseError(good.substr(0, 14), "truncated");
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  ExpectParseError(flipped, "checksum");
  std::string version = good;
  version[8] = 9;
  ExpectParseError(Reseal(version), "version 9");
  // Header offsets: magic 8, version 4, parts 4, trees 4, background 4, description length 4.
  const size_t description = 8 + 4 * 5;
  const size_t tree0 = description + tiny.metadata().description.size();
  const size_t node0 = tree0 + 8;
  {
    std::string b = good;
    const int32_t child = 7;  // out of range
    std::memcpy(&b[node0 + 20], &child, 4);
    ExpectParseError(Reseal(b), "child index 7 out of range");
  }
  {
    std::string b = good;
    const int32_t child = 0;  // points back at the root (a cycle)
    std::memcpy(&b[node0 + 20], &child, 4);
    ExpectParseError(Reseal(b), "child index 0 out of range");
  }
  {
    std::string b = good;
    const float nan = std::nanf("");
    std::memcpy(&b[node0 + 16], &nan, 4);
    ExpectParseError(Reseal(b), "threshold is not finite");
  }
  {
    std::string b = good;
    const int32_t leaf = 5;  // only 2 leaves
    std::memcpy(&b[node0 + 28 + 24], &leaf, 4);
    ExpectParseError(Reseal(b), "leaf index 5 out of range");
  }
  {
    std::string b = good;
    const uint32_t trees = 0;
    std::memcpy(&b[16], &trees, 4);
    ExpectParseError(Reseal(b), "num_trees");
  }
  {
    std::string b = good;
    b.insert(b.size() - 8, "xyz");
    ExpectParseError(Reseal(b), "unexpected bytes");
  }
  {
    std::string b = good;
    const uint32_t nodes = 1000;  // more nodes than the file holds
    std::memcpy(&b[tree0], &nodes, 4);
    ExpectParseError(Reseal(b), "truncated");
  }
}

TEST(ForestTest, ClassifyRejectsBadInput) {
  const RandomForest tiny = TinyForest();
  const ToyScene s = RenderToy(1);
  HandRegion region;
  ASSERT_TRUE(FindHandRegion(s.depth, s.camera, HandRegionOptions(), &region).ok());
  PartMap map;
  ClassifyOptions o;
  o.stride = 0;
  EXPECT_FALSE(tiny.Classify(s.depth, s.camera, region, o, &map).ok());
  DepthImage small(10, 10, 0.5f);
  EXPECT_FALSE(tiny.Classify(small, s.camera, region, ClassifyOptions(), &map).ok());
  EXPECT_FALSE(RandomForest().Classify(s.depth, s.camera, region, ClassifyOptions(), &map).ok());
  EXPECT_TRUE(tiny.Classify(s.depth, s.camera, region, ClassifyOptions(), &map).ok());
}

}  // namespace
}  // namespace gausshand

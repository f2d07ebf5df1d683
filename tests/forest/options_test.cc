// IsValid of the forest module's options: each invalid field is rejected by name, and the
// functions taking the options return that error.
#include <cmath>

#include <gtest/gtest.h>

#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/forest/trainer.h"
#include "support/options_test_util.h"

namespace gausshand {
namespace {

TEST(ForestOptionsTest, ClassifyOptionsNameTheInvalidField) {
  const ClassifyOptions valid;
  ExpectInvalidField(valid, [](ClassifyOptions& o) { o.stride = 0; }, "stride");
  ExpectInvalidField(valid, [](ClassifyOptions& o) { o.stride = 9; }, "stride");
  ExpectInvalidField(valid, [](ClassifyOptions& o) { o.num_threads = 0; }, "num_threads");
  ExpectInvalidField(valid, [](ClassifyOptions& o) { o.max_trees = -1; }, "max_trees");
}

TEST(ForestOptionsTest, HandRegionOptionsNameTheInvalidField) {
  const HandRegionOptions valid;
  ExpectInvalidField(valid, [](HandRegionOptions& o) { o.min_depth_m = 0; }, "min_depth_m");
  ExpectInvalidField(valid, [](HandRegionOptions& o) { o.max_depth_m = 0.05; }, "max_depth_m");
  ExpectInvalidField(valid, [](HandRegionOptions& o) { o.band_m = NAN; }, "band_m");
  ExpectInvalidField(valid, [](HandRegionOptions& o) { o.nearest_min_pixels = 0; }, "nearest_min_pixels");
  ExpectInvalidField(valid, [](HandRegionOptions& o) { o.max_radius_m = 0; }, "max_radius_m");
  ExpectInvalidField(valid, [](HandRegionOptions& o) { o.jump_m = -1; }, "jump_m");
  ExpectInvalidField(valid, [](HandRegionOptions& o) { o.min_region_pixels = 0; }, "min_region_pixels");
}

TEST(ForestOptionsTest, TrainingOptionsNameTheInvalidField) {
  const ForestTrainingOptions valid;
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.num_trees = 0; }, "num_trees");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.max_depth = 41; }, "max_depth");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.pixels_per_part = 0; }, "pixels_per_part");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.num_candidate_features = 0; },
                     "num_candidate_features");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.num_candidate_thresholds = 257; },
                     "num_candidate_thresholds");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.max_split_samples = 9; }, "max_split_samples");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.min_samples_split = 1; }, "min_samples_split");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.min_samples_leaf = 0; }, "min_samples_leaf");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.min_gain = NAN; }, "min_gain");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.max_offset_m = 0; }, "max_offset_m");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.unary_fraction = 1.5; }, "unary_fraction");
  ExpectInvalidField(valid, [](ForestTrainingOptions& o) { o.num_threads = -1; }, "num_threads");
}

TEST(ForestOptionsTest, FindHandRegionAndClassifyReturnTheError) {
  Camera camera;
  DepthImage depth(camera.width, camera.height, 0.5f);
  HandRegionOptions bad_region;
  bad_region.band_m = 0;
  HandRegion region;
  const Status s = FindHandRegion(depth, camera, bad_region, &region);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("band_m"), std::string::npos) << s.message();
  ClassifyOptions bad_classify;
  bad_classify.num_threads = 0;
  PartMap map;
  const Status c = RandomForest().Classify(depth, camera, region, bad_classify, &map);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.message().find("num_threads"), std::string::npos) << c.message();
}

}  // namespace
}  // namespace gausshand

// Training of the hand-part random forest (forest.h) from labelled depth images, after
// Shotton et al. (CVPR 2011): every tree is grown depth-first from its own random sample
// of pixels (a fixed number per part and image, so small parts such as fingertips are not
// drowned by the palm and the background); each split is chosen among random candidate
// offset pairs and thresholds by the information gain (Shannon entropy) of the part
// labels. Training is deterministic given the seed, whatever the number of threads
// (OpenMP is used over the candidates of large nodes).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/forest/forest.h"
#include "gausshand/forest/hand_region.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

// One training image, cropped to its hand region's box plus a margin: the probe image
// (metres; kForestBackgroundDepthM off the region) and the ground-truth part labels. The
// region pixels are those whose probe depth is below kForestBackgroundDepthM.
struct ForestTrainingImage {
  Image<float> probe;
  LabelImage labels;
  double fx = 0.0;  // focal length of the camera, pixels
};

// Builds a training image from a depth frame and its label image: finds the hand region
// with `region_options` (the same segmentation as at test time), crops to its box
// widened by `margin_px`. Since every probe outside the region reads the background
// constant, any margin (0 included) gives exactly the features of the full image.
// Errors: size mismatch, no hand region.
Status MakeForestTrainingImage(const DepthImage& depth, const LabelImage& labels,
                               const Camera& camera, const HandRegionOptions& region_options,
                               int margin_px, ForestTrainingImage* image);

struct ForestTrainingOptions {
  int num_trees = 3;
  int max_depth = 20;
  // Pixels sampled per part present in an image, per tree (balanced sampling).
  int pixels_per_part = 40;
  int num_candidate_features = 200;
  int num_candidate_thresholds = 16;
  // Split selection uses at most this many of a node's samples (a random subset).
  int max_split_samples = 3000;
  int min_samples_split = 12;
  int min_samples_leaf = 3;
  double min_gain = 1e-4;  // nats
  // Offsets are drawn per coordinate uniformly in [-max_offset_m, max_offset_m].
  double max_offset_m = 0.10;
  // Fraction of candidates with v = 0 (f = d(x + u/d) - d(x)).
  double unary_fraction = 0.3;
  // When true, leaf distributions are reweighted from the balanced sample back to the
  // parts' frequencies in the training region pixels (posterior under the natural prior);
  // when false they stay balanced (uniform prior over parts).
  bool natural_prior_leaves = false;
  uint64_t seed = 1;
  int num_threads = 0;  // 0 = OpenMP default

  bool IsValid(std::string* error) const;
};

struct ForestTrainingSummary {
  int num_images = 0;
  std::vector<int> samples_per_tree;
  std::vector<int> nodes_per_tree;
  std::vector<int> leaves_per_tree;
  std::vector<int> depth_per_tree;
  double seconds = 0.0;
  std::string BriefReport() const;
};

// Called after each tree with (trees done, total trees).
using ForestProgressCallback = std::function<void(int, int)>;

// Trains a forest from `images`. Errors: invalid options, no images, no labelled pixels.
Status TrainForest(const std::vector<ForestTrainingImage>& images,
                   const ForestTrainingOptions& options, const ForestMetadata& metadata,
                   RandomForest* forest, ForestTrainingSummary* summary,
                   const ForestProgressCallback& progress = nullptr);

// Pixel-accuracy bookkeeping for evaluation: a confusion matrix over the region pixels,
// counts[truth][predicted].
struct PartConfusion {
  std::array<std::array<int64_t, kNumParts>, kNumParts> counts{};

  void Add(const PartConfusion& other);
  // Fraction of pixels whose prediction equals the truth; with `include_background` false
  // only pixels whose truth is a hand part (forearm included) count.
  double OverallAccuracy(bool include_background) const;
  // Per-part recall (fraction of the part's pixels labelled as it); NaN without pixels.
  double PartAccuracy(int part) const;
  int64_t PartPixels(int part) const;
};

// Adds the classified pixels of `part_map` against `truth` (same size) to `confusion`.
void AccumulateConfusion(const PartMap& part_map, const LabelImage& truth, PartConfusion* confusion);

}  // namespace gausshand

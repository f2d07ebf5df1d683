#include "gausshand/forest/trainer.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

namespace gausshand {

bool ForestTrainingOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { return Invalid(error, "forest training options: " + m); };
  if (num_trees < 1 || num_trees > 64) return fail("num_trees must be in 1..64");
  if (max_depth < 1 || max_depth > 40) return fail("max_depth must be in 1..40");
  if (pixels_per_part < 1) return fail("pixels_per_part must be >= 1");
  if (num_candidate_features < 1) return fail("num_candidate_features must be >= 1");
  if (num_candidate_thresholds < 1 || num_candidate_thresholds > 256)
    return fail("num_candidate_thresholds must be in 1..256");
  if (max_split_samples < 10) return fail("max_split_samples must be >= 10");
  if (min_samples_split < 2) return fail("min_samples_split must be >= 2");
  if (min_samples_leaf < 1) return fail("min_samples_leaf must be >= 1");
  if (!(min_gain >= 0)) return fail("min_gain must be >= 0");
  if (!(max_offset_m > 0 && max_offset_m <= kForestMaxOffsetM)) return fail("max_offset_m must be in (0, 1]");
  if (!(unary_fraction >= 0 && unary_fraction <= 1)) return fail("unary_fraction must be in [0, 1]");
  if (num_threads < 0) return fail("num_threads must be >= 0");
  return true;
}

std::string ForestTrainingSummary::BriefReport() const {
  std::ostringstream s;
  s << "trained " << nodes_per_tree.size() << " trees from " << num_images << " images in " << seconds << " s:";
  for (size_t t = 0; t < nodes_per_tree.size(); ++t)
    s << " [tree " << t << ": " << samples_per_tree[t] << " samples, " << nodes_per_tree[t] << " nodes, "
      << leaves_per_tree[t] << " leaves, depth " << depth_per_tree[t] << "]";
  return s.str();
}

Status MakeForestTrainingImage(const DepthImage& depth, const LabelImage& labels, const Camera& camera,
                               const HandRegionOptions& region_options, int margin_px,
                               ForestTrainingImage* image) {
  if (labels.width != depth.width || labels.height != depth.height || labels.data.size() != depth.data.size())
    return Status::Error("training image: label image size does not match the depth image");
  HandRegion region;
  GH_RETURN_IF_ERROR(FindHandRegion(depth, camera, region_options, &region));
  Image<float> probe;
  MakeProbeImage(depth, region, &probe);
  const int x0 = std::max(0, region.x0 - margin_px), y0 = std::max(0, region.y0 - margin_px);
  const int x1 = std::min(depth.width, region.x1 + margin_px), y1 = std::min(depth.height, region.y1 + margin_px);
  image->probe = Image<float>(x1 - x0, y1 - y0, kForestBackgroundDepthM);
  image->labels = LabelImage(x1 - x0, y1 - y0, kPartBackground);
  image->fx = camera.fx;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      image->probe.at(x - x0, y - y0) = probe.at(x, y);
      const uint8_t l = labels.at(x, y);
      image->labels.at(x - x0, y - y0) = l < kNumParts ? l : static_cast<uint8_t>(kPartBackground);
    }
  return Status::Ok();
}

namespace {

struct Sample {
  int32_t image;
  int16_t x, y;
  float scale;  // fx / d(x), pixels per metre
  int32_t label;
};

struct Candidate {
  float u_x, u_y, v_x, v_y;
};

uint64_t Mix(uint64_t a, uint64_t b) {
  uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Entropy(const int64_t* counts, int64_t total) {
  if (total <= 0) return 0.0;
  double h = 0.0;
  for (int p = 0; p < kNumParts; ++p)
    if (counts[p] > 0) {
      const double q = static_cast<double>(counts[p]) / total;
      h -= q * std::log(q);
    }
  return h;
}

class TreeBuilder {
 public:
  TreeBuilder(const std::vector<ForestTrainingImage>& images, const ForestTrainingOptions& options,
              const std::array<double, kNumParts>& leaf_weights, uint64_t tree_seed, int num_threads)
      : images_(images), options_(options), leaf_weights_(leaf_weights), tree_seed_(tree_seed),
        num_threads_(num_threads) {}

  void Build(std::vector<Sample>* samples, ForestTree* tree) {
    samples_ = samples;
    tree_ = tree;
    tree_->nodes.assign(1, ForestNode());
    tree_->leaves.clear();
    Grow(0, 0, samples_->size(), 0);
  }

 private:
  float Response(const Sample& s, const Candidate& c) const {
    return EvaluateForestFeature(images_[s.image].probe, s.scale, s.x, s.y, c.u_x, c.u_y, c.v_x, c.v_y);
  }

  void MakeLeaf(int node, size_t begin, size_t end) {
    std::array<double, kNumParts> h{};
    for (size_t i = begin; i < end; ++i) h[(*samples_)[i].label] += leaf_weights_[(*samples_)[i].label];
    double sum = 0;
    for (double v : h) sum += v;
    const int leaf = tree_->num_leaves();
    for (int p = 0; p < kNumParts; ++p)
      tree_->leaves.push_back(static_cast<float>(sum > 0 ? h[p] / sum : 1.0 / kNumParts));
    tree_->nodes[node].left = -1;
    tree_->nodes[node].leaf = leaf;
  }

  void Grow(int node, size_t begin, size_t end, int depth) {
    const size_t n = end - begin;
    int64_t full[kNumParts] = {};
    for (size_t i = begin; i < end; ++i) ++full[(*samples_)[i].label];
    int classes = 0;
    for (int64_t c : full) classes += c > 0 ? 1 : 0;
    if (depth >= options_.max_depth || n < static_cast<size_t>(options_.min_samples_split) || classes <= 1) {
      MakeLeaf(node, begin, end);
      return;
    }
    std::mt19937_64 rng(Mix(tree_seed_, static_cast<uint64_t>(node)));

    // Split selection on a random subset of at most max_split_samples samples.
    std::vector<uint32_t> subset(n);
    std::iota(subset.begin(), subset.end(), static_cast<uint32_t>(begin));
    const size_t m = std::min(n, static_cast<size_t>(options_.max_split_samples));
    if (m < n)
      for (size_t i = 0; i < m; ++i) {
        std::uniform_int_distribution<size_t> pick(i, n - 1);
        std::swap(subset[i], subset[pick(rng)]);
      }
    subset.resize(m);
    int64_t parent[kNumParts] = {};
    for (uint32_t i : subset) ++parent[(*samples_)[i].label];
    const double parent_entropy = Entropy(parent, static_cast<int64_t>(m));

    const int K = options_.num_candidate_features;
    const int T = options_.num_candidate_thresholds;
    std::vector<Candidate> candidates(K);
    std::vector<uint64_t> candidate_seeds(K);
    {
      const float r = static_cast<float>(options_.max_offset_m);
      std::uniform_real_distribution<float> offset(-r, r);
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      for (int k = 0; k < K; ++k) {
        Candidate& c = candidates[k];
        c.u_x = offset(rng);
        c.u_y = offset(rng);
        if (unit(rng) < options_.unary_fraction) {
          c.v_x = c.v_y = 0.0f;
        } else {
          c.v_x = offset(rng);
          c.v_y = offset(rng);
        }
        candidate_seeds[k] = rng();
      }
    }

    double best_gain = -1.0;
    int best_k = -1;
    float best_threshold = 0.0f;
    const bool parallel = num_threads_ > 1 && static_cast<int64_t>(m) * K >= 200000;
#pragma omp parallel num_threads(num_threads_) if (parallel)
    {
      std::vector<float> r(m);
      std::vector<float> thresholds(T);
      std::vector<int64_t> bins((T + 1) * kNumParts);
      double local_gain = -1.0;
      int local_k = -1;
      float local_threshold = 0.0f;
#pragma omp for schedule(dynamic, 4)
      for (int k = 0; k < K; ++k) {
        for (size_t i = 0; i < m; ++i) r[i] = Response((*samples_)[subset[i]], candidates[k]);
        std::mt19937_64 trng(candidate_seeds[k]);
        std::uniform_int_distribution<size_t> pick(0, m - 1);
        for (int t = 0; t < T; ++t) thresholds[t] = r[pick(trng)];
        std::sort(thresholds.begin(), thresholds.end());
        const int nt = static_cast<int>(std::unique(thresholds.begin(), thresholds.end()) - thresholds.begin());
        std::fill(bins.begin(), bins.end(), 0);
        for (size_t i = 0; i < m; ++i) {
          // bin b = number of thresholds <= r: the sample goes left for thresholds j >= b.
          const int b = static_cast<int>(std::upper_bound(thresholds.begin(), thresholds.begin() + nt, r[i]) -
                                         thresholds.begin());
          ++bins[b * kNumParts + (*samples_)[subset[i]].label];
        }
        int64_t left[kNumParts] = {};
        int64_t n_left = 0;
        for (int j = 0; j < nt; ++j) {
          for (int p = 0; p < kNumParts; ++p) {
            left[p] += bins[j * kNumParts + p];
            n_left += bins[j * kNumParts + p];
          }
          const int64_t n_right = static_cast<int64_t>(m) - n_left;
          if (n_left < options_.min_samples_leaf || n_right < options_.min_samples_leaf) continue;
          int64_t right[kNumParts];
          for (int p = 0; p < kNumParts; ++p) right[p] = parent[p] - left[p];
          const double gain = parent_entropy - (static_cast<double>(n_left) / m) * Entropy(left, n_left) -
                              (static_cast<double>(n_right) / m) * Entropy(right, n_right);
          if (gain > local_gain) {  // first (lowest j) wins ties within a candidate
            local_gain = gain;
            local_k = k;
            local_threshold = thresholds[j];
          }
        }
      }
#pragma omp critical(gausshand_forest_best_split)
      {
        // Deterministic whatever the thread count: larger gain wins, ties to the lower k.
        if (local_k >= 0 && (local_gain > best_gain || (local_gain == best_gain && local_k < best_k))) {
          best_gain = local_gain;
          best_k = local_k;
          best_threshold = local_threshold;
        }
      }
    }
    if (best_k < 0 || best_gain < options_.min_gain) {
      MakeLeaf(node, begin, end);
      return;
    }
    const Candidate& c = candidates[best_k];
    auto mid = std::partition(samples_->begin() + begin, samples_->begin() + end,
                              [&](const Sample& s) { return Response(s, c) < best_threshold; });
    const size_t split = static_cast<size_t>(mid - samples_->begin());
    if (split == begin || split == end) {
      MakeLeaf(node, begin, end);
      return;
    }
    const int left = static_cast<int>(tree_->nodes.size());
    tree_->nodes.resize(tree_->nodes.size() + 2);
    ForestNode& split_node = tree_->nodes[node];
    split_node.u_x = c.u_x;
    split_node.u_y = c.u_y;
    split_node.v_x = c.v_x;
    split_node.v_y = c.v_y;
    split_node.threshold_m = best_threshold;
    split_node.left = left;
    split_node.leaf = -1;
    Grow(left, begin, split, depth + 1);
    Grow(left + 1, split, end, depth + 1);
  }

  const std::vector<ForestTrainingImage>& images_;
  const ForestTrainingOptions& options_;
  const std::array<double, kNumParts>& leaf_weights_;
  uint64_t tree_seed_;
  int num_threads_;
  std::vector<Sample>* samples_ = nullptr;
  ForestTree* tree_ = nullptr;
};

}  // namespace

Status TrainForest(const std::vector<ForestTrainingImage>& images, const ForestTrainingOptions& options,
                   const ForestMetadata& metadata, RandomForest* forest, ForestTrainingSummary* summary,
                   const ForestProgressCallback& progress) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (images.empty()) return Status::Error("train forest: no training images");
  const auto start = std::chrono::steady_clock::now();
  const int num_threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();

  // Region pixels of every image, grouped by part.
  std::vector<std::array<std::vector<int32_t>, kNumParts>> pixels(images.size());
  std::array<double, kNumParts> natural{};
  int64_t total_region = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    const ForestTrainingImage& im = images[i];
    if (im.probe.width != im.labels.width || im.probe.height != im.labels.height || im.probe.empty())
      return Status::Error("train forest: image " + std::to_string(i) + " has mismatched probe and label sizes");
    if (!(im.fx > 0)) return Status::Error("train forest: image " + std::to_string(i) + " has no focal length");
    if (im.probe.width > 32767 || im.probe.height > 32767)
      return Status::Error("train forest: image " + std::to_string(i) + " is too large");
    for (int32_t k = 0; k < static_cast<int32_t>(im.probe.data.size()); ++k) {
      const float d = im.probe.data[k];
      if (!(d > 0 && d < kForestBackgroundDepthM)) continue;
      const int l = im.labels.data[k] < kNumParts ? im.labels.data[k] : 0;
      pixels[i][l].push_back(k);
      natural[l] += 1;
      ++total_region;
    }
  }
  if (total_region == 0) return Status::Error("train forest: the images have no hand-region pixels");

  ForestTrainingSummary local_summary;
  local_summary.num_images = static_cast<int>(images.size());
  std::vector<ForestTree> trees(options.num_trees);
  for (int t = 0; t < options.num_trees; ++t) {
    const uint64_t tree_seed = Mix(options.seed, 1000003ull * (t + 1));
    std::vector<Sample> samples;
    std::array<double, kNumParts> sampled{};
    for (size_t i = 0; i < images.size(); ++i) {
      std::mt19937_64 rng(Mix(tree_seed, i));
      const ForestTrainingImage& im = images[i];
      for (int p = 0; p < kNumParts; ++p) {
        std::vector<int32_t> list = pixels[i][p];
        const size_t take = std::min(list.size(), static_cast<size_t>(options.pixels_per_part));
        for (size_t j = 0; j < take; ++j) {
          std::uniform_int_distribution<size_t> pick(j, list.size() - 1);
          std::swap(list[j], list[pick(rng)]);
          const int32_t k = list[j];
          Sample s;
          s.image = static_cast<int32_t>(i);
          s.x = static_cast<int16_t>(k % im.probe.width);
          s.y = static_cast<int16_t>(k / im.probe.width);
          s.scale = static_cast<float>(im.fx / im.probe.data[k]);
          s.label = p;
          samples.push_back(s);
          sampled[p] += 1;
        }
      }
    }
    std::array<double, kNumParts> leaf_weights;
    for (int p = 0; p < kNumParts; ++p)
      leaf_weights[p] = options.natural_prior_leaves ? (sampled[p] > 0 ? natural[p] / sampled[p] : 0.0) : 1.0;
    TreeBuilder builder(images, options, leaf_weights, tree_seed, num_threads);
    builder.Build(&samples, &trees[t]);
    local_summary.samples_per_tree.push_back(static_cast<int>(samples.size()));
    local_summary.nodes_per_tree.push_back(static_cast<int>(trees[t].nodes.size()));
    local_summary.leaves_per_tree.push_back(trees[t].num_leaves());
    local_summary.depth_per_tree.push_back(trees[t].Depth());
    if (progress) progress(t + 1, options.num_trees);
  }
  RandomForest trained(std::move(trees), metadata);
  GH_RETURN_IF_ERROR(trained.Validate());
  *forest = std::move(trained);
  local_summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary) *summary = local_summary;
  return Status::Ok();
}

void PartConfusion::Add(const PartConfusion& other) {
  for (int a = 0; a < kNumParts; ++a)
    for (int b = 0; b < kNumParts; ++b) counts[a][b] += other.counts[a][b];
}

double PartConfusion::OverallAccuracy(bool include_background) const {
  int64_t right = 0, total = 0;
  for (int a = include_background ? 0 : 1; a < kNumParts; ++a)
    for (int b = 0; b < kNumParts; ++b) {
      total += counts[a][b];
      if (a == b) right += counts[a][b];
    }
  return total > 0 ? static_cast<double>(right) / total : std::numeric_limits<double>::quiet_NaN();
}

double PartConfusion::PartAccuracy(int part) const {
  const int64_t total = PartPixels(part);
  return total > 0 ? static_cast<double>(counts[part][part]) / total : std::numeric_limits<double>::quiet_NaN();
}

int64_t PartConfusion::PartPixels(int part) const {
  int64_t total = 0;
  for (int b = 0; b < kNumParts; ++b) total += counts[part][b];
  return total;
}

void AccumulateConfusion(const PartMap& part_map, const LabelImage& truth, PartConfusion* confusion) {
  if (truth.width != part_map.width || truth.height != part_map.height) return;
  for (int y = part_map.roi_y; y < part_map.roi_y + part_map.roi_height; ++y)
    for (int x = part_map.roi_x; x < part_map.roi_x + part_map.roi_width; ++x) {
      if (!part_map.classified.at(x, y)) continue;
      const int t = truth.at(x, y) < kNumParts ? truth.at(x, y) : 0;
      ++confusion->counts[t][part_map.labels.at(x, y)];
    }
}

}  // namespace gausshand

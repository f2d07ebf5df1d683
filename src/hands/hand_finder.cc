#include "gausshand/hands/hand_finder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>

namespace gausshand {

bool HandFinderOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("hand finder options: ") + m); };
  if (!segmentation.IsValid(error)) return false;
  if (stride < 1 || stride > 8) return fail("stride must be in [1, 8]");
  if (!(fine_radius_m > 0 && fine_radius_m < 0.2)) return fail("fine_radius_m must be in (0, 0.2) m");
  if (fine_min_points < 1) return fail("fine_min_points must be >= 1");
  if (min_fine_points < 1) return fail("min_fine_points must be >= 1");
  if (!(coarse_radius_m >= 0 && coarse_radius_m < 0.5)) return fail("coarse_radius_m must be in [0, 0.5) m");
  if (!(min_cluster_area_m2 >= 0 && min_cluster_area_m2 < 1)) return fail("min_cluster_area_m2 must be in [0, 1) m^2");
  if (max_hands < 1 || max_hands > 8) return fail("max_hands must be in [1, 8]");
  if (!(split_min_area_m2 > 0)) return fail("split_min_area_m2 must be positive");
  return true;
}

namespace {

// Sets `image` to a w x h image of zeros, reusing its buffer (Find runs every frame).
void Clear(int w, int h, DepthImage* image) {
  if (image->width != w || image->height != h) *image = DepthImage(w, h, 0.0f);
  else std::fill(image->data.begin(), image->data.end(), 0.0f);
}

// The sampled points as nanoflann's dataset.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return points[i][static_cast<int>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>, PointCloud, 3,
                                                   uint32_t>;

// Union-find over cluster indices (step 2).
int FindRoot(std::vector<int>* parent, int i) {
  while ((*parent)[i] != i) i = (*parent)[i] = (*parent)[(*parent)[i]];
  return i;
}

// Area of the surface one pixel at depth z sees (m^2).
double PixelArea(const Camera& camera, double z) { return z * z / (camera.fx * camera.fy); }

Eigen::Vector3d BackProject(const Camera& camera, int x, int y, double z) {
  return {(x - camera.cx) * z / camera.fx, (y - camera.cy) * z / camera.fy, z};
}

// The wrist hint nearest `centre_m` within `radius_m`, or null.
const WristHint* NearestHint(const std::vector<WristHint>& hints, const Eigen::Vector3d& centre_m, double radius_m) {
  const WristHint* best = nullptr;
  double best_d = radius_m;
  for (const WristHint& h : hints) {
    const double d = (h.wrist_m - centre_m).norm();
    if (d < best_d) best_d = d, best = &h;
  }
  return best;
}

}  // namespace

struct HandFinder::Impl {
  PointCloud cloud;
  std::vector<int> point_pixel;   // pixel index of each sampled point
  std::vector<int> point_label;   // fine cluster of each point (-1 noise, -2 unvisited)
  std::vector<uint32_t> queue;
  std::vector<std::pair<uint32_t, float>> neighbours;
  std::vector<int> sample_of_pixel;  // sampled point index at each sampled pixel, -1 none
  HandSegmenter segmenter;
  DepthImage region_depth;  // one region's pixels, 0 elsewhere
  DepthImage half_depth;    // one half of a split region
  std::vector<int> region_pixels;
  std::vector<int> stack;
  std::vector<float> removed_depth;  // depth of the pixels RemoveHand took, 0 elsewhere

  // Step 1: DBSCAN of the sampled points; returns the number of fine clusters.
  int FineClusters(const HandFinderOptions& options);
  // Removes from region_depth the hand's mask and the pixels of its band connected to
  // it (4-neighbours closer than jump_m in depth); returns the area removed (m^2).
  double RemoveHand(const HandSegmentation& hand, const Camera& camera, double jump_m);
  // Segments `depth` (a region's pixels) with the hint nearest its centroid.
  Status SegmentRegion(const DepthImage& depth, const Camera& camera, const HandFinderOptions& options,
                       const std::vector<WristHint>& hints, const Eigen::Vector3d& centre_m,
                       const DepthImage* removed_by_planes, HandSegmentation* out);
  // Step 3: tries `pixels` (of `depth`) as two touching hands; true and the two halves' segmentations when
  // both score as hands and their mean score beats `single_score`.
  bool TrySplit(const DepthImage& depth, const Camera& camera, const HandFinderOptions& options,
                const std::vector<WristHint>& hints, const std::vector<int>& pixels, double single_score,
                const DepthImage* removed_by_planes, HandSegmentation* a, HandSegmentation* b);
};

HandFinder::HandFinder() : impl_(std::make_unique<Impl>()) {}
HandFinder::~HandFinder() = default;

int HandFinder::Impl::FineClusters(const HandFinderOptions& options) {
  const size_t n = cloud.points.size();
  point_label.assign(n, -2);
  if (n == 0) return 0;
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const float r2 = static_cast<float>(options.fine_radius_m * options.fine_radius_m);
  nanoflann::SearchParams params(32, 0.0f, false);
  int clusters = 0;
  for (size_t seed = 0; seed < n; ++seed) {
    if (point_label[seed] != -2) continue;
    tree.radiusSearch(cloud.points[seed].data(), r2, neighbours, params);
    if (static_cast<int>(neighbours.size()) < options.fine_min_points) {
      point_label[seed] = -1;  // noise unless a core point reaches it later
      continue;
    }
    const int c = clusters++;
    point_label[seed] = c;
    queue.clear();
    for (const auto& nb : neighbours) queue.push_back(nb.first);
    for (size_t q = 0; q < queue.size(); ++q) {
      const uint32_t p = queue[q];
      if (point_label[p] == -1) point_label[p] = c;  // a border point
      if (point_label[p] != -2) continue;
      point_label[p] = c;
      tree.radiusSearch(cloud.points[p].data(), r2, neighbours, params);
      if (static_cast<int>(neighbours.size()) < options.fine_min_points) continue;  // border
      for (const auto& nb : neighbours)
        if (point_label[nb.first] < 0) queue.push_back(nb.first);
    }
  }
  return clusters;
}

double HandFinder::Impl::RemoveHand(const HandSegmentation& hand, const Camera& camera, double jump_m) {
  const int w = region_depth.width, h = region_depth.height;
  std::vector<float>& z = region_depth.data;
  const bool have_band = !hand.region_mask.empty();
  stack.clear();
  double area = 0.0;
  auto take = [&](int p) {
    area += PixelArea(camera, z[p]);
    removed_depth[p] = z[p];
    z[p] = 0.0f;
    stack.push_back(p);
  };
  removed_depth.assign(z.size(), 0.0f);
  for (int p = 0; p < w * h; ++p)
    if (hand.mask.data[p] && z[p] > 0) take(p);
  while (!stack.empty() && have_band) {
    const int p = stack.back();
    stack.pop_back();
    const int x = p % w, y = p / w;
    const int next[4] = {x > 0 ? p - 1 : -1, x + 1 < w ? p + 1 : -1, y > 0 ? p - w : -1, y + 1 < h ? p + w : -1};
    for (int q : next)
      if (q >= 0 && z[q] > 0 && hand.region_mask.data[q] && std::abs(z[q] - removed_depth[p]) < jump_m) take(q);
  }
  return area;
}

Status HandFinder::Impl::SegmentRegion(const DepthImage& depth, const Camera& camera,
                                       const HandFinderOptions& options, const std::vector<WristHint>& hints,
                                       const Eigen::Vector3d& centre_m, const DepthImage* removed_by_planes,
                                       HandSegmentation* out) {
  const WristHint* hint = NearestHint(hints, centre_m, options.segmentation.hint_radius_m);
  return segmenter.Segment(depth, camera, options.segmentation, hint, out, nullptr, removed_by_planes);
}

bool HandFinder::Impl::TrySplit(const DepthImage& depth, const Camera& camera, const HandFinderOptions& options,
                                const std::vector<WristHint>& hints, const std::vector<int>& pixels,
                                double single_score, const DepthImage* removed_by_planes, HandSegmentation* a,
                                HandSegmentation* b) {
  if (pixels.size() < 16) return false;
  std::vector<Eigen::Vector3d> points(pixels.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < pixels.size(); ++i) {
    const int p = pixels[i];
    points[i] = BackProject(camera, p % depth.width, p / depth.width, depth.data[p]);
    mean += points[i];
  }
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& q : points) cov += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Two hands side by side with their forearms are longer than wide: the split may be
  // across the first principal axis or the second. Both are tried; the better one is kept.
  double best = -std::numeric_limits<double>::infinity();
  HandSegmentation halves[2];
  std::vector<uint8_t> side(points.size(), 0);
  std::vector<double> along(points.size());
  for (int axis_index : {2, 1}) {
    const Eigen::Vector3d axis = eig.eigenvectors().col(axis_index);
    // Seeds at the 10 % and 90 % quantiles along the axis, then Lloyd iterations.
    for (size_t i = 0; i < points.size(); ++i) along[i] = (points[i] - mean).dot(axis);
    std::vector<double> sorted = along;
    std::sort(sorted.begin(), sorted.end());
    Eigen::Vector3d centres[2] = {mean + axis * sorted[sorted.size() / 10], mean + axis * sorted[sorted.size() * 9 / 10]};
    bool degenerate = false;
    for (int it = 0; it < 10 && !degenerate; ++it) {
      Eigen::Vector3d sums[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      int counts[2] = {0, 0};
      for (size_t i = 0; i < points.size(); ++i) {
        side[i] = (points[i] - centres[1]).squaredNorm() < (points[i] - centres[0]).squaredNorm();
        sums[side[i]] += points[i], ++counts[side[i]];
      }
      degenerate = counts[0] == 0 || counts[1] == 0;
      if (!degenerate) centres[0] = sums[0] / counts[0], centres[1] = sums[1] / counts[1];
    }
    if (degenerate) continue;
    bool both = true;
    for (int h = 0; h < 2 && both; ++h) {
      Clear(depth.width, depth.height, &half_depth);
      for (size_t i = 0; i < pixels.size(); ++i)
        if (side[i] == h) half_depth.data[pixels[i]] = depth.data[pixels[i]];
      both = SegmentRegion(half_depth, camera, options, hints, centres[h], removed_by_planes, &halves[h]).ok() &&
             halves[h].found;
    }
    const double mean_score = both ? 0.5 * (halves[0].hand_score + halves[1].hand_score) : best;
    if (both && mean_score > best) {
      best = mean_score;
      *a = halves[0];
      *b = halves[1];
    }
  }
  // Ties go to two hands: they explain the whole region, one hand only its part.
  return best >= single_score;
}

Status HandFinder::Find(const DepthImage& depth, const Camera& camera, const HandFinderOptions& options,
                        const std::vector<WristHint>& hints, HandFinding* out, const DepthImage* removed_by_planes) {
  if (out == nullptr) return Status::Error("hand finder: output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (depth.empty() || depth.width != camera.width || depth.height != camera.height ||
      depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return Status::Error("hand finder: depth image " + std::to_string(depth.width) + "x" +
                         std::to_string(depth.height) + " does not match camera '" + camera.name + "'");
  Impl& m = *impl_;
  const int w = depth.width, h = depth.height, s = options.stride;
  out->clusters.clear();
  out->hands.clear();
  if (out->cluster_labels.width != w || out->cluster_labels.height != h) out->cluster_labels = Image<int16_t>(w, h, -1);
  else std::fill(out->cluster_labels.data.begin(), out->cluster_labels.data.end(), int16_t{-1});

  // Sampled points in the depth range.
  const SegmentationOptions& so = options.segmentation;
  m.cloud.points.clear();
  m.point_pixel.clear();
  m.sample_of_pixel.assign(static_cast<size_t>(w) * h, -1);
  for (int y = 0; y < h; y += s)
    for (int x = 0; x < w; x += s) {
      const int p = y * w + x;
      const float z = depth.data[p];
      if (!(z >= so.min_depth_m && z <= so.max_depth_m)) continue;
      m.sample_of_pixel[p] = static_cast<int>(m.cloud.points.size());
      m.cloud.points.push_back(BackProject(camera, x, y, z).cast<float>());
      m.point_pixel.push_back(p);
    }

  // Step 1, then step 2: fine clusters (large enough) joined by centroid distance.
  const int fine = m.FineClusters(options);
  std::vector<int> fine_count(fine, 0);
  std::vector<Eigen::Vector3d> fine_centroid(fine, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < m.point_label.size(); ++i)
    if (m.point_label[i] >= 0) ++fine_count[m.point_label[i]], fine_centroid[m.point_label[i]] += m.cloud.points[i].cast<double>();
  std::vector<int> parent(fine);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<int> kept;
  for (int c = 0; c < fine; ++c)
    if (fine_count[c] >= options.min_fine_points) fine_centroid[c] /= fine_count[c], kept.push_back(c);
  if (!kept.empty() && options.coarse_radius_m > 0) {
    PointCloud centroids;
    for (int c : kept) centroids.points.push_back(fine_centroid[c].cast<float>());
    KdTree tree(3, centroids, nanoflann::KDTreeSingleIndexAdaptorParams(8));
    tree.buildIndex();
    const float r2 = static_cast<float>(options.coarse_radius_m * options.coarse_radius_m);
    nanoflann::SearchParams params(32, 0.0f, false);
    for (size_t k = 0; k < kept.size(); ++k) {
      tree.radiusSearch(centroids.points[k].data(), r2, m.neighbours, params);
      for (const auto& nb : m.neighbours) {
        const int ra = FindRoot(&parent, kept[k]), rb = FindRoot(&parent, kept[nb.first]);
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
  }
  // Coarse cluster index per fine cluster (-1: noise).
  std::vector<int> coarse_of_root(fine, -1), coarse_of_fine(fine, -1);
  int coarse = 0;
  for (int c : kept) {
    const int r = FindRoot(&parent, c);
    if (coarse_of_root[r] < 0) coarse_of_root[r] = coarse++;
    coarse_of_fine[c] = coarse_of_root[r];
  }

  // Every pixel in range joins the cluster of a sampled point of its stride cell (its own
  // cell's corners first) within the fine radius in depth.
  std::vector<DensityCluster> clusters(coarse);
  std::vector<std::vector<int>> cluster_pixels(coarse);
  for (DensityCluster& c : clusters) c.x_begin = w, c.y_begin = h;
  const float fine_z = static_cast<float>(options.fine_radius_m);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int p = y * w + x;
      const float z = depth.data[p];
      if (!(z >= so.min_depth_m && z <= so.max_depth_m)) continue;
      const int x0 = x - x % s, y0 = y - y % s;
      int label = -1;
      for (int k = 0; k < 4 && label < 0; ++k) {
        const int sx = x0 + (k & 1) * s, sy = y0 + (k >> 1) * s;
        if (sx >= w || sy >= h) continue;
        const int sp = m.sample_of_pixel[sy * w + sx];
        if (sp < 0 || m.point_label[sp] < 0 || std::abs(depth.data[sy * w + sx] - z) > fine_z) continue;
        label = coarse_of_fine[m.point_label[sp]];
      }
      if (label < 0) continue;
      DensityCluster& c = clusters[label];
      out->cluster_labels.data[p] = static_cast<int16_t>(label);
      cluster_pixels[label].push_back(p);
      c.area_m2 += PixelArea(camera, z);
      c.centroid_m += BackProject(camera, x, y, z);
      ++c.pixel_count;
      c.x_begin = std::min(c.x_begin, x), c.y_begin = std::min(c.y_begin, y);
      c.x_end = std::max(c.x_end, x + 1), c.y_end = std::max(c.y_end, y + 1);
    }
  for (DensityCluster& c : clusters)
    if (c.pixel_count > 0) c.centroid_m /= c.pixel_count;

  // Clusters large enough, largest first.
  std::vector<int> order;
  for (int c = 0; c < coarse; ++c)
    if (clusters[c].area_m2 >= options.min_cluster_area_m2) order.push_back(c);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return clusters[a].area_m2 > clusters[b].area_m2; });
  std::vector<int> new_index(coarse, -1);
  for (size_t i = 0; i < order.size(); ++i) new_index[order[i]] = static_cast<int>(i);
  for (int16_t& l : out->cluster_labels.data)
    if (l >= 0) l = static_cast<int16_t>(new_index[l]);

  // Each candidate: segment, take the hand out with its band, search the rest again.
  std::vector<FoundHand> found;
  for (int c : order) {
    out->clusters.push_back(clusters[c]);
    const int ci = static_cast<int>(out->clusters.size()) - 1;
    Clear(w, h, &m.region_depth);
    for (int p : cluster_pixels[c]) m.region_depth.data[p] = depth.data[p];
    double remaining_area = clusters[c].area_m2;
    Eigen::Vector3d centre = clusters[c].centroid_m;
    for (int attempt = 0; attempt < options.max_hands && remaining_area >= options.min_cluster_area_m2; ++attempt) {
      FoundHand hand;
      hand.cluster = ci;
      GH_RETURN_IF_ERROR(m.SegmentRegion(m.region_depth, camera, options, hints, centre, removed_by_planes,
                                         &hand.segmentation));
      // The region the segmenter looked at: the chosen (or best) candidate's band.
      const Image<uint8_t>& band = hand.segmentation.region_mask;
      m.region_pixels.clear();
      double band_area = 0.0;
      if (!band.empty())
        for (int p = 0; p < w * h; ++p)
          if (band.data[p] && m.region_depth.data[p] > 0)
            m.region_pixels.push_back(p), band_area += PixelArea(camera, m.region_depth.data[p]);
      if (options.split_touching && band_area >= options.split_min_area_m2) {
        FoundHand second;
        second.cluster = ci;
        const double single = hand.segmentation.found ? hand.segmentation.hand_score
                                                       : -std::numeric_limits<double>::infinity();
        HandSegmentation first_half;
        if (m.TrySplit(m.region_depth, camera, options, hints, m.region_pixels, single, removed_by_planes,
                       &first_half, &second.segmentation)) {
          hand.segmentation = std::move(first_half);
          hand.split = second.split = true;
          found.push_back(std::move(second));
        }
      }
      if (!hand.segmentation.found && !hand.split) break;
      found.push_back(std::move(hand));
      // Take the hand out with the part of its band connected to it (its forearm) and look
      // again in what is left: the band may hold another hand, joined as a fragment.
      for (size_t k = found.size() - (found.back().split ? 2 : 1); k < found.size(); ++k)
        remaining_area -= m.RemoveHand(found[k].segmentation, camera, options.segmentation.jump_m);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (int p : cluster_pixels[c])
        if (m.region_depth.data[p] > 0) sum += BackProject(camera, p % w, p / w, m.region_depth.data[p]), ++count;
      if (count == 0) break;
      centre = sum / count;
    }
  }
  std::stable_sort(found.begin(), found.end(), [](const FoundHand& a, const FoundHand& b) {
    return a.segmentation.hand_score > b.segmentation.hand_score;
  });
  if (static_cast<int>(found.size()) > options.max_hands) found.resize(options.max_hands);
  out->hands = std::move(found);
  return Status::Ok();
}

}  // namespace gausshand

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

// A region's rectangle of the frame and the camera that sees only it (the principal
// point moved), so that a region is segmented at the cost of its size, not the frame's.
// The margin keeps the region's pixels away from the rectangle's edges where those are not
// the frame's, and the rectangle starts on even pixels (the segmenter scores every 2nd
// pixel), so that segmenting the crop gives what segmenting the frame would.
struct Crop {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  Camera camera;
};

constexpr int kCropMarginPx = 8;

Crop MakeCrop(const Camera& camera, int x_begin, int y_begin, int x_end, int y_end) {
  Crop c;
  c.x0 = std::max(0, x_begin - kCropMarginPx) & ~1;
  c.y0 = std::max(0, y_begin - kCropMarginPx) & ~1;
  c.width = std::min(camera.width, x_end + kCropMarginPx) - c.x0;
  c.height = std::min(camera.height, y_end + kCropMarginPx) - c.y0;
  c.camera = camera;
  c.camera.width = c.width;
  c.camera.height = c.height;
  c.camera.cx -= c.x0;
  c.camera.cy -= c.y0;
  return c;
}

// `image` (crop-sized) into a frame-sized one at the crop's place, zero elsewhere.
void Uncrop(const Crop& c, int frame_w, int frame_h, Image<uint8_t>* image) {
  if (image->empty()) return;
  Image<uint8_t> full(frame_w, frame_h, 0);
  for (int y = 0; y < c.height; ++y)
    std::copy_n(image->data.begin() + static_cast<long>(y) * c.width, c.width,
                full.data.begin() + static_cast<long>(y + c.y0) * frame_w + c.x0);
  *image = std::move(full);
}

// A segmentation of a crop in the frame's pixels.
void Uncrop(const Crop& c, int frame_w, int frame_h, HandSegmentation* s) {
  Uncrop(c, frame_w, frame_h, &s->mask);
  Uncrop(c, frame_w, frame_h, &s->region_mask);
  if (s->found) s->x_begin += c.x0, s->x_end += c.x0, s->y_begin += c.y0, s->y_end += c.y0;
  for (HandCandidate& k : s->candidates) k.x_begin += c.x0, k.x_end += c.x0, k.y_begin += c.y0, k.y_end += c.y0;
}

// Open-addressing hash of voxel keys to cell indices (the fine step's grid).
class VoxelIndex {
 public:
  void Clear(size_t cells) {
    size_t n = 16;
    while (n < 2 * cells) n *= 2;
    keys_.assign(n, kEmpty);
    values_.resize(n);
  }
  void Insert(uint64_t key, int value) {
    size_t i = Slot(key);
    while (keys_[i] != kEmpty) i = (i + 1) & (keys_.size() - 1);
    keys_[i] = key;
    values_[i] = value;
  }
  int Find(uint64_t key) const {
    for (size_t i = Slot(key);; i = (i + 1) & (keys_.size() - 1)) {
      if (keys_[i] == key) return values_[i];
      if (keys_[i] == kEmpty) return -1;
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  size_t Slot(uint64_t key) const { return (key * 0x9E3779B97F4A7C15ull >> 20) & (keys_.size() - 1); }
  std::vector<uint64_t> keys_;
  std::vector<int> values_;
};

}  // namespace

struct HandFinder::Impl {
  PointCloud cloud;
  std::vector<int> point_pixel;   // pixel index of each sampled point
  std::vector<int> point_label;   // fine cluster of each point (-1 noise)
  std::vector<std::pair<uint32_t, float>> neighbours;
  // The fine step's voxel grid: points sorted by voxel, each voxel's first point.
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  std::vector<uint32_t> cell_start;
  std::vector<uint64_t> cell_key;
  VoxelIndex voxels;
  std::vector<Eigen::Vector3f> sorted_points;  // in voxel order
  std::vector<int> neighbour_cells;  // per voxel: -1 - voxel, then its neighbour voxels "after" it
  std::vector<int> neighbour_count, root, neighbour_label;  // per point in voxel order
  std::vector<std::pair<uint32_t, uint32_t>> pairs;  // points (voxel order) within the radius
  std::vector<uint32_t> order_of_sample;  // voxel-order index of each point
  std::vector<int> sample_of_cell;   // sampled point index at each stride cell's corner, -1 none
  std::vector<uint8_t> cell_labelled;  // a stride cell with a clustered point at one of its corners
  HandSegmenter segmenter;
  DepthImage region_depth;  // one region's pixels, 0 elsewhere
  DepthImage half_depth;    // one half of a split region
  DepthImage region_planes;  // removed_by_planes in the region's crop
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
  // DBSCAN over a voxel grid of the radius's size: a point's neighbours within the radius
  // are in its voxel and the 26 around it, so each pair of nearby voxels is compared once.
  // Core points (at least fine_min_points neighbours, itself included) within the radius
  // of one another form a cluster (union-find); a border point joins the cluster of its
  // first core neighbour; the rest is noise.
  const size_t n = cloud.points.size();
  point_label.assign(n, -1);
  if (n == 0) return 0;
  const float r = static_cast<float>(options.fine_radius_m), r2 = r * r;
  Eigen::Vector3f lo = cloud.points[0];
  for (const Eigen::Vector3f& q : cloud.points) lo = lo.cwiseMin(q);
  constexpr uint64_t kSide = 1 << 20;  // voxels per axis in a key (20 km at 2 cm)
  auto voxel_of = [&](const Eigen::Vector3f& q) {
    const Eigen::Vector3f v = (q - lo) / r;
    return Eigen::Vector3i(static_cast<int>(v.x()), static_cast<int>(v.y()), static_cast<int>(v.z()));
  };
  auto key_of = [&](const Eigen::Vector3i& v) {
    return (static_cast<uint64_t>(v.z()) * kSide + static_cast<uint64_t>(v.y())) * kSide + static_cast<uint64_t>(v.x());
  };
  keyed.resize(n);
  for (size_t i = 0; i < n; ++i) keyed[i] = {key_of(voxel_of(cloud.points[i])), static_cast<uint32_t>(i)};
  std::sort(keyed.begin(), keyed.end());
  cell_start.clear();
  cell_key.clear();
  for (size_t i = 0; i < n; ++i)
    if (i == 0 || keyed[i].first != keyed[i - 1].first) cell_start.push_back(static_cast<uint32_t>(i)), cell_key.push_back(keyed[i].first);
  cell_start.push_back(static_cast<uint32_t>(n));
  const int cells = static_cast<int>(cell_key.size());
  voxels.Clear(cells);
  for (int c = 0; c < cells; ++c) voxels.Insert(cell_key[c], c);
  // Points in voxel order, for the pair loops below.
  sorted_points.resize(n);
  for (size_t i = 0; i < n; ++i) sorted_points[i] = cloud.points[keyed[i].second];
  // Each voxel with itself and with the 13 neighbours "after" it: every pair once. The
  // pairs within the radius give the neighbour counts (core points); then the core pairs
  // are joined and the border points given a core neighbour's cluster.
  neighbour_cells.clear();
  for (int c = 0; c < cells; ++c) {
    const Eigen::Vector3i v = voxel_of(sorted_points[cell_start[c]]);
    neighbour_cells.push_back(-1 - c);  // a voxel's list starts with -1 - itself
    for (int dz = 0; dz <= 1; ++dz)
      for (int dy = dz == 0 ? 0 : -1; dy <= 1; ++dy)
        for (int dx = (dz == 0 && dy == 0) ? 1 : -1; dx <= 1; ++dx) {
          const Eigen::Vector3i u = v + Eigen::Vector3i(dx, dy, dz);
          if (u.minCoeff() < 0) continue;
          const int d = voxels.Find(key_of(u));
          if (d >= 0) neighbour_cells.push_back(d);
        }
  }
  auto close = [&](uint32_t a, uint32_t b) {
    const Eigen::Vector3f& p = sorted_points[a];
    const Eigen::Vector3f& q = sorted_points[b];
    const float dx = p.x() - q.x(), dy = p.y() - q.y(), dz = p.z() - q.z();
    return dx * dx + dy * dy + dz * dz < r2;
  };
  // Calls visit(a, b) for every pair of points (sorted order) in a voxel and its neighbours.
  auto for_pairs = [&](auto&& visit) {
    int c = -1;
    for (int e : neighbour_cells) {
      if (e < 0) {
        c = -1 - e;
        for (uint32_t a = cell_start[c]; a < cell_start[c + 1]; ++a)
          for (uint32_t b = a + 1; b < cell_start[c + 1]; ++b) visit(a, b);
        continue;
      }
      for (uint32_t a = cell_start[c]; a < cell_start[c + 1]; ++a)
        for (uint32_t b = cell_start[e]; b < cell_start[e + 1]; ++b) visit(a, b);
    }
  };
  neighbour_count.assign(n, 1);
  pairs.clear();
  for_pairs([&](uint32_t a, uint32_t b) {
    if (!close(a, b)) return;
    ++neighbour_count[a], ++neighbour_count[b];
    pairs.push_back({a, b});
  });
  // Core points joined; clusters numbered in the order of their first point (as points
  // were sampled), as a flood fill from each unvisited core point in that order numbers them.
  root.resize(n);
  std::iota(root.begin(), root.end(), 0);
  const auto core = [&](uint32_t a) { return neighbour_count[a] >= options.fine_min_points; };
  std::vector<int>& sorted_label = neighbour_label;
  sorted_label.assign(n, -1);
  for (const auto& [a, b] : pairs) {
    if (!core(a) || !core(b)) continue;
    // The root of a set is its point of lowest sample index.
    const int ra = FindRoot(&root, static_cast<int>(a)), rb = FindRoot(&root, static_cast<int>(b));
    if (ra == rb) continue;
    if (keyed[ra].second < keyed[rb].second) root[rb] = ra;
    else root[ra] = rb;
  }
  int clusters = 0;
  // In sample order: the first core point of each set numbers it.
  order_of_sample.assign(n, 0);
  for (size_t a = 0; a < n; ++a) order_of_sample[keyed[a].second] = static_cast<uint32_t>(a);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t a = order_of_sample[i];
    if (!core(a)) continue;
    const int ra = FindRoot(&root, static_cast<int>(a));
    if (sorted_label[ra] < 0) sorted_label[ra] = clusters++;
    sorted_label[a] = sorted_label[ra];
  }
  for (const auto& [a, b] : pairs) {
    if (core(a) == core(b)) continue;
    const uint32_t border = core(a) ? b : a, c = core(a) ? a : b;
    if (sorted_label[border] < 0) sorted_label[border] = sorted_label[c];
  }
  for (size_t a = 0; a < n; ++a) point_label[keyed[a].second] = sorted_label[a];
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
  const int gw = (w + s - 1) / s, gh = (h + s - 1) / s;  // stride cells (and sampled corners)
  m.sample_of_cell.assign(static_cast<size_t>(gw) * gh, -1);
  for (int y = 0; y < h; y += s)
    for (int x = 0; x < w; x += s) {
      const int p = y * w + x;
      const float z = depth.data[p];
      if (!(z >= so.min_depth_m && z <= so.max_depth_m)) continue;
      m.sample_of_cell[(y / s) * gw + x / s] = static_cast<int>(m.cloud.points.size());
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
  // Only the cells with a clustered corner can give their pixels a cluster (row by row,
  // as every pixel would be visited).
  auto clustered = [&](int gx, int gy) {
    if (gx >= gw || gy >= gh) return false;
    const int sp = m.sample_of_cell[gy * gw + gx];
    return sp >= 0 && m.point_label[sp] >= 0;
  };
  m.cell_labelled.assign(static_cast<size_t>(gw) * gh, 0);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx)
      m.cell_labelled[gy * gw + gx] =
          clustered(gx, gy) || clustered(gx + 1, gy) || clustered(gx, gy + 1) || clustered(gx + 1, gy + 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!m.cell_labelled[(y / s) * gw + x / s]) {
        x += s - 1 - x % s;  // the rest of this cell's row
        continue;
      }
      const int p = y * w + x;
      const float z = depth.data[p];
      if (!(z >= so.min_depth_m && z <= so.max_depth_m)) continue;
      const int x0 = x - x % s, y0 = y - y % s;
      int label = -1;
      for (int k = 0; k < 4 && label < 0; ++k) {
        const int sx = x0 + (k & 1) * s, sy = y0 + (k >> 1) * s;
        if (sx >= w || sy >= h) continue;
        const int sp = m.sample_of_cell[(sy / s) * gw + sx / s];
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
  for (int c = 0; c < coarse; ++c)
    for (int p : cluster_pixels[c]) out->cluster_labels.data[p] = static_cast<int16_t>(new_index[c]);

  // Each candidate, in its crop: segment, take the hand out with its band, search the rest again.
  std::vector<FoundHand> found;
  for (int c : order) {
    out->clusters.push_back(clusters[c]);
    const int ci = static_cast<int>(out->clusters.size()) - 1;
    const Crop crop = MakeCrop(camera, clusters[c].x_begin, clusters[c].y_begin, clusters[c].x_end, clusters[c].y_end);
    const int cw = crop.width, ch = crop.height;
    Clear(cw, ch, &m.region_depth);
    for (int p : cluster_pixels[c]) m.region_depth.data[(p / w - crop.y0) * cw + p % w - crop.x0] = depth.data[p];
    const DepthImage* planes = nullptr;
    if (removed_by_planes != nullptr) {
      Clear(cw, ch, &m.region_planes);
      for (int y = 0; y < ch; ++y)
        std::copy_n(removed_by_planes->data.begin() + static_cast<long>(y + crop.y0) * w + crop.x0, cw,
                    m.region_planes.data.begin() + static_cast<long>(y) * cw);
      planes = &m.region_planes;
    }
    const size_t first_found = found.size();
    double remaining_area = clusters[c].area_m2;
    Eigen::Vector3d centre = clusters[c].centroid_m;
    for (int attempt = 0; attempt < options.max_hands && remaining_area >= options.min_cluster_area_m2; ++attempt) {
      FoundHand hand;
      hand.cluster = ci;
      GH_RETURN_IF_ERROR(
          m.SegmentRegion(m.region_depth, crop.camera, options, hints, centre, planes, &hand.segmentation));
      // The region the segmenter looked at: the chosen (or best) candidate's band.
      const Image<uint8_t>& band = hand.segmentation.region_mask;
      m.region_pixels.clear();
      double band_area = 0.0;
      if (!band.empty())
        for (int p = 0; p < cw * ch; ++p)
          if (band.data[p] && m.region_depth.data[p] > 0)
            m.region_pixels.push_back(p), band_area += PixelArea(camera, m.region_depth.data[p]);
      if (options.split_touching && band_area >= options.split_min_area_m2) {
        FoundHand second;
        second.cluster = ci;
        const double single = hand.segmentation.found ? hand.segmentation.hand_score
                                                       : -std::numeric_limits<double>::infinity();
        HandSegmentation first_half;
        if (m.TrySplit(m.region_depth, crop.camera, options, hints, m.region_pixels, single, planes, &first_half,
                       &second.segmentation)) {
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
      for (int p : cluster_pixels[c]) {
        const int x = p % w, y = p / w;
        const float z = m.region_depth.data[(y - crop.y0) * cw + x - crop.x0];
        if (z > 0) sum += BackProject(camera, x, y, z), ++count;
      }
      if (count == 0) break;
      centre = sum / count;
    }
    for (size_t k = first_found; k < found.size(); ++k) Uncrop(crop, w, h, &found[k].segmentation);
  }
  std::stable_sort(found.begin(), found.end(), [](const FoundHand& a, const FoundHand& b) {
    return a.segmentation.hand_score > b.segmentation.hand_score;
  });
  if (static_cast<int>(found.size()) > options.max_hands) found.resize(options.max_hands);
  out->hands = std::move(found);
  return Status::Ok();
}

}  // namespace gausshand

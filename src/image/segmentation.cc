#include "gausshand/image/segmentation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace gausshand {

bool SegmentationOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    return Invalid(error, std::string("segmentation options: ") + m);
  };
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) return fail("need 0 < min_depth_m < max_depth_m");
  if (!(band_m > 0 && band_m < 1.0)) return fail("band_m must be in (0, 1) m");
  if (!(jump_m > 0)) return fail("jump_m must be positive");
  if (min_blob_pixels < 1) return fail("min_blob_pixels must be >= 1");
  if (!(near_quantile >= 0 && near_quantile < 0.5)) return fail("near_quantile must be in [0, 0.5)");
  if (!(wrist_margin_m >= 0 && wrist_margin_m < 0.2)) return fail("wrist_margin_m must be in [0, 0.2) m");
  if (!(max_hand_extent_m > 0.05 && max_hand_extent_m < 1.0))
    return fail("max_hand_extent_m must be in (0.05, 1) m");
  if (!evidence.IsValid(error)) return false;
  if (!std::isfinite(min_hand_score)) return fail("min_hand_score must be finite");
  if (!(max_fragment_fraction > 0 && max_fragment_fraction <= 1)) return fail("max_fragment_fraction must be in (0, 1]");
  if (!(max_fragment_depth_m > 0)) return fail("max_fragment_depth_m must be positive");
  if (!(hint_radius_m > 0)) return fail("hint_radius_m must be positive");
  if (!(max_candidate_area_m2 > 0)) return fail("max_candidate_area_m2 must be positive");
  if (!(std::abs(hint_centre_offset_m) < 0.3)) return fail("hint_centre_offset_m must be within 0.3 m");
  return true;
}

namespace {

// Errors for a depth image that does not match the camera or the removed-plane image.
Status CheckSegmentationInput(const DepthImage& depth, const Camera& camera, const DepthImage* removed_by_planes) {
  if (depth.width != camera.width || depth.height != camera.height ||
      depth.data.size() != static_cast<size_t>(depth.width) * depth.height || depth.empty())
    return Status::Error("segmentation: depth image " + std::to_string(depth.width) + "x" +
                         std::to_string(depth.height) + " does not match camera '" + camera.name + "'");
  if (removed_by_planes != nullptr &&
      (removed_by_planes->width != depth.width || removed_by_planes->height != depth.height ||
       removed_by_planes->data.size() != depth.data.size()))
    return Status::Error("segmentation: the removed-plane image is " + std::to_string(removed_by_planes->width) +
                         "x" + std::to_string(removed_by_planes->height) + ", the depth image " +
                         std::to_string(depth.width) + "x" + std::to_string(depth.height));
  return Status::Ok();
}

// Sets `mask` to a w x h image of zeros, reusing its buffer.
void ClearMask(int w, int h, Image<uint8_t>* mask) {
  if (mask->width != w || mask->height != h) *mask = Image<uint8_t>(w, h, 0);
  else std::fill(mask->data.begin(), mask->data.end(), 0);
}

}  // namespace

Status HandSegmenter::Segment(const DepthImage& depth, const Camera& camera,
                              const SegmentationOptions& options, const WristHint* wrist_hint,
                              HandSegmentation* out, const PixelWindow* window,
                              const DepthImage* removed_by_planes) {
  GH_CHECK(out != nullptr, "segmentation output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  GH_RETURN_IF_ERROR(CheckSegmentationInput(depth, camera, removed_by_planes));
  const int w = depth.width, h = depth.height, n = w * h;
  out->found = false;
  out->message.clear();
  out->forearm_cut = false;
  ClearMask(w, h, &out->mask);
  out->pixel_count = 0;

  LabelComponents(depth, camera, options, window);
  SelectCandidates(depth, options);
  if (candidate_order_.empty() && window != nullptr) {
    return Segment(depth, camera, options, wrist_hint, out, nullptr, removed_by_planes);  // retry on the whole frame
  }
  out->candidates.clear();
  out->hand_score = 0.0;
  if (candidate_order_.empty()) {
    out->message = "no blob of at least " + std::to_string(options.min_blob_pixels) +
                   " valid pixels within [" + std::to_string(options.min_depth_m) + ", " +
                   std::to_string(options.max_depth_m) + "] m";
    return Status::Ok();
  }
  // Scoring looks at every 2nd pixel in x and y (the evidence is in metres); the chosen
  // candidate is then built again from all its pixels.
  const int step = options.score_candidates ? 2 : 1;
  if (step > 1 && even_pixel_.size() != static_cast<size_t>(n)) {
    even_pixel_.assign(n, 0);
    for (int y = 0; y < h; y += 2)
      for (int x = 0; x < w; x += 2) even_pixel_[static_cast<size_t>(y) * w + x] = 1;
  }
  double best_score = -std::numeric_limits<double>::infinity();
  bool best_cut = false;
  int best_component = -1;
  const int best = ChooseCandidate(depth, camera, options, wrist_hint, step, removed_by_planes, out, &best_score,
                                   &best_cut, &best_component);
  if (best < 0 || (options.score_candidates && best_score < options.min_hand_score)) {
    if (window != nullptr) return Segment(depth, camera, options, wrist_hint, out, nullptr, removed_by_planes);
    out->hand_score = best >= 0 ? best_score : 0.0;
    out->message = best < 0 ? std::string("no candidate left after the forearm cut")
                            : "no candidate looks like a hand (best " + out->candidates[best].evidence.Describe() +
                                  "; needs " + std::to_string(options.min_hand_score) + ")";
    return Status::Ok();
  }
  if (step > 1) {
    bool too_big = false;
    best_cut = BuildCandidate(depth, camera, options, wrist_hint, best_component, candidate_near_[best_component], 1,
                              &too_big);
    best_pixels_.swap(kept_pixels_);
    best_region_pixels_.swap(mask_pixels_);
  }
  out->candidates[best].chosen = true;
  out->hand_score = options.score_candidates ? best_score : 0.0;
  out->near_depth_m = out->candidates[best].near_depth_m;
  out->forearm_cut = best_cut;
  WriteHand(depth, camera, options, out);
  return Status::Ok();
}

void HandSegmenter::LabelComponents(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                                    const PixelWindow* window) {
  const int w = depth.width, h = depth.height, n = w * h;
  const float zlo = static_cast<float>(options.min_depth_m), zhi = static_cast<float>(options.max_depth_m);
  const float jump = static_cast<float>(options.jump_m);
  labels_.assign(n, -1);
  component_size_.clear();
  component_min_.clear();
  component_centroid_.clear();
  component_box_.clear();
  component_begin_.clear();
  order_.clear();
  stack_.reserve(n);
  order_.reserve(n);
  int wx0 = 0, wy0 = 0, wx1 = w, wy1 = h;
  if (window != nullptr) {
    wx0 = std::clamp(window->x_begin, 0, w);
    wy0 = std::clamp(window->y_begin, 0, h);
    wx1 = std::clamp(window->x_end, wx0, w);
    wy1 = std::clamp(window->y_end, wy0, h);
  }
  for (int start_y = wy0; start_y < wy1; ++start_y)
  for (int start = start_y * w + wx0; start < start_y * w + wx1; ++start) {
    const float z0 = depth.data[start];
    if (labels_[start] != -1 || !(z0 >= zlo && z0 <= zhi)) continue;
    const int label = static_cast<int>(component_size_.size());
    component_begin_.push_back(static_cast<int>(order_.size()));
    float zmin = z0;
    std::array<int, 4> box = {w, h, -1, -1};  // x0, y0, x1, y1 (inclusive)
    double sx = 0, sy = 0, sz = 0;
    stack_.clear();
    stack_.push_back(start);
    labels_[start] = label;
    while (!stack_.empty()) {
      const int p = stack_.back();
      stack_.pop_back();
      order_.push_back(p);
      const float zp = depth.data[p];
      zmin = std::min(zmin, zp);
      const int y = p / w, x = p - y * w;
      box = {std::min(box[0], x), std::min(box[1], y), std::max(box[2], x), std::max(box[3], y)};
      sx += x;
      sy += y;
      sz += zp;
      const int nbr[4] = {x > wx0 ? p - 1 : -1, x + 1 < wx1 ? p + 1 : -1, y > wy0 ? p - w : -1,
                          y + 1 < wy1 ? p + w : -1};
      for (int q : nbr) {
        if (q < 0 || labels_[q] != -1) continue;
        const float zq = depth.data[q];
        if (!(zq >= zlo && zq <= zhi) || std::abs(zq - zp) > jump) continue;
        labels_[q] = label;
        stack_.push_back(q);
      }
    }
    const int size = static_cast<int>(order_.size()) - component_begin_.back();
    component_size_.push_back(size);
    component_min_.push_back(zmin);
    component_centroid_.push_back(camera.Unproject(sx / size, sy / size, sz / size));
    component_box_.push_back(box);
  }
  component_begin_.push_back(static_cast<int>(order_.size()));
}

void HandSegmenter::SelectCandidates(const DepthImage& depth, const SegmentationOptions& options) {
  candidate_order_.clear();
  candidate_near_.assign(component_size_.size(), 0.0f);
  // Robust nearest depth of component c; big blobs (walls, bodies) from a subsample.
  auto robust_near = [&](int c) {
    const int size = component_size_[c];
    const int stride = size > 4096 ? size / 2048 : 1;
    scratch_.clear();
    for (int i = component_begin_[c]; i < component_begin_[c + 1]; i += stride) scratch_.push_back(depth.data[order_[i]]);
    const size_t k = static_cast<size_t>(options.near_quantile * (scratch_.size() - 1));
    std::nth_element(scratch_.begin(), scratch_.begin() + k, scratch_.end());
    return scratch_[k];
  };
  if (options.score_candidates) {
    for (int c = 0; c < static_cast<int>(component_size_.size()); ++c) {
      if (component_size_[c] < options.min_blob_pixels) continue;
      candidate_near_[c] = robust_near(c);
      candidate_order_.push_back(c);
    }
  } else {
    // The nearest sizeable blob only (robust min >= plain min: farther blobs are skipped).
    int best = -1;
    for (int c = 0; c < static_cast<int>(component_size_.size()); ++c) {
      if (component_size_[c] < options.min_blob_pixels) continue;
      if (best >= 0 && component_min_[c] >= candidate_near_[best]) continue;
      candidate_near_[c] = robust_near(c);
      if (best < 0 || candidate_near_[c] < candidate_near_[best]) best = c;
    }
    if (best >= 0) candidate_order_.push_back(best);
  }
  std::stable_sort(candidate_order_.begin(), candidate_order_.end(),
                   [&](int a, int b) { return candidate_near_[a] < candidate_near_[b]; });
}

int HandSegmenter::ChooseCandidate(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                                   const WristHint* wrist_hint, int step, const DepthImage* removed_by_planes,
                                   HandSegmentation* out, double* best_score, bool* best_cut, int* best_component) {
  Eigen::Vector3d expected_centre = Eigen::Vector3d::Zero();
  if (wrist_hint != nullptr)
    expected_centre = wrist_hint->hand_centre_m ? *wrist_hint->hand_centre_m
                                                : wrist_hint->wrist_m + options.hint_centre_offset_m *
                                                                            wrist_hint->direction.normalized();
  int best = -1;
  for (int c : candidate_order_) {
    bool too_big = false;
    const bool cut = BuildCandidate(depth, camera, options, wrist_hint, c, candidate_near_[c], step, &too_big);
    if (kept_pixels_.empty()) continue;
    HandCandidate candidate;
    candidate.near_depth_m = candidate_near_[c];
    if (too_big) {
      candidate.evidence.pixel_count = static_cast<int>(kept_pixels_.size()) * step * step;
      candidate.evidence.area_m2 = band_area_m2_;
      candidate.evidence.score = -std::numeric_limits<double>::infinity();
    } else if (options.score_candidates) {
      const int removed = static_cast<int>(mask_pixels_.size() - kept_pixels_.size());
      meter_.Measure(depth, camera, kept_pixels_, step, removed, wrist_hint ? &expected_centre : nullptr,
                     options.evidence, &candidate.evidence, removed_by_planes);
    }
    SetCandidateBox(depth.width, depth.height, too_big, &candidate);
    const double score = candidate.evidence.score;
    const bool better = options.score_candidates ? (best < 0 || score > *best_score) : best < 0;
    out->candidates.push_back(candidate);
    if (better) {
      best = static_cast<int>(out->candidates.size()) - 1;
      *best_score = score;
      *best_cut = cut;
      *best_component = c;
      best_pixels_.swap(kept_pixels_);
      best_region_pixels_.swap(mask_pixels_);
    }
    if (!options.score_candidates) break;
  }
  return best;
}

void HandSegmenter::SetCandidateBox(int w, int h, bool too_big, HandCandidate* candidate) const {
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  if (too_big) {  // the box of its blobs (many pixels)
    for (size_t k = 0; k < keep_.size(); ++k) {
      if (!keep_[k]) continue;
      x0 = std::min(x0, component_box_[k][0]);
      y0 = std::min(y0, component_box_[k][1]);
      x1 = std::max(x1, component_box_[k][2]);
      y1 = std::max(y1, component_box_[k][3]);
    }
  } else {
    for (int p : kept_pixels_) {
      const int y = p / w, x = p - y * w;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  candidate->x_begin = x0;
  candidate->y_begin = y0;
  candidate->x_end = x1 + 1;
  candidate->y_end = y1 + 1;
}

void HandSegmenter::WriteHand(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                              HandSegmentation* out) const {
  const int w = depth.width, h = depth.height;
  ClearMask(w, h, &out->region_mask);
  for (int p : best_region_pixels_) out->region_mask.data[p] = 1;
  // Bounding box, count and centroid of the hand.
  int x0 = w, y0 = h, x1 = -1, y1 = -1;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int p : best_pixels_) {
    out->mask.data[p] = 1;
    const int x = p % w, y = p / w;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    sum += camera.Unproject(x, y, depth.data[p]);
  }
  const int count = static_cast<int>(best_pixels_.size());
  out->pixel_count = count;
  if (count < std::max(1, options.min_blob_pixels / 4)) {
    std::fill(out->mask.data.begin(), out->mask.data.end(), 0);
    out->message = "hand blob has only " + std::to_string(count) + " pixels after the forearm cut";
    return;
  }
  out->x_begin = x0;
  out->y_begin = y0;
  out->x_end = x1 + 1;
  out->y_end = y1 + 1;
  out->centroid_m = sum / count;
  out->found = true;
}

bool HandSegmenter::BuildCandidate(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                                   const WristHint* wrist_hint, int best, float best_near, int step, bool* too_big) {
  *too_big = false;
  const int w = depth.width;
  const float zfar = best_near + static_cast<float>(options.band_m);
  // Fragments of the hand separated by depth jumps or missing data (e.g. a finger in
  // front of the palm): smaller components within the band and a hand length of the blob.
  keep_.assign(component_size_.size(), 0);
  keep_[best] = 1;
  const double max_fragment = options.max_fragment_fraction * component_size_[best];
  for (int c = 0; c < static_cast<int>(component_size_.size()); ++c) {
    if (c == best || component_size_[c] < options.min_fragment_pixels || component_size_[c] > max_fragment) continue;
    if (component_min_[c] > zfar || component_min_[c] < best_near - options.jump_m) continue;
    if (options.score_candidates && component_min_[c] > best_near + options.max_fragment_depth_m) continue;
    if ((component_centroid_[c] - component_centroid_[best]).norm() > options.max_hand_extent_m) continue;
    keep_[c] = 1;
  }
  // The candidate's pixels, with their 3D points.
  mask_pixels_.clear();
  double area_m2 = 0.0;
  for (int c = 0; c < static_cast<int>(component_size_.size()); ++c) {
    if (!keep_[c]) continue;
    for (int i = component_begin_[c]; i < component_begin_[c + 1]; ++i) {
      const int p = order_[i];
      const float z = depth.data[p];
      if (z > zfar) continue;
      if (step > 1 && !even_pixel_[p]) continue;
      mask_pixels_.push_back(p);
      area_m2 += z * z;
    }
  }
  area_m2 *= step * step / (camera.fx * camera.fy);
  band_area_m2_ = area_m2;
  if (options.score_candidates && area_m2 > options.max_candidate_area_m2) {
    // Far too big for a hand and its forearm (a wall, a table, a body): not cut or
    // measured; the caller records it as outside the limits.
    kept_pixels_ = mask_pixels_;
    *too_big = true;
    return false;
  }
  mask_points_.resize(mask_pixels_.size());
  for (size_t i = 0; i < mask_pixels_.size(); ++i) {
    const int p = mask_pixels_[i];
    mask_points_[i] = camera.Unproject(p % w, p / w, depth.data[p]);
  }
  cut_keep_.assign(mask_pixels_.size(), 1);
  bool cut = false;
  if (options.cut_forearm) {
    cut = CutForearm(depth, options, wrist_hint);
    if (cut && wrist_hint != nullptr) {
      // The hint belongs to one hand: a candidate whose cut part is far from the hinted
      // wrist is cut by its own principal axis instead.
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (size_t i = 0; i < mask_pixels_.size(); ++i)
        if (cut_keep_[i]) {
          sum += mask_points_[i];
          ++n;
        }
      if (n == 0 || (sum / n - wrist_hint->wrist_m).norm() > options.hint_radius_m) {
        cut_keep_.assign(mask_pixels_.size(), 1);
        cut = CutForearm(depth, options, nullptr);
      }
    }
  }
  kept_pixels_.clear();
  for (size_t i = 0; i < mask_pixels_.size(); ++i)
    if (cut_keep_[i]) kept_pixels_.push_back(mask_pixels_[i]);
  return cut;
}

bool HandSegmenter::CutForearm(const DepthImage& depth, const SegmentationOptions& options,
                               const WristHint* wrist_hint) {
  const int w = depth.width, h = depth.height;
  const size_t m = mask_pixels_.size();
  if (wrist_hint != nullptr) {
    const Eigen::Vector3d dir = wrist_hint->direction.normalized();
    for (size_t i = 0; i < m; ++i)
      if ((mask_points_[i] - wrist_hint->wrist_m).dot(dir) < -options.wrist_margin_m) cut_keep_[i] = 0;
    return true;
  }
  // Principal axis of the blob (every other pixel is enough).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  int count = 0;
  for (size_t i = 0; i < m; i += 2) {
    const Eigen::Vector3d& x = mask_points_[i];
    mean += x;
    second += x * x.transpose();
    ++count;
  }
  if (count <= 10) return false;
  mean /= count;
  const Eigen::Matrix3d cov = second / count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);
  scratch_.resize(m);  // position of each mask point along the axis
  double tmin = 1e9, tmax = -1e9;
  for (size_t i = 0; i < m; ++i) {
    const double t = (mask_points_[i] - mean).dot(axis);
    scratch_[i] = static_cast<float>(t);
    tmin = std::min(tmin, t);
    tmax = std::max(tmax, t);
  }
  if (tmax - tmin <= options.max_hand_extent_m) return false;
  // The forearm end is the one touching the image border (else the farther one).
  int border_lo = 0, border_hi = 0;
  double z_lo = 0, z_hi = 0;
  int n_lo = 0, n_hi = 0;
  const double end_band = 0.03;
  for (size_t i = 0; i < m; ++i) {
    const int p = mask_pixels_[i];
    const int x = p % w, y = p / w;
    const bool border = x < 2 || y < 2 || x >= w - 2 || y >= h - 2;
    const double t = scratch_[i];
    if (t < tmin + end_band) {
      border_lo += border;
      z_lo += depth.data[p];
      ++n_lo;
    } else if (t > tmax - end_band) {
      border_hi += border;
      z_hi += depth.data[p];
      ++n_hi;
    }
  }
  bool hand_at_lo;
  if (border_lo != border_hi) hand_at_lo = border_lo < border_hi;
  else hand_at_lo = z_lo / std::max(1, n_lo) < z_hi / std::max(1, n_hi);
  for (size_t i = 0; i < m; ++i) {
    const double t = scratch_[i];
    const bool keep = hand_at_lo ? t <= tmin + options.max_hand_extent_m : t >= tmax - options.max_hand_extent_m;
    if (!keep) cut_keep_[i] = 0;
  }
  return true;
}

Status SegmentHand(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                   const WristHint* wrist_hint, HandSegmentation* out) {
  HandSegmenter segmenter;
  return segmenter.Segment(depth, camera, options, wrist_hint, out);
}

}  // namespace gausshand

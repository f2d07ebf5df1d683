// Hand segmentation from a depth image: the first stage of tracking (docs/design.md, "One frame").
// Candidate regions are the sizeable connected blobs of valid depth: pixels are connected
// when neighbouring depths differ by less than a jump threshold, and a blob with at least
// min_blob_pixels pixels is a candidate. Each candidate is cut to a depth band
// [z_near, z_near + band] behind its robust nearest point; smaller fragments within the
// band and a hand length of it (fingers separated by depth jumps) join it. Its forearm is
// then cut at the wrist: with a wrist hint (the previous pose's wrist and hand direction)
// every pixel more than a margin behind the wrist plane is dropped; without one (or for a
// candidate far from the hinted wrist), the blob's 3D principal axis is used and only the
// part within a hand length of the end away from the image border (the hand end) is kept.
//
// Every candidate is then scored as a hand (image/hand_evidence.h: size in metres, palm
// radius, fingers, forearm, image border, continuity with the hinted hand) and the best
// one is the hand, not the nearest; when no candidate scores min_hand_score or more there
// is no hand (docs/hand_finding.md). score_candidates = false restores the nearest blob.
//
// Output is a binary mask with its bounding box; the quadtree (image/quadtree.h) turns it
// into 2D Gaussians. Cost is O(pixels) with buffers kept in a HandSegmenter across frames.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/hand_evidence.h"
#include "gausshand/image/image.h"

namespace gausshand {

struct SegmentationOptions {
  double min_depth_m = 0.1;   // depths outside [min, max] are ignored
  double max_depth_m = 2.0;
  double band_m = 0.18;       // depth band kept behind the blob's nearest point
  double jump_m = 0.03;       // neighbours closer in depth than this are connected
  int min_blob_pixels = 120;  // a "sizeable" blob (at 320x240; scale for other sizes)
  // Smaller components (at least this many pixels) within the band and within
  // max_hand_extent_m of the blob's centroid join it (fingers cut off by depth jumps).
  int min_fragment_pixels = 8;
  // Robust nearest depth: this fraction of the blob's pixels may lie in front of it.
  double near_quantile = 0.01;
  bool cut_forearm = true;
  // With a wrist hint: keep pixels up to this far behind the wrist plane (metres).
  double wrist_margin_m = 0.01;
  // Without a hint: keep pixels within this distance of the hand end along the principal
  // axis (metres, about a hand length).
  double max_hand_extent_m = 0.2;
  // Hand finding: score every candidate (HandEvidenceOptions) and keep the best one scoring
  // at least min_hand_score; false: the nearest candidate, never "no hand" (the behaviour
  // before hand finding).
  bool score_candidates = true;
  HandEvidenceOptions evidence;
  double min_hand_score = 0.75;  // chosen on tuning seeds 101-103 (docs/hand_finding.md)
  // A candidate whose depth band covers more than this (m^2, before the wrist cut) is
  // rejected unmeasured: a hand with its forearm is about 0.03 m^2, with the upper arm and
  // a shoulder in the band (a person close by) up to about 0.3; a wall or a table more.
  double max_candidate_area_m2 = 0.4;
  // A fragment joins a candidate only when it has at most this fraction of its pixels (1:
  // a hand split in two by its own fingers in front of the palm stays whole).
  double max_fragment_fraction = 1.0;
  // With scoring, a fragment's nearest point is at most this far behind the candidate's (a
  // hand 10 cm behind a cup is not part of the cup).
  double max_fragment_depth_m = 0.08;
  // With a wrist hint, the candidate whose wrist-cut centroid lies within this distance of
  // the hinted wrist is cut by the hint; the others by their principal axis (metres).
  double hint_radius_m = 0.2;
  // Without WristHint::hand_centre_m, the hand's expected centroid (continuity) is the
  // hinted wrist plus this distance along the hinted direction (metres).
  double hint_centre_offset_m = 0.07;

  bool IsValid(std::string* error) const;
};

// Where the wrist is expected (usually from the previous or predicted pose).
struct WristHint {
  Eigen::Vector3d wrist_m = Eigen::Vector3d::Zero();         // camera frame
  Eigen::Vector3d direction = Eigen::Vector3d(0, -1, 0);     // unit, wrist -> fingers
  // Where the hand's centroid is expected (camera frame, e.g. the mean of the predicted
  // joints), for continuity; unset: hint_centre_offset_m along `direction` from the wrist.
  std::optional<Eigen::Vector3d> hand_centre_m;
};

// A pixel rectangle [begin, end) to search for the hand in (e.g. around the predicted
// hand); pixels outside it are ignored.
struct PixelWindow {
  int x_begin = 0, y_begin = 0, x_end = 0, y_end = 0;
};

// One candidate region and its hand score (for diagnostics and pictures).
struct HandCandidate {
  HandEvidence evidence;      // measured on the candidate after its wrist cut
  double near_depth_m = 0.0;  // robust nearest depth of its blob
  int x_begin = 0, y_begin = 0, x_end = 0, y_end = 0;  // bounding box after the cut
  bool chosen = false;        // the segmentation's hand
};

struct HandSegmentation {
  bool found = false;
  std::string message;        // why nothing was found (when !found)
  Image<uint8_t> mask;        // 1 = hand pixel, 0 = not; size of the depth image
  int x_begin = 0, y_begin = 0, x_end = 0, y_end = 0;  // bounding box [begin, end)
  int pixel_count = 0;
  double near_depth_m = 0.0;  // robust nearest depth of the blob
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  // mean 3D point of the mask
  bool forearm_cut = false;   // whether a forearm cut was applied
  // The chosen candidate before its wrist cut (band and fragments; 1 = in it), for
  // components that want the forearm too (the part classifier's region).
  Image<uint8_t> region_mask;
  double hand_score = 0.0;    // the chosen (or, when !found, the best) candidate's score
  std::vector<HandCandidate> candidates;  // every candidate scored (score_candidates)
};

// Segments the hand; keeps its work buffers between calls (one instance per thread).
class HandSegmenter {
 public:
  HandSegmenter() = default;

  // Segments `depth` (metres, 0 = invalid) seen by `camera`. `wrist_hint` may be null.
  // Errors only for bad input (size mismatch with the camera, invalid options); "no hand"
  // is not an error: out->found is false and out->message says why.
  // With a `window`, only pixels inside it are considered; when no blob is found there the
  // whole frame is searched. `removed_by_planes` (Frame::removed_by_planes: the depth of the
  // pixels plane removal set to no data, 0 elsewhere) or null: candidates cut along a
  // removed plane need fingers (HandEvidenceOptions::max_plane_contact).
  Status Segment(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                 const WristHint* wrist_hint, HandSegmentation* out,
                 const PixelWindow* window = nullptr, const DepthImage* removed_by_planes = nullptr);

 private:
  std::vector<int> labels_;
  std::vector<int> stack_;
  std::vector<float> scratch_;
  std::vector<int> order_;            // pixels in flood-fill order, components contiguous
  std::vector<int> component_begin_;  // offset of each component in order_
  std::vector<int> mask_pixels_;      // mask pixels and their 3D points (metres)
  std::vector<Eigen::Vector3d> mask_points_;
  std::vector<int> component_size_;
  std::vector<float> component_min_;
  std::vector<Eigen::Vector3d> component_centroid_;
  std::vector<std::array<int, 4>> component_box_;  // x0, y0, x1, y1 (inclusive)
  std::vector<uint8_t> keep_;
  std::vector<uint8_t> cut_keep_;       // per pre-cut pixel: kept by the wrist cut
  std::vector<int> kept_pixels_;        // the candidate after the cut
  std::vector<int> best_pixels_;        // the best candidate so far: after / before the cut
  std::vector<int> best_region_pixels_;
  std::vector<int> candidate_order_;
  std::vector<float> candidate_near_;
  HandEvidenceMeter meter_;
  double band_area_m2_ = 0.0;  // of the last candidate built
  std::vector<uint8_t> even_pixel_;  // 1 where x and y are even (for the image size seen last)

  // Builds candidate c (band, fragments, wrist cut) into mask_pixels_ (before the cut)
  // and kept_pixels_ (after), from the pixels whose x and y are multiples of `step`;
  // returns whether a cut was applied.
  // With scoring, a candidate whose band holds more than max_candidate_area_m2 is not cut
  // (*too_big, kept_pixels_ = mask_pixels_).
  bool BuildCandidate(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                      const WristHint* wrist_hint, int c, float near, int step, bool* too_big);
  bool CutForearm(const DepthImage& depth, const SegmentationOptions& options, const WristHint* wrist_hint);

  // Segment's steps, in order. Connected components of valid depth (4-neighbours, depth
  // jump below jump_m) inside the window (null: the whole image).
  void LabelComponents(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                       const PixelWindow* window);
  // The sizeable components with their robust nearest depth (candidate_near_), nearest
  // first in candidate_order_ (only the nearest without scoring).
  void SelectCandidates(const DepthImage& depth, const SegmentationOptions& options);
  // Builds and scores each candidate (appended to out->candidates), keeping the best in
  // best_pixels_ / best_region_pixels_ (nearest first, so ties go to the nearer one; without
  // scoring, the nearest). Returns its index in out->candidates, or -1.
  int ChooseCandidate(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                      const WristHint* wrist_hint, int step, const DepthImage* removed_by_planes,
                      HandSegmentation* out, double* best_score, bool* best_cut, int* best_component);
  // The pixel box of the candidate just built (of its blobs when too big).
  void SetCandidateBox(int w, int h, bool too_big, HandCandidate* candidate) const;
  // The chosen candidate's masks, box, count and centroid into *out (found unless too few
  // pixels are left).
  void WriteHand(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                 HandSegmentation* out) const;
};

// Convenience: one-shot segmentation with a temporary HandSegmenter.
Status SegmentHand(const DepthImage& depth, const Camera& camera, const SegmentationOptions& options,
                   const WristHint* wrist_hint, HandSegmentation* out);

}  // namespace gausshand

// The classical contour pipeline for one hand in one depth frame: the fast mode and the
// measured baseline of `gausshand track --method classic` (docs/two_hands.md, "Classical
// mode"). It follows the depth-camera gesture systems this project descends from (binarize,
// dilate, contour curvature, clustering; e.g. B. Hernandez, A. Flores, GRAPP 2014, 7.62 ms a
// frame), and gives a palm and fingertips, not a skeleton.
//
// Per frame (ContourHandDetector::Detect):
//  1. Binarization. Without a region: the depth slab [z_near, z_near + slab_m] behind the
//     robust nearest valid depth z_near (the depth nearer than which only near_pixels
//     pixels lie, from a 5 mm histogram of the depths in [min_depth_m, max_depth_m]). With a
//     region (a mask from hand finding, image/segmentation.h, e.g. one per hand): the
//     region's pixels with valid depth, z_near its robust nearest depth.
//  2. Dilation by dilate_px pixels (a 3x3 square, repeated), which closes the one-pixel
//     gaps that sensor noise leaves along finger edges; the largest outer contour is kept
//     and filled (holes closed, other blobs dropped).
//  3. Palm: the maximum of the Euclidean distance transform of the filled blob is the palm
//     centre, its value the palm radius r (the largest inscribed circle).
//  4. Wrist / forearm cut: the wrist direction w (unit, image) points from the palm centre
//     to the mean of the blob's pixels on the image border (the forearm leaves the image);
//     a blob that does not touch the border is taken to have its wrist below the palm
//     (w = +y, the hand upright as in the seed systems). Pixels with
//     (p - c) . w > wrist_cut_factor r are cut off and the outer contour is taken again.
//  5. k-curvature: contour point P_i is a fingertip candidate when the angle between
//     P_{i-k} - P_i and P_{i+k} - P_i is below max_tip_angle_rad, it is on the convex side
//     (the midpoint of P_{i-k} and P_{i+k} lies inside the blob; a valley between two
//     fingers has it outside), it sticks out (|P_i - c| > |P_{i-k} - c| and > |P_{i+k} - c|)
//     and |P_i - c| >= min_tip_distance_factor r. k is k_m metres
//     at z_near in pixels (k_m fx / z_near, at least 3).
//  6. Clustering along the contour: candidates that follow each other on the contour (gaps
//     of at most k / 2 points) are one finger; its tip is the candidate farthest from the
//     palm centre. At most max_fingers are kept (the farthest from the palm).
//  7. Naming: with the hand axis a = -w, each tip has a signed angle theta (positive
//     towards the thumb of a right hand whose palm faces the camera) and a distance ratio
//     rho = |P - c| / r. The tips, ordered by theta, are assigned to an increasing subset
//     of thumb..little minimizing sum ((theta - theta_f) / angle_sigma)^2 + ((rho - rho_f)
//     / ratio_sigma)^2 over the expected finger_angle_rad and finger_distance_ratio (a left
//     hand mirrors theta). With at least 4 tips the mirrored assignment (the back of the
//     hand towards the camera) is tried as well and the cheaper one kept. Fingers are
//     named when every tip is within naming_tolerance_rad of its finger's angle. The naming
//     cost as a left hand against that as a right hand is the shape's evidence for its
//     left/right label (ContourHand::right_log_odds).
//  8. 3D: a tip's depth is the first valid depth in the slab on the way from the tip
//     towards the palm centre (at most k pixels), plus tip_depth_offset_m; the palm joint
//     is the point palm_axis_offset_factor r from the palm centre along the hand axis at
//     the median depth within r / 3 of the palm centre plus palm_depth_offset_m; both are
//     back-projected with the depth camera (camera frame, metres).
//
// No hand (too few pixels in the slab, no contour) is a result (found = false, message),
// not an error; depths that are not finite count as no data. Errors: invalid options, a
// depth image or region that does not match the camera.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct ContourHandOptions {
  // Binarization: depths outside [min, max] are no data.
  double min_depth_m = 0.1;
  double max_depth_m = 2.0;
  double slab_m = 0.12;       // depth band kept behind the nearest depth (a hand and its wrist)
  int near_pixels = 30;       // robust nearest depth: this many pixels may lie in front of it
  int min_hand_pixels = 150;  // fewer pixels in the slab: no hand (at 320x240)
  int dilate_px = 1;          // dilation radius in pixels (0: none)
  // Palm and wrist.
  double wrist_cut_factor = 1.3;  // palm radii from the palm centre towards the wrist
  // Fingertip candidates.
  double k_m = 0.03;  // contour step k, metres at the hand's depth
  double max_tip_angle_rad = 60.0 * 3.14159265358979323846 / 180.0;
  double min_tip_distance_factor = 1.5;  // palm radii
  int max_fingers = 5;
  // 3D (measured on the tuning seeds 501-503, docs/two_hands.md): the tip and palm joints
  // lie behind the seen surface by these depths, and the OpenXR palm joint lies this many
  // palm radii from the inscribed circle's centre along the hand axis (towards the fingers).
  double tip_depth_offset_m = 0.002;
  double palm_depth_offset_m = 0.025;
  double palm_axis_offset_factor = 0.17;
  // Naming: expected signed angle to the hand axis (radians, a right hand's palm facing the
  Handedness handedness = Handedness::kRight;
  // camera; thumb positive) and distance ratio (palm radii) of thumb..little: the means over
  // the five-tip frames of the tuning seeds' `gestures` motion.
  std::array<double, 5> finger_angle_rad = {0.98, 0.15, -0.14, -0.42, -0.64};
  std::array<double, 5> finger_distance_ratio = {2.35, 3.03, 3.10, 2.71, 2.59};
  double angle_sigma_rad = 0.2;
  double ratio_sigma = 0.5;
  double naming_tolerance_rad = 0.6;
  bool try_mirrored_naming = true;
  // Left or right from the shape (ContourHand::right_log_odds): log-odds per unit of naming
  // cost difference, the most per frame, and the fewest tips that give evidence.
  double handedness_evidence_scale = 0.5;
  double max_handedness_evidence = 1.0;
  int min_evidence_tips = 3;

  bool IsValid(std::string* error) const;
};

// Fingers of ContourFingertip::finger.
constexpr int kUnnamedFinger = -1;  // else 0 thumb, 1 index, 2 middle, 3 ring, 4 little

struct ContourFingertip {
  Eigen::Vector2d tip_px = Eigen::Vector2d::Zero();  // contour point, pixels
  Eigen::Vector3d tip_m = Eigen::Vector3d::Zero();   // camera frame, metres
  int finger = kUnnamedFinger;
  double angle_rad = 0.0;       // signed angle to the hand axis (see the header comment)
  double distance_ratio = 0.0;  // |tip - palm centre| / palm radius, in pixels
};

struct ContourHand {
  bool found = false;
  std::string message;  // why no hand was found (when !found)
  double near_depth_m = 0.0;
  int pixel_count = 0;  // of the slab (before dilation)
  Eigen::Vector2d palm_px = Eigen::Vector2d::Zero();
  double palm_radius_px = 0.0;
  Eigen::Vector3d palm_m = Eigen::Vector3d::Zero();  // the palm joint, camera frame (step 8)
  double palm_radius_m = 0.0;
  Eigen::Vector2d wrist_direction = Eigen::Vector2d(0, 1);  // unit, image, palm -> wrist
  bool touches_border = false;  // the wrist direction came from the image border
  int k_px = 0;
  std::vector<Eigen::Vector2i> contour;  // outer contour after the wrist cut, pixels
  std::vector<int> candidates;           // indices into `contour` (k-curvature candidates)
  // Thumb first when named, else left to right in the image.
  std::vector<ContourFingertip> fingertips;
  bool fingers_named = false;
  // Shape evidence that this is a right hand, log-odds (positive: right; 0: none): the
  // naming cost (step 7) as a left hand minus that as a right hand, both with the palm
  // towards the camera, times handedness_evidence_scale, clamped to
  // +-max_handedness_evidence; 0 with fewer than min_evidence_tips tips. The thumb lies on
  // the hand axis's thumb side, so a hand with it visible says which hand it is.
  double right_log_odds = 0.0;
};

// Step 7 again on `hand`'s fingertips as a `handedness` hand (e.g. once its left/right label
// is known): fills each tip's `finger`, `fingers_named` and the tips' order.
void NameContourFingers(const ContourHandOptions& options, Handedness handedness, ContourHand* hand);

// Detects the hand of one frame; owns its work buffers and keeps them between calls (not
// copyable; not thread-safe: one per thread).
class ContourHandDetector {
 public:
  ContourHandDetector();
  ~ContourHandDetector();

  // Detects the hand in `depth` (metres, 0 or non-finite = no data) seen by `camera`.
  // `region`: null (the slab behind the nearest depth) or a mask of the image's size (1 =
  // candidate pixel, e.g. HandSegmentation::mask). Errors only for invalid options or sizes.
  Status Detect(const DepthImage& depth, const Camera& camera, const ContourHandOptions& options,
                ContourHand* out, const Image<uint8_t>* region = nullptr);

 private:
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;
};

}  // namespace gausshand

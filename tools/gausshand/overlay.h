// The one picture of a depth frame with what the tracker or the forest found drawn over it:
// `gausshand track --overlay`, the recovery strips of `gausshand eval-guidance --pictures`
// and `gausshand classify`. The background is the depth in grey (hand pixels bright, the
// rest dimmed) or the hand-part labels in their colours; over it, in the order given, 2D
// Gaussians as 1-sigma circles (image or model Gaussians), skeletons, detected fingertips
// and palm; then a caption. The picture is a crop of the frame upscaled by an integer factor.
// A tools/ header: OpenCV stays out of the library's public headers.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "gausshand/core/parts.h"
#include "gausshand/core/status.h"
#include "gausshand/detection/fingertips.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/image/segmentation.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand::cli {

// Parent of each OpenXR joint in drawings of the skeleton (-1: none); the palm hangs off
// the wrist, each finger's first bone starts at the wrist.
int DrawParent(int joint);

// One thing drawn over the background.
struct OverlayLayer {
  enum class Kind { kCircles, kSkeleton, kDetections };
  Kind kind = Kind::kCircles;
  cv::Scalar colour{255, 255, 255};  // BGR; circles and skeletons
  int thickness = 1;                 // circles; skeletons are 2 px
  // kCircles: 2D Gaussians in depth pixels, drawn with radius max(1, scale * sigma).
  std::vector<Eigen::Vector2d> means_px;
  std::vector<double> sigmas_px;
  // kSkeleton: the bones from the wrist to the tips (DrawParent; the palm joint is not
  // drawn), joints in the depth camera's frame (TrackResult::joints), projected by OverlayPicture::camera.
  std::array<Eigen::Vector3d, kNumJoints> joints{};
  // kDetections: a circle per detected fingertip in its finger's colour, a white cross on
  // the palm.
  HandDetections detections;
  std::array<cv::Scalar, kNumFingers> finger_colours{};
  int radius = 7;         // picture pixels
  bool outlined = false;  // a white ring under each fingertip circle
  bool antialiased = true;
};

struct OverlayPicture {
  const DepthImage* depth = nullptr;  // required
  // Grey background: hand pixels (the segmentation's mask) bright, shaded from its nearest
  // depth; without a segmentation (or when none was found) every pixel is dimmed.
  const HandSegmentation* segmentation = nullptr;
  // Part background instead when set: pixels in `labelled` in their part's colour (from
  // `part_colours`, shaded from `near_m` over `band_m`), other valid pixels dark grey.
  const LabelImage* labels = nullptr;
  const Image<uint8_t>* labelled = nullptr;
  const std::array<cv::Vec3b, kNumParts>* part_colours = nullptr;
  double near_m = 0.0, band_m = 0.2;
  const Camera* camera = nullptr;  // required for skeleton layers
  std::vector<OverlayLayer> layers;
  std::string caption;  // lines separated by '|'; empty for none
};

struct OverlayOptions {
  // Crop [x_begin, x_end) x [y_begin, y_end) in depth pixels; -1 ends at the image edge.
  int x_begin = 0, y_begin = 0, x_end = -1, y_end = -1;
  int scale = 1;  // nearest-neighbour upscaling of the crop
  cv::Point caption_origin{6, 16};
  int caption_line_step = 14;
  double caption_font_scale = 0.45;
  bool caption_outlined = false;  // black under the white text
  bool caption_antialiased = true;
};

// Draws the picture. Point u (depth pixels) lands at scale * (u + 0.5 - crop origin).
cv::Mat DrawOverlay(const OverlayPicture& picture, const OverlayOptions& options);

// One tracked frame as `track --overlay` and the `live` window draw it, copied out of the
// tracker right after Track() (whose last_* data the next frame overwrites), so that it can
// be drawn later or on another thread.
struct TrackedFrameView {
  Frame frame;  // the input at the tracker's working resolution (its pixels are the tracker's)
  HandSegmentation segmentation;
  std::vector<Eigen::Vector2d> image_means_px;  // image Gaussians
  std::vector<double> image_sigmas_px;
  bool hand_found = false;
  std::vector<Eigen::Vector2d> model_means_px;  // projected model Gaussians (when hand_found)
  std::vector<double> model_sigmas_px;
  std::array<Eigen::Vector3d, kNumJoints> joints{};  // depth camera frame
};
Status CaptureTrackedFrame(const Frame& input, const Tracker& tracker, const TrackResult& result,
                           TrackedFrameView* view);

// The picture of a view (pointers into `view`, which must outlive it): the depth in grey,
// image Gaussians in green, and with `draw_model` and a hand the model Gaussians in red (1
// sigma) and the skeleton in yellow; with `fingertips` also the model's five fingertips as
// circles in the finger colours (thumb magenta, index orange, middle cyan, ring blue,
// little white).
OverlayPicture TrackedFramePicture(const TrackedFrameView& view, bool draw_model, bool fingertips);

// Encodes `image` as PNG and writes it to `path` atomically. Error names the file.
// `compression`: zlib level 0..9 (9: smallest, slowest), or -1 for OpenCV's default.
Status WritePng(const std::string& path, const cv::Mat& image, int compression = -1);

}  // namespace gausshand::cli

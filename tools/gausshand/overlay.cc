#include "overlay.h"

#include <algorithm>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/file_util.h"

namespace gausshand::cli {
namespace {

// Near depth bright (230), 0.33 m further dark (30); no data black. Hand pixels grey, the
// rest a third as bright with a blue tint.
void DrawDepthBackground(const DepthImage& depth, const HandSegmentation* seg, const cv::Rect& crop,
                         cv::Mat* img) {
  const bool found = seg && seg->found;
  const double znear = found ? seg->near_depth_m : 0.3;
  for (int y = crop.y; y < crop.y + crop.height; ++y)
    for (int x = crop.x; x < crop.x + crop.width; ++x) {
      const float z = depth.at(x, y);
      const int v = z > 0 ? std::clamp(static_cast<int>(230 - (z - znear) * 600), 30, 230) : 0;
      const bool hand = found && seg->mask.at(x, y);
      img->at<cv::Vec3b>(y - crop.y, x - crop.x) = hand ? cv::Vec3b(v, v, v) : cv::Vec3b(v / 3, v / 3, v / 2);
    }
}

void DrawPartBackground(const OverlayPicture& p, const cv::Rect& crop, cv::Mat* img) {
  const std::array<cv::Vec3b, kNumParts>& colours = *p.part_colours;
  for (int y = crop.y; y < crop.y + crop.height; ++y)
    for (int x = crop.x; x < crop.x + crop.width; ++x) {
      const float d = p.depth->at(x, y);
      cv::Vec3b& out = img->at<cv::Vec3b>(y - crop.y, x - crop.x);
      out = cv::Vec3b(0, 0, 0);
      if (!(d > 0)) continue;
      if (p.labelled->at(x, y) != 0) {
        const double shade = 1.0 - 0.5 * std::clamp((d - p.near_m) / p.band_m, 0.0, 1.0);
        const uint8_t label = p.labels->at(x, y);
        const cv::Vec3b c = colours[label < kNumParts ? label : 0];
        out = cv::Vec3b(static_cast<uint8_t>(c[0] * shade), static_cast<uint8_t>(c[1] * shade),
                        static_cast<uint8_t>(c[2] * shade));
      } else {
        const uint8_t g = static_cast<uint8_t>(25 + 35 * (1.0 - std::clamp((d - p.near_m) / 1.0, 0.0, 1.0)));
        out = cv::Vec3b(g, g, g);
      }
    }
}

void DrawCaption(const std::string& caption, const OverlayOptions& o, cv::Mat* img) {
  const int line_type = o.caption_antialiased ? cv::LINE_AA : cv::LINE_8;
  std::stringstream lines(caption);
  std::string line;
  for (cv::Point at = o.caption_origin; std::getline(lines, line, '|'); at.y += o.caption_line_step) {
    if (o.caption_outlined)
      cv::putText(*img, line, at, cv::FONT_HERSHEY_SIMPLEX, o.caption_font_scale, cv::Scalar(0, 0, 0), 3, line_type);
    cv::putText(*img, line, at, cv::FONT_HERSHEY_SIMPLEX, o.caption_font_scale, cv::Scalar(255, 255, 255), 1,
                line_type);
  }
}

}  // namespace

int DrawParent(int joint) {
  if (joint <= kWrist) return joint == kPalm ? kWrist : -1;
  const bool thumb = joint <= kThumbTip;
  const int first = thumb ? kThumbMetacarpal : kIndexMetacarpal + 5 * ((joint - kIndexMetacarpal) / 5);
  return joint == first ? kWrist : joint - 1;
}

cv::Mat DrawOverlay(const OverlayPicture& p, const OverlayOptions& o) {
  const DepthImage& depth = *p.depth;
  const int x0 = std::clamp(o.x_begin, 0, depth.width), y0 = std::clamp(o.y_begin, 0, depth.height);
  const int x1 = o.x_end < 0 ? depth.width : std::clamp(o.x_end, x0, depth.width);
  const int y1 = o.y_end < 0 ? depth.height : std::clamp(o.y_end, y0, depth.height);
  const cv::Rect crop(x0, y0, x1 - x0, y1 - y0);
  const int k = o.scale;
  cv::Mat img(crop.height, crop.width, CV_8UC3);
  if (p.labels)
    DrawPartBackground(p, crop, &img);
  else
    DrawDepthBackground(depth, p.segmentation, crop, &img);
  if (k != 1) cv::resize(img, img, cv::Size(), k, k, cv::INTER_NEAREST);

  auto pt = [&](const Eigen::Vector2d& u) { return cv::Point2d(k * (u.x() + 0.5 - x0), k * (u.y() + 0.5 - y0)); };
  for (const OverlayLayer& layer : p.layers) {
    switch (layer.kind) {
      case OverlayLayer::Kind::kCircles:
        for (size_t i = 0; i < layer.means_px.size(); ++i)
          cv::circle(img, pt(layer.means_px[i]), std::max(1, static_cast<int>(k * layer.sigmas_px[i])), layer.colour,
                     layer.thickness, cv::LINE_AA);
        break;
      case OverlayLayer::Kind::kSkeleton: {
        const Camera& c = *p.camera;
        auto px = [&](int j) { return pt(c.Project(layer.joints[j])); };
        for (int j = kThumbMetacarpal; j < kNumJoints; ++j)
          cv::line(img, px(DrawParent(j)), px(j), layer.colour, 2, cv::LINE_AA);
        break;
      }
      case OverlayLayer::Kind::kDetections: {
        const int line_type = layer.antialiased ? cv::LINE_AA : cv::LINE_8;
        for (int f = 0; f < kNumFingers; ++f) {
          const PartDetection& d = layer.detections.fingertips[f];
          if (!d.found) continue;
          if (layer.outlined) cv::circle(img, pt(d.pixel), layer.radius, cv::Scalar(255, 255, 255), 3, line_type);
          cv::circle(img, pt(d.pixel), layer.radius, layer.finger_colours[f], 2, line_type);
        }
        if (layer.detections.palm.found)
          cv::drawMarker(img, pt(layer.detections.palm.pixel), cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 12, 2);
        break;
      }
    }
  }
  if (!p.caption.empty()) DrawCaption(p.caption, o, &img);
  return img;
}

Status CaptureTrackedFrame(const Frame& input, const Tracker& tracker, const TrackResult& result,
                           TrackedFrameView* view) {
  // The frame the tracker worked on, not a second reduction of the input.
  const Frame* working = tracker.last_working_frame();
  view->frame = working != nullptr ? *working : input;
  view->segmentation = tracker.last_segmentation();
  view->image_means_px.clear();
  view->image_sigmas_px.clear();
  for (const ImageGaussian& g : tracker.last_image_gaussians().gaussians) {
    view->image_means_px.push_back(g.mean_px);
    view->image_sigmas_px.push_back(g.sigma_px);
  }
  view->hand_found = result.hand_found;
  view->model_means_px.clear();
  view->model_sigmas_px.clear();
  if (result.hand_found) tracker.LastModelProjection(&view->model_means_px, &view->model_sigmas_px);
  view->joints = result.joints.positions;
  return Status::Ok();
}

OverlayPicture TrackedFramePicture(const TrackedFrameView& view, bool draw_model, bool fingertips) {
  OverlayPicture picture;
  picture.depth = &view.frame.depth;
  picture.segmentation = &view.segmentation;
  picture.camera = &view.frame.depth_camera;
  OverlayLayer& image = picture.layers.emplace_back();
  image.colour = cv::Scalar(60, 200, 60);
  image.means_px = view.image_means_px;
  image.sigmas_px = view.image_sigmas_px;
  if (!draw_model || !view.hand_found) return picture;
  OverlayLayer& model = picture.layers.emplace_back();
  model.colour = cv::Scalar(40, 40, 230);
  model.thickness = 2;
  model.means_px = view.model_means_px;
  model.sigmas_px = view.model_sigmas_px;
  OverlayLayer& skeleton = picture.layers.emplace_back();
  skeleton.kind = OverlayLayer::Kind::kSkeleton;
  skeleton.colour = cv::Scalar(0, 220, 255);
  skeleton.joints = view.joints;
  if (fingertips) {
    OverlayLayer& tips = picture.layers.emplace_back();
    tips.kind = OverlayLayer::Kind::kDetections;
    tips.finger_colours = {cv::Scalar(230, 60, 230), cv::Scalar(0, 140, 255), cv::Scalar(230, 230, 0),
                           cv::Scalar(255, 90, 40), cv::Scalar(255, 255, 255)};
    tips.radius = 4;
    const std::array<int, kNumFingers> tip_joints = FingertipJoints();
    for (int f = 0; f < kNumFingers; ++f) {
      const Eigen::Vector3d& x = view.joints[tip_joints[f]];
      if (!(x.z() > 0)) continue;
      PartDetection& d = tips.detections.fingertips[f];
      d.found = true;
      d.position_m = x;
      d.pixel = view.frame.depth_camera.Project(x);
    }
  }
  return picture;
}

Status WritePng(const std::string& path, const cv::Mat& image, int compression) {
  std::vector<int> params;
  if (compression >= 0) params = {cv::IMWRITE_PNG_COMPRESSION, compression};
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(".png", image, bytes, params)) return Status::Error(path + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": PNG encoding failed: " + e.what());
  }
  return WriteFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace gausshand::cli

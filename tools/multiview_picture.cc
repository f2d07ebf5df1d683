// gausshand_multiview_picture SEQ FRAME OUT.png [--model FILE] [--views color|all]: the
// picture of docs/multiview.md, "Tracking with colour views": frame FRAME of a sequence with
// colour views tracked from its ground-truth pose (the tracker initialized there, as
// `track --init-pose-from-gt` starts), then every colour view drawn with the colour image
// Gaussians the tracker made (thin grey circles, 1 sigma) and the fitted model's Gaussians
// projected into it (1-sigma ellipses of the first-order projection, yellow), side by side.
// A developer tool (not installed), like gausshand_make_models.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/shipped_models.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/projection/projection.h"
#include "gausshand/skeleton/frames.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand {
namespace {

int Fail(const std::string& message) {
  std::fprintf(stderr, "gausshand_multiview_picture: %s\n", message.c_str());
  return 1;
}

void DrawEllipse(const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov, int scale, const cv::Scalar& colour,
                 int thickness, cv::Mat* out) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const Eigen::Vector2d major = es.eigenvectors().col(1);
  const double angle = std::atan2(major.y(), major.x()) * 180.0 / M_PI;
  cv::ellipse(*out, cv::Point2d(scale * (mean.x() + 0.5), scale * (mean.y() + 0.5)),
              cv::Size2d(std::max(1.0, scale * ev[1]), std::max(1.0, scale * ev[0])), angle, 0, 360, colour,
              thickness, cv::LINE_AA);
}

int Run(int argc, char** argv) {
  if (argc < 4) return Fail("usage: SEQ FRAME OUT.png [--model FILE] [--views color|all]");
  const std::string folder = argv[1], out_path = argv[3];
  const int index = std::atoi(argv[2]);
  std::string model_path = ShippedModelPath("hand_sag.json"), views = "all";
  for (int a = 4; a + 1 < argc; a += 2) {
    const std::string flag = argv[a];
    if (flag == "--model") model_path = argv[a + 1];
    else if (flag == "--views") views = argv[a + 1];
    else return Fail("unknown flag " + flag);
  }
  SequenceReader reader;
  Status s = reader.Open(folder);
  if (!s.ok()) return Fail(s.message());
  if (index < 0 || index >= reader.frame_count()) return Fail("FRAME outside the sequence");
  Frame frame;
  s = reader.ReadFrame(index, &frame);
  if (!s.ok()) return Fail(s.message());
  if (frame.color_views.empty()) return Fail(folder + ": no colour views");
  std::vector<GroundTruthFrame> truth;
  s = reader.ReadGroundTruth(&truth);
  if (!s.ok()) return Fail(s.message());
  if (truth[index].hands.empty() || !truth[index].hands[0].has_dofs) return Fail("no ground-truth DOFs in frame");
  HandModel model;
  s = LoadHandModel(model_path, &model);
  if (!s.ok()) return Fail(s.message());
  TrackerOptions options;
  options.guidance.enabled = false;
  if (!ParseTrackingViews(views, &options.views) || options.views == TrackingViews::kDepth)
    return Fail("--views must be color or all");
  std::unique_ptr<Tracker> tracker;
  s = Tracker::Create(model, options, &tracker);
  if (!s.ok()) return Fail(s.message());
  s = tracker->Initialize(DofsToCamera(frame.depth_camera.world_from_camera, truth[index].hands[0].dofs));
  if (!s.ok()) return Fail(s.message());
  const TrackResult r = tracker->Track(frame);
  if (!r.status.ok()) return Fail(r.status.message());

  const Skeleton skeleton(tracker->model().skeleton);
  PoseKinematics kin;
  skeleton.Compute(r.dofs, &kin);
  std::vector<WorldGaussian> world;
  PoseGaussians(tracker->model(), kin, &world);
  const int scale = 2;
  std::vector<cv::Mat> tiles;
  for (const ColorEnergyView& view : tracker->last_color_views()) {
    const ColorView* input = nullptr;
    for (const ColorView& c : frame.color_views)
      if (c.camera.name == view.camera.name) input = &c;
    if (input == nullptr) continue;
    cv::Mat rgb(input->image.height, input->image.width, CV_8UC3,
                const_cast<Rgb*>(input->image.data.data()));
    cv::Mat bgr, big;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
    big *= 0.7;
    for (const ColorImageGaussian& g : view.image->gaussians)
      cv::circle(big, cv::Point2d(scale * (g.mean_px.x() + 0.5), scale * (g.mean_px.y() + 0.5)),
                 std::max(1, static_cast<int>(scale * g.sigma_px)), cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
    // The tile is the model's box in the view with a margin of 25 pixels (120 x 140 at least).
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const WorldGaussian& g : world) {
      const ProjectedGaussian p =
          ProjectGaussian(view.camera, MoveGaussian(view.camera_from_depth, g), tracker->model().kind);
      if (!p.visible) continue;
      DrawEllipse(p.mean_px, p.covariance_px2, scale, cv::Scalar(0, 230, 255), 2, &big);
      x0 = std::min(x0, p.mean_px.x());
      y0 = std::min(y0, p.mean_px.y());
      x1 = std::max(x1, p.mean_px.x());
      y1 = std::max(y1, p.mean_px.y());
    }
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    const double hw = std::max(60.0, 0.5 * (x1 - x0) + 25), hh = std::max(70.0, 0.5 * (y1 - y0) + 25);
    const cv::Rect crop = cv::Rect(static_cast<int>(scale * (cx - hw)), static_cast<int>(scale * (cy - hh)),
                                   static_cast<int>(scale * 2 * hw), static_cast<int>(scale * 2 * hh)) &
                          cv::Rect(0, 0, big.cols, big.rows);
    cv::Mat tile = big(crop).clone();
    cv::putText(tile, view.camera.name, cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    tiles.push_back(tile);
  }
  if (tiles.empty()) return Fail("the tracker used no colour view on this frame: " + r.message);
  // Tiles of different heights: padded to the tallest.
  int height = 0;
  for (const cv::Mat& t : tiles) height = std::max(height, t.rows);
  for (cv::Mat& t : tiles)
    if (t.rows < height) cv::copyMakeBorder(t, t, 0, height - t.rows, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  cv::Mat picture;
  cv::hconcat(tiles, picture);
  if (!cv::imwrite(out_path, picture)) return Fail(out_path + ": cannot write");
  std::printf("%s: %zu colour views, colour similarity %.3f, coverage %.3f, %d colour Gaussians\n",
              out_path.c_str(), tiles.size(), r.energy.color_similarity, r.energy.color_coverage,
              r.num_color_gaussians);
  return 0;
}

}  // namespace
}  // namespace gausshand

int main(int argc, char** argv) { return gausshand::Run(argc, argv); }

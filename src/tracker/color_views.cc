// Tracking with colour views (TrackerOptions::views; docs/multiview.md): the colour Gaussian
// images of a frame's views, colour-only tracking, and its start from the skin regions.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "gausshand/core/rotation.h"
#include "gausshand/projection/projection.h"
#include "tracker_impl.h"

namespace gausshand {

using tracker_internal::MsSince;
using tracker_internal::ThreadCpuMs;

const char* TrackingViewsName(TrackingViews views) {
  switch (views) {
    case TrackingViews::kDepth:
      return "depth";
    case TrackingViews::kColor:
      return "color";
    case TrackingViews::kAll:
      return "all";
  }
  return "depth";
}

bool ParseTrackingViews(const std::string& name, TrackingViews* views) {
  for (TrackingViews v : {TrackingViews::kDepth, TrackingViews::kColor, TrackingViews::kAll}) {
    if (name == TrackingViewsName(v)) {
      *views = v;
      return true;
    }
  }
  return false;
}

bool ColorTrackingOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("colour tracking options: ") + m); };
  if (!(std::isfinite(weight) && weight > 0)) return fail("weight must be finite and > 0");
  if (!(std::isfinite(color_only_weight) && color_only_weight > 0))
    return fail("color_only_weight must be finite and > 0");
  if (!skin_region.IsValid(error) || !region_projection.IsValid(error) || !quadtree.IsValid(error)) return false;
  if (!(min_skin >= 0 && min_skin <= 1)) return fail("min_skin must be in [0, 1]");
  if (min_view_gaussians < 1) return fail("min_view_gaussians must be >= 1");
  if (min_views < 1) return fail("min_views must be >= 1");
  if (!(track_window_margin_px >= 0 && track_window_margin_px < 1000))
    return fail("track_window_margin_px must be in [0, 1000)");
  if (!(confidence_low >= 0 && confidence_high > confidence_low && confidence_high <= 1))
    return fail("need 0 <= confidence_low < confidence_high <= 1");
  return true;
}

namespace tracker_internal {

TrackerOptions ApplyViews(const TrackerOptions& options) {
  TrackerOptions o = options;
  switch (options.views) {
    case TrackingViews::kDepth:
      break;
    case TrackingViews::kAll:
      o.energy.color.weight = options.color.weight;
      o.energy.color.num_threads = options.num_threads;
      break;
    case TrackingViews::kColor:
      // No depth: neither its terms nor what reads depth (the forest, the online scale's
      // measurements, which are of the depth terms).
      o.energy.similarity_weight = 0.0;
      o.energy.coverage_weight = 0.0;
      o.energy.empty_space_weight = 0.0;
      o.energy.color.weight = options.color.color_only_weight;
      o.energy.color.num_threads = options.num_threads;
      o.guidance.enabled = false;
      o.online_scale.enabled = false;
      break;
  }
  return o;
}

namespace {

// The pixel of `region` farthest from its outside (two-pass 3-4 chamfer distance): the
// middle of the widest part, the palm rather than the forearm's axis; false when empty.
bool InnermostPixel(const ColorRegion& region, std::vector<int>* buffer, Eigen::Vector2d* pixel) {
  if (region.pixel_count <= 0) return false;
  const int x0 = region.x_begin, y0 = region.y_begin;
  const int w = region.x_end - x0 + 2, h = region.y_end - y0 + 2;  // a ring of outside around the box
  std::vector<int>& d = *buffer;
  const int far = 1 << 28;
  d.assign(static_cast<size_t>(w + 1) * (h + 1), 0);
  auto at = [&](int x, int y) -> int& { return d[static_cast<size_t>(y) * (w + 1) + x]; };
  for (int y = 1; y < h; ++y)
    for (int x = 1; x < w; ++x) {
      const int ix = x0 + x - 1, iy = y0 + y - 1;
      const bool in = region.mask.Contains(ix, iy) && region.mask.at(ix, iy) != 0;
      at(x, y) = in ? far : 0;
    }
  for (int y = 1; y < h; ++y)
    for (int x = 1; x < w; ++x) {
      int& v = at(x, y);
      if (v == 0) continue;
      v = std::min({v, at(x - 1, y) + 3, at(x, y - 1) + 3, at(x - 1, y - 1) + 4, at(x + 1, y - 1) + 4});
    }
  int best = 0;
  for (int y = h - 1; y >= 1; --y)
    for (int x = w - 1; x >= 1; --x) {
      int& v = at(x, y);
      if (v == 0) continue;
      v = std::min({v, at(x + 1, y) + 3, at(x, y + 1) + 3, at(x + 1, y + 1) + 4, at(x - 1, y + 1) + 4});
      if (v > best) {
        best = v;
        *pixel = Eigen::Vector2d(x0 + x - 1, y0 + y - 1);
      }
    }
  return best > 0;
}

}  // namespace

bool TriangulateRays(const std::vector<Eigen::Vector3d>& origins, const std::vector<Eigen::Vector3d>& directions,
                     Eigen::Vector3d* point) {
  if (origins.size() < 2 || origins.size() != directions.size()) return false;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < origins.size(); ++k) {
    const Eigen::Vector3d u = directions[k].normalized();
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
    A += P;
    b += P * origins[k];
  }
  // Parallel rays leave A singular along them: no point.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
  if (!(es.eigenvalues()[0] > 1e-3 * es.eigenvalues()[2])) return false;
  *point = A.ldlt().solve(b);
  return point->allFinite();
}

}  // namespace tracker_internal

namespace {

// One view's work buffers (the tracker's, one set per view).
struct ViewBuffers {
  RegionProjector* projector;
  SkinRegionFinder* skin_finder;
  ColorDecomposer* decomposer;
  ColorRegion* region;
  ColorImageGaussians* image;
};

// The hand's region of one colour view and its colour quadtree: with `depth_frame`, the
// depth hand region carried into the view; colour alone with `predicted` joints (a trusted
// pose), the skin pixels of their box in the view; else the skin region of the whole view.
Status PrepareColorView(const ColorTrackingOptions& co, const SkinModel& skin, const Camera& depth_camera,
                        const ColorView& view, const Frame* depth_frame, const Image<uint8_t>& hand_mask,
                        const HandJoints* predicted, const ViewBuffers& b) {
  ColorRegion& region = *b.region;
  b.image->gaussians.clear();
  b.image->self_overlap = 0.0;
  b.image->width = b.image->height = 0;
  if (depth_frame != nullptr) {
    // The depth hand region carried into the view (occlusion by other depth pixels
    // included) and widened by region_projection.margin_px: the skin model need not find
    // the hand, and skin-coloured things elsewhere stay out.
    GH_RETURN_IF_ERROR(b.projector
                           ->Project(depth_frame->depth, hand_mask, depth_frame->depth_camera, view.camera,
                                     co.region_projection, &region)
                           .WithContext(view.camera.name));
  } else if (predicted == nullptr) {
    GH_RETURN_IF_ERROR(b.skin_finder->Find(view.image, skin, co.skin_region, &region).WithContext(view.camera.name));
  } else {
    // While tracking: every skin pixel (no component limit) inside the predicted hand's
    // box in the view widened by track_window_margin_px, so that larger skin-coloured
    // things elsewhere do not crowd the hand out. Only that window is looked at.
    const Eigen::Isometry3d T = CameraFromDepth(depth_camera, view.camera);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const Eigen::Vector3d& q : predicted->positions) {
      const Eigen::Vector3d qc = T * q;
      if (qc.z() < kMinProjectionDepthM) {
        region = ColorRegion();
        return Status::Ok();
      }
      const Eigen::Vector2d u = view.camera.Project(qc);
      x0 = std::min(x0, u.x());
      y0 = std::min(y0, u.y());
      x1 = std::max(x1, u.x());
      y1 = std::max(y1, u.y());
    }
    const double m = co.track_window_margin_px;
    // Clamped before the conversion: a joint far outside the view must not overflow an int.
    auto px = [](double v) { return static_cast<int>(std::max(-1e6, std::min(1e6, v))); };
    PixelWindow window;
    window.x_begin = px(std::floor(x0 - m));
    window.y_begin = px(std::floor(y0 - m));
    window.x_end = px(std::ceil(x1 + m));
    window.y_end = px(std::ceil(y1 + m));
    SkinRegionOptions all = co.skin_region;
    all.max_components = 1 << 20;
    all.min_component_pixels = 1;
    GH_RETURN_IF_ERROR(
        b.skin_finder->Find(view.image, skin, all, &region, nullptr, &window).WithContext(view.camera.name));
  }
  if (region.pixel_count == 0) return Status::Ok();
  return b.decomposer->Decompose(view.image, region, skin, co.quadtree, b.image).WithContext(view.camera.name);
}

}  // namespace

// Per colour view of `input`: the hand's region, the colour quadtree, the skin colour as the
// model's colour; the usable views into color_views (referencing color_images).
Status Tracker::Impl::PrepareColorViews(const Frame& input, const Frame* depth_frame) {
  const ColorTrackingOptions& co = options.color;
  const int n = static_cast<int>(input.color_views.size());
  // Colour alone with a trusted pose: the search is limited to the predicted hand.
  const bool trust_pose = depth_frame == nullptr && has_pose && lost_frames == 0;
  HandJoints predicted;
  std::vector<WorldGaussian> predicted_gaussians;
  if (trust_pose) {
    const Dofs pose = Predict().dofs;
    predicted = ComputeJoints(skeleton, pose);
    PoseKinematics kin;
    skeleton.Compute(pose, &kin);
    PoseGaussians(model, kin, &predicted_gaussians);
  }
  color_views.clear();
  color_view_index.clear();
  color_regions.resize(n);
  color_images.resize(n);
  color_decomposers.resize(n);
  color_projectors.resize(n);
  color_skin_finders.resize(n);
  // The views are independent: one OpenMP thread each (TrackerOptions::num_threads), every
  // view with buffers of its own; the first error in view order is returned.
  std::vector<Status> statuses(n);
  const int threads = std::max(1, std::min(options.num_threads, n));
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
  for (int v = 0; v < n; ++v) {
    const ViewBuffers b{&color_projectors[v], &color_skin_finders[v], &color_decomposers[v], &color_regions[v],
                        &color_images[v]};
    statuses[v] = PrepareColorView(options.color, skin, input.depth_camera, input.color_views[v], depth_frame,
                                   segmentation.mask, trust_pose ? &predicted : nullptr, b);
  }
  for (const Status& s : statuses) GH_RETURN_IF_ERROR(s);
  // The views are made once every image is final (they point into color_images).
  std::vector<ProjectedGaussian> projected;
  for (int v = 0; v < n; ++v) {
    if (static_cast<int>(color_images[v].gaussians.size()) < co.min_view_gaussians) continue;
    // With depth the region is the hand's: its mean colour is the skin's whatever the skin
    // model says; alone, the leaves the skin model calls skin.
    Eigen::Vector3d colour;
    if (trust_pose) {
      // Colour alone while tracking: the colour of the leaves under the predicted model
      // (within one combined sigma of a projected model Gaussian), not of every skin-coloured
      // leaf of the window.
      const Eigen::Isometry3d T = CameraFromDepth(input.depth_camera, input.color_views[v].camera);
      projected.clear();
      for (const WorldGaussian& g : predicted_gaussians) {
        const ProjectedGaussian p = ProjectGaussian(input.color_views[v].camera, MoveGaussian(T, g), model.kind);
        if (p.visible) projected.push_back(p);
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double weight = 0.0;
      for (const ColorImageGaussian& q : color_images[v].gaussians) {
        for (const ProjectedGaussian& p : projected) {
          if ((p.mean_px - q.mean_px).squaredNorm() > p.sigma_px * p.sigma_px + q.sigma_px * q.sigma_px) continue;
          sum += q.pixel_count * q.color;
          weight += q.pixel_count;
          break;
        }
      }
      if (!(weight > 0)) continue;
      colour = sum / weight;
    } else if (!EstimateSkinColor(color_images[v], depth_frame != nullptr ? 0.0 : co.min_skin, &colour)) {
      continue;
    }
    ColorEnergyView e;
    e.camera = input.color_views[v].camera;
    e.camera_from_depth = CameraFromDepth(input.depth_camera, e.camera);
    e.image = &color_images[v];
    e.model_colors.assign(model.gaussians.size(), colour);
    color_views.push_back(std::move(e));
    color_view_index.push_back(v);
  }
  return Status::Ok();
}

// Start poses from the colour views alone: the innermost skin pixel of every view (the palm
// rather than the forearm) triangulated to a point, and the canonical facing pose there,
// facing the depth camera and facing each view (palm or back towards it), each scored by the
// late fusion.
void Tracker::Impl::ColorStartHypotheses(std::vector<Hypothesis>* out) const {
  std::vector<Eigen::Vector3d> origins, directions;
  for (size_t k = 0; k < color_views.size(); ++k) {
    const ColorEnergyView& view = color_views[k];
    Eigen::Vector2d pixel;
    if (!InnermostPixelOf(color_regions[color_view_index[k]], &pixel)) continue;
    const Eigen::Isometry3d depth_from_view = view.camera_from_depth.inverse();
    origins.push_back(depth_from_view.translation());
    directions.push_back(depth_from_view.linear() * view.camera.Unproject(pixel.x(), pixel.y(), 1.0));
  }
  Eigen::Vector3d centre;
  if (!tracker_internal::TriangulateRays(origins, directions, &centre) || !(centre.z() > kMinProjectionDepthM)) return;
  const Dofs facing = CanonicalFacingPose(skeleton, centre);
  out->push_back({facing, "color_start"});
  // The same relation to each view: turned by that view's rotation about the centre.
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (const ColorEnergyView& view : color_views) {
    const Eigen::Matrix3d depth_from_view = view.camera_from_depth.linear().transpose();
    for (const Eigen::Matrix3d& turn : {depth_from_view, Eigen::Matrix3d(depth_from_view * flip)}) {
      Dofs d = facing;
      d.segment<3>(3) = LogSO3(turn * ExpSO3(facing.segment<3>(3)));
      d.head<3>() = centre + turn * (facing.head<3>() - centre);
      out->push_back({d, "color_start_view"});
    }
  }
}

bool Tracker::Impl::InnermostPixelOf(const ColorRegion& region, Eigen::Vector2d* pixel) const {
  return tracker_internal::InnermostPixel(region, &chamfer_buffer, pixel);
}

// One frame from the colour views alone: no depth is read.
TrackResult Tracker::Impl::TrackColorOnly(const Frame& input, const std::vector<Hypothesis>& extra_hypotheses) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuMs();
  TrackResult r = tracker_internal::EmptyResult();
  tracker_internal::StageClock clock;
  StageTimingMs& timing = r.timing_ms;
  working_used = false;
  r.status = input.Validate();
  if (!r.status.ok()) {
    r.message = r.status.message();
    return r;
  }
  clock.Lap(&timing.reduction);
  segmentation = HandSegmentation();
  image.gaussians.clear();
  image.self_overlap = 0.0;
  r.status = PrepareColorViews(input, nullptr);
  if (!r.status.ok()) {
    r.message = r.status.message();
    return r;
  }
  clock.Lap(&timing.color);
  r.num_color_views = static_cast<int>(color_views.size());
  for (const ColorEnergyView& v : color_views) r.num_color_gaussians += static_cast<int>(v.image->gaussians.size());
  const int needed = std::max(options.color.min_views, has_pose ? 1 : 2);
  if (r.num_color_views < needed) {
    r.message = "no hand: skin found in " + std::to_string(r.num_color_views) + " of " +
                std::to_string(input.color_views.size()) + " colour views (need " + std::to_string(needed) + ")";
    segmentation.message = r.message;
    has_result = false;
    has_frame = false;
    if (++lost_frames > options.max_lost_frames) ResetState();
    r.timing_ms.total = MsSince(t0);
    r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
    return r;
  }
  r.hand_found = true;
  energy->SetFrame(input.depth_camera, image, segmentation, color_views);
  has_frame = true;
  clock.Lap(&timing.energy_setup);
  TrackingGuidance guidance;
  guidance.hypotheses = extra_hypotheses;
  const Prediction prediction = Predict();
  std::vector<Hypothesis> hypotheses = MakeHypotheses(prediction, guidance);
  if (hypotheses.empty()) {
    r.hand_found = false;
    r.message = "no hand: the skin regions of the colour views do not meet in one point";
    has_result = false;
    if (++lost_frames > options.max_lost_frames) ResetState();
    r.timing_ms.total = MsSince(t0);
    r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
    return r;
  }
  FitAndFinish(input, prediction, guidance, &hypotheses, &clock, &r);
  r.timing_ms.total = MsSince(t0);
  r.timing_ms.cpu_total = ThreadCpuMs() - cpu0;
  return r;
}

}  // namespace gausshand

#include "gausshand/eval/fit_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/skeleton/frames.h"

namespace gausshand {
namespace {

// The sphere mesh's bones: each finger's chain from its metacarpal base to its tip, and the
// wrist to each metacarpal base.
std::vector<std::pair<int, int>> SurfaceBones() {
  std::vector<std::pair<int, int>> bones;
  const int chains[kNumFingers][5] = {{kThumbMetacarpal, kThumbProximal, kThumbDistal, kThumbTip, -1},
                                      {kIndexMetacarpal, kIndexProximal, kIndexIntermediate, kIndexDistal, kIndexTip},
                                      {kMiddleMetacarpal, kMiddleProximal, kMiddleIntermediate, kMiddleDistal, kMiddleTip},
                                      {kRingMetacarpal, kRingProximal, kRingIntermediate, kRingDistal, kRingTip},
                                      {kLittleMetacarpal, kLittleProximal, kLittleIntermediate, kLittleDistal, kLittleTip}};
  for (const auto& chain : chains) {
    bones.push_back({kWrist, chain[0]});
    for (int k = 0; k + 1 < 5 && chain[k + 1] >= 0; ++k) bones.push_back({chain[k], chain[k + 1]});
  }
  return bones;
}

// The palm's sphere-triangles: between neighbouring fingers' metacarpal bases and knuckles.
std::vector<std::array<int, 3>> PalmTriangles() {
  const int base[4] = {kIndexMetacarpal, kMiddleMetacarpal, kRingMetacarpal, kLittleMetacarpal};
  const int knuckle[4] = {kIndexProximal, kMiddleProximal, kRingProximal, kLittleProximal};
  std::vector<std::array<int, 3>> triangles;
  for (int k = 0; k + 1 < 4; ++k) {
    triangles.push_back({base[k], knuckle[k], knuckle[k + 1]});
    triangles.push_back({base[k], knuckle[k + 1], base[k + 1]});
  }
  return triangles;
}

double Mean(double sum, int n) { return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN(); }

}  // namespace

bool FitQualityOptions::IsValid(std::string* error) const {
  if (!segmentation.IsValid(error)) return false;
  if (!(sample_spacing_m > 1e-4 && sample_spacing_m <= 0.02))
    return Invalid(error, "fit quality options: sample_spacing_m must be in (0.0001, 0.02] m");
  return true;
}

std::vector<SurfaceSphere> SampleHandSurface(const std::array<Eigen::Vector3d, kNumJoints>& joints,
                                             const std::array<double, kNumJoints>& radii,
                                             double spacing_m) {
  std::vector<SurfaceSphere> spheres;
  const auto& tips = FingertipJoints();
  for (const auto& [a, b] : SurfaceBones()) {
    // A tip lies on the skin at the end of the finger (docs/skeleton.md): the last sphere
    // is centred one tip radius short of it, so that the surface ends at the tip.
    Eigen::Vector3d end = joints[b];
    if (std::find(tips.begin(), tips.end(), b) != tips.end()) {
      const double reach = (joints[b] - joints[a]).norm();
      if (reach > 1e-9) end -= std::min(radii[b], 0.5 * reach) * (joints[b] - joints[a]) / reach;
    }
    const double length = (end - joints[a]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / spacing_m)));
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      spheres.push_back({joints[a] + t * (end - joints[a]), radii[a] + t * (radii[b] - radii[a])});
    }
  }
  for (const auto& tri : PalmTriangles()) {
    const Eigen::Vector3d &p0 = joints[tri[0]], &p1 = joints[tri[1]], &p2 = joints[tri[2]];
    const double longest = std::max({(p1 - p0).norm(), (p2 - p0).norm(), (p2 - p1).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing_m)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n, w = 1.0 - u - v;
        spheres.push_back({w * p0 + u * p1 + v * p2, w * radii[tri[0]] + u * radii[tri[1]] + v * radii[tri[2]]});
      }
    }
  }
  return spheres;
}

Status EvaluateFitQuality(const Frame& frame, const PoseRecord& record,
                          const FitQualityOptions& options, FitQualityFrame* out) {
  GH_CHECK(out != nullptr, "fit quality output is null");
  *out = FitQualityFrame();
  out->frame = record.frame;
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  GH_RETURN_IF_ERROR(frame.Validate());
  const TrackedHand* hand = nullptr;
  for (const TrackedHand& h : record.hands)
    if (h.tracked) {
      hand = &h;
      break;
    }
  if (hand == nullptr) {
    out->note = "no tracked hand";
    return Status::Ok();
  }
  const Camera& camera = frame.depth_camera;
  // poses.jsonl is in the world frame; the depth points are in the camera's.
  const JointPositions joints = JointPositionsToCamera(camera.world_from_camera, hand->joints);

  // The data: the hand blob, the forearm cut at the tracked wrist.
  WristHint hint;
  hint.wrist_m = joints[kWrist];
  hint.direction = (joints[kMiddleProximal] - joints[kWrist]).normalized();
  if (!hint.direction.allFinite()) hint.direction = Eigen::Vector3d(0, -1, 0);
  HandSegmentation seg;
  GH_RETURN_IF_ERROR(SegmentHand(frame.depth, camera, options.segmentation, &hint, &seg));
  if (!seg.found) {
    out->note = "no hand in the depth frame: " + seg.message;
    return Status::Ok();
  }

  // The model: the sphere mesh, its silhouette splatted into the image.
  const std::vector<SurfaceSphere> spheres =
      SampleHandSurface(joints, hand->joint_radii, options.sample_spacing_m);
  cv::Mat model(camera.height, camera.width, CV_8U, cv::Scalar(0));
  for (const SurfaceSphere& s : spheres) {
    if (s.center.z() - s.radius < 0.01) continue;  // at or behind the camera
    const Eigen::Vector2d c = camera.Project(s.center);
    const double r = std::sqrt(camera.fx * camera.fy) * s.radius / s.center.z();
    if (!c.allFinite() || !std::isfinite(r)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(c.x() - r))),
              x1 = std::min(camera.width - 1, static_cast<int>(std::ceil(c.x() + r)));
    const int y0 = std::max(0, static_cast<int>(std::floor(c.y() - r))),
              y1 = std::min(camera.height - 1, static_cast<int>(std::ceil(c.y() + r)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) <= r * r) model.at<uint8_t>(y, x) = 1;
  }

  // E3D over the data points; E2D over both silhouettes.
  cv::Mat data(camera.height, camera.width, CV_8U, cv::Scalar(0));
  double e3d = 0.0;
  int union_count = 0, xor_count = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const bool d = seg.mask.at(x, y) != 0 && frame.depth.at(x, y) > 0.0f;
      const bool m = model.at<uint8_t>(y, x) != 0;
      union_count += d || m;
      xor_count += d != m;
      out->model_pixels += m;
      if (!d) continue;
      data.at<uint8_t>(y, x) = 1;
      ++out->data_pixels;
      const Eigen::Vector3d p = camera.Unproject(x, y, frame.depth.at(x, y));
      double nearest = std::numeric_limits<double>::infinity();
      for (const SurfaceSphere& s : spheres) nearest = std::min(nearest, (p - s.center).norm() - s.radius);
      e3d += std::abs(nearest);
    }
  }
  if (out->data_pixels == 0) {
    out->note = "the hand blob has no valid depth";
    return Status::Ok();
  }
  // Distance (pixels) of every pixel to the nearest pixel of the other silhouette.
  cv::Mat to_data, to_model;
  cv::distanceTransform(1 - data, to_data, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(1 - model, to_model, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double model_to_data = 0.0, data_to_model = 0.0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (model.at<uint8_t>(y, x)) model_to_data += to_data.at<float>(y, x);
      if (data.at<uint8_t>(y, x)) data_to_model += out->model_pixels > 0 ? to_model.at<float>(y, x) : 0.0;
    }
  }
  out->scored = true;
  out->e3d_mm = 1000.0 * e3d / out->data_pixels;
  out->e2d_disagreement = union_count > 0 ? static_cast<double>(xor_count) / union_count : 0.0;
  out->e2d_model_to_data_px = out->model_pixels > 0 ? model_to_data / out->model_pixels : 0.0;
  out->e2d_data_to_model_px =
      out->model_pixels > 0 ? data_to_model / out->data_pixels : std::numeric_limits<double>::quiet_NaN();
  if (out->model_pixels == 0) {
    out->scored = false;
    out->note = "the tracked hand is not in view";
  }
  return Status::Ok();
}

void SummarizeFitQuality(FitQualityReport* report) {
  GH_CHECK(report != nullptr, "fit quality report is null");
  double e3d = 0, dis = 0, m2d = 0, d2m = 0;
  report->scored_frames = 0;
  for (const FitQualityFrame& f : report->frames) {
    if (!f.scored) continue;
    ++report->scored_frames;
    e3d += f.e3d_mm;
    dis += f.e2d_disagreement;
    m2d += f.e2d_model_to_data_px;
    d2m += f.e2d_data_to_model_px;
  }
  report->mean_e3d_mm = Mean(e3d, report->scored_frames);
  report->mean_e2d_disagreement = Mean(dis, report->scored_frames);
  report->mean_e2d_model_to_data_px = Mean(m2d, report->scored_frames);
  report->mean_e2d_data_to_model_px = Mean(d2m, report->scored_frames);
}

std::string FitQualityReportJson(const FitQualityReport& report) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["e3d_mm"] = number(report.mean_e3d_mm);
  j["e2d"] = {{"disagreement", number(report.mean_e2d_disagreement)},
              {"model_to_data_px", number(report.mean_e2d_model_to_data_px)},
              {"data_to_model_px", number(report.mean_e2d_data_to_model_px)}};
  j["frames"] = report.frames.size();
  j["scored_frames"] = report.scored_frames;
  nlohmann::json per_frame = nlohmann::json::array();
  for (const FitQualityFrame& f : report.frames) {
    nlohmann::json r = {{"frame", f.frame}, {"scored", f.scored}};
    if (f.scored) {
      r["e3d_mm"] = f.e3d_mm;
      r["e2d_disagreement"] = f.e2d_disagreement;
      r["e2d_model_to_data_px"] = f.e2d_model_to_data_px;
      r["e2d_data_to_model_px"] = f.e2d_data_to_model_px;
      r["data_pixels"] = f.data_pixels;
      r["model_pixels"] = f.model_pixels;
    } else {
      r["note"] = f.note;
    }
    per_frame.push_back(r);
  }
  j["per_frame"] = per_frame;
  return j.dump(2) + "\n";
}

Status EvaluateSequenceFitQuality(const SequenceReader& reader, const std::vector<PoseRecord>& records,
                                  const std::string& records_name, const FitQualityOptions& options,
                                  FitQualityReport* report) {
  *report = FitQualityReport();
  size_t next = 0;
  for (int i = 0; i < reader.info().frame_count; ++i) {
    while (next < records.size() && records[next].frame < i) ++next;
    FitQualityFrame f;
    f.frame = i;
    if (next >= records.size() || records[next].frame != i) {
      f.note = "no record in " + records_name;
    } else {
      Frame frame;
      GH_RETURN_IF_ERROR(reader.ReadFrame(i, &frame));
      GH_RETURN_IF_ERROR(EvaluateFitQuality(frame, records[next], options, &f));
    }
    report->frames.push_back(f);
  }
  SummarizeFitQuality(report);
  return Status::Ok();
}

}  // namespace gausshand

#include "gausshand/classic/classic_hands.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace gausshand {

bool ClassicHandsOptions::IsValid(std::string* error) const {
  std::string e;
  if (!tracker.IsValid(&e)) return Invalid(error, "tracker: " + e);
  if (!finder.IsValid(&e)) return Invalid(error, "finder: " + e);
  if (!identity.IsValid(&e)) return Invalid(error, "identity: " + e);
  if (recent_frames < 0) return Invalid(error, "recent_frames must be >= 0");
  if (!(claim_radius_m > 0)) return Invalid(error, "claim_radius_m must be > 0");
  if (!(split_depth_weight >= 0)) return Invalid(error, "split_depth_weight must be >= 0");
  return true;
}

Status ClassicHandsTracker::Create(const ClassicHandsOptions& options,
                                   std::unique_ptr<ClassicHandsTracker>* tracker) {
  GH_CHECK(tracker != nullptr, "tracker output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("classic hands options: " + error);
  tracker->reset(new ClassicHandsTracker(options));
  return Status::Ok();
}

ClassicHandsTracker::ClassicHandsTracker(const ClassicHandsOptions& options)
    : options_(options), identity_(options.identity) {}

ClassicHandsTracker::~ClassicHandsTracker() = default;

void ClassicHandsTracker::Reset() {
  identity_.Reset();
  trackers_.clear();
}

namespace {

// A candidate region's pixels as 3D points (camera frame), every `step`-th pixel in x and y.
void RegionPoints(const DepthImage& depth, const Camera& camera, const Image<uint8_t>& region, int step,
                  std::vector<Eigen::Vector3d>* points) {
  points->clear();
  for (int y = 0; y < depth.height; y += step)
    for (int x = 0; x < depth.width; x += step) {
      const float z = depth.at(x, y);
      if (region.at(x, y) && z > 0 && std::isfinite(z)) points->push_back(camera.Unproject(x, y, z));
    }
}

// Splits `region` among `centres` (camera frame): each valid pixel goes to the nearest.
std::vector<Image<uint8_t>> SplitRegion(const DepthImage& depth, const Camera& camera, const Image<uint8_t>& region,
                                        const std::vector<Eigen::Vector3d>& centres, double depth_weight) {
  const Eigen::Vector3d w(1.0, 1.0, depth_weight);
  std::vector<Image<uint8_t>> parts(centres.size(), Image<uint8_t>(depth.width, depth.height, 0));
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.at(x, y);
      if (!region.at(x, y) || !(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = camera.Unproject(x, y, z);
      size_t best = 0;
      for (size_t c = 1; c < centres.size(); ++c)
        if ((p - centres[c]).cwiseProduct(w).squaredNorm() < (p - centres[best]).cwiseProduct(w).squaredNorm()) best = c;
      parts[best].at(x, y) = 1;
    }
  return parts;
}

}  // namespace

Status ClassicHandsTracker::Track(const Frame& frame, ClassicHandsResult* result) {
  GH_CHECK(result != nullptr, "result is null");
  const DepthImage* planes = frame.removed_by_planes.empty() ? nullptr : &frame.removed_by_planes;
  GH_RETURN_IF_ERROR(
      finder_.Find(frame.depth, frame.depth_camera, options_.finder, {}, &finding_, planes));
  ClassicHandsResult out;
  out.hands_found = static_cast<int>(finding_.hands.size());
  const DepthImage& depth = frame.depth;
  const Camera& camera = frame.depth_camera;

  // Candidate regions: the hands found, and the candidate clusters without one (a hand the
  // segmenter did not take, e.g. one crossed in front of the other, whose contour the slab
  // and the wrist cut then find).
  std::vector<Image<uint8_t>> regions;
  std::vector<bool> cluster_has_hand(finding_.clusters.size(), false);
  for (const FoundHand& f : finding_.hands) {
    regions.push_back(f.segmentation.mask);
    if (f.cluster >= 0 && f.cluster < static_cast<int>(cluster_has_hand.size())) cluster_has_hand[f.cluster] = true;
  }
  for (size_t c = 0; c < finding_.clusters.size(); ++c) {
    if (cluster_has_hand[c] || finding_.clusters[c].area_m2 < options_.finder.min_cluster_area_m2) continue;
    Image<uint8_t> mask(depth.width, depth.height, 0);
    for (size_t i = 0; i < mask.data.size(); ++i) mask.data[i] = finding_.cluster_labels.data[i] == static_cast<int>(c);
    regions.push_back(std::move(mask));
  }
  // Touching or overlapping hands that came as one region: the hands followed until
  // recently (seen within the last recent_frames) that lie on a region (a point of it within
  // claim_radius_m of their predicted palm) share its pixels, each pixel to the nearest
  // prediction.
  std::vector<Eigen::Vector3d> predictions;
  for (const HandTrack& t : identity_.hands())
    if (t.frames_unseen <= options_.recent_frames)
      predictions.push_back(t.position_m + options_.identity.velocity_damping * t.velocity_m);
  if (predictions.size() >= 2) {
    std::vector<Image<uint8_t>> split;
    std::vector<Eigen::Vector3d> points;
    for (Image<uint8_t>& region : regions) {
      RegionPoints(depth, camera, region, 2, &points);
      std::vector<Eigen::Vector3d> claims;
      for (const Eigen::Vector3d& c : predictions) {
        double nearest = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& p : points) nearest = std::min(nearest, (p - c).squaredNorm());
        if (nearest < options_.claim_radius_m * options_.claim_radius_m) claims.push_back(c);
      }
      if (claims.size() < 2) {
        split.push_back(std::move(region));
        continue;
      }
      for (Image<uint8_t>& part : SplitRegion(depth, camera, region, claims, options_.split_depth_weight)) split.push_back(std::move(part));
    }
    regions = std::move(split);
  }

  // Contours (as right hands; renamed below once labelled): they give the palms the
  // identities follow and the shape evidence for the labels. At most max_hands, the largest.
  std::vector<ContourHand> contours;
  for (const Image<uint8_t>& region : regions) {
    ContourHandOptions contour_options = options_.tracker.contour;
    contour_options.handedness = Handedness::kRight;
    ContourHand hand;
    GH_RETURN_IF_ERROR(detector_.Detect(depth, camera, contour_options, &hand, &region));
    if (hand.found) contours.push_back(std::move(hand));
  }
  std::stable_sort(contours.begin(), contours.end(),
                   [](const ContourHand& a, const ContourHand& b) { return a.pixel_count > b.pixel_count; });
  if (static_cast<int>(contours.size()) > options_.finder.max_hands) contours.resize(options_.finder.max_hands);
  std::vector<HandObservation> observations(contours.size());
  for (size_t i = 0; i < contours.size(); ++i) {
    HandObservation& o = observations[i];
    o.centroid_m = contours[i].palm_m;
    o.right_log_odds = contours[i].right_log_odds;
    // Where the contour leaves the image, the forearm does (image x is camera x).
    if (contours[i].touches_border)
      o.forearm_direction = Eigen::Vector3d(contours[i].wrist_direction.x(), contours[i].wrist_direction.y(), 0);
  }
  identity_.Update(observations);

  // One gesture tracker per live identity.
  for (auto it = trackers_.begin(); it != trackers_.end();) {
    const std::vector<HandTrack>& tracks = identity_.hands();
    const bool live = std::any_of(tracks.begin(), tracks.end(), [&](const HandTrack& t) { return t.id == it->first; });
    it = live ? std::next(it) : trackers_.erase(it);
  }
  for (const HandTrack& track : identity_.hands()) {
    std::unique_ptr<ClassicTracker>& tracker = trackers_[track.id];
    if (!tracker) GH_RETURN_IF_ERROR(ClassicTracker::Create(options_.tracker, &tracker));
    ContourHand hand;
    if (track.observation >= 0) {
      hand = std::move(contours[track.observation]);
      if (track.handedness != Handedness::kRight) NameContourFingers(options_.tracker.contour, track.handedness, &hand);
    }
    ClassicHandResult h;
    h.id = track.id;
    h.handedness = track.handedness;
    h.seen = track.observation >= 0;
    tracker->Step(frame, std::move(hand), track.id, &h.result);
    if (!track.established) continue;
    out.events.insert(out.events.end(), h.result.events.begin(), h.result.events.end());
    out.hands.push_back(std::move(h));
  }
  *result = std::move(out);
  return Status::Ok();
}

}  // namespace gausshand

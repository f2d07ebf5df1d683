#include "gausshand/tracker/multi_hand.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "gausshand/core/shipped_models.h"
#include "tracker_impl.h"

namespace gausshand {

bool MultiHandOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("multi-hand options: ") + m); };
  if (!tracker.IsValid(error)) return false;
  if (!finder.IsValid(error)) return false;
  if (!identity.IsValid(error)) return false;
  if (max_hands < 1 || max_hands > 8) return fail("max_hands must be in [1, 8]");
  if (handedness_frames < 0) return fail("handedness_frames must be >= 0");
  if (!(model_evidence_weight >= 0 && std::isfinite(model_evidence_weight)))
    return fail("model_evidence_weight must be finite and >= 0");
  return true;
}

namespace {

double Milliseconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

double LogOdds(double p) {
  const double q = std::clamp(p, 0.02, 0.98);
  return std::log(q / (1.0 - q));
}

// Where a tracked hand's wrist and centre are (for the hand finder's wrist cut and
// continuity), from its last result.
WristHint HintFrom(const TrackResult& r) {
  WristHint h;
  h.wrist_m = r.joints.positions[kWrist];
  const Eigen::Vector3d to_middle = r.joints.positions[kMiddleMetacarpal] - h.wrist_m;
  if (to_middle.norm() > 1e-6) h.direction = to_middle.normalized();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : r.joints.positions) centre += p;
  h.hand_centre_m = centre / kNumJoints;
  return h;
}

// A posed hand as capsules: the bones between its joints with the joints' radii, and the
// forearm (`forearm_m` behind the wrist, radius `forearm_radius_m`).
struct Capsule {
  Eigen::Vector3d a, b;
  double ra, rb;
};

std::vector<Capsule> HandCapsules(const HandJoints& j, double forearm_m, double forearm_radius_m) {
  std::vector<Capsule> c;
  const auto& p = j.positions;
  const auto& r = j.radii;
  auto add = [&](int a, int b) { c.push_back({p[a], p[b], r[a], r[b]}); };
  for (int base : {kThumbMetacarpal, kIndexMetacarpal, kMiddleMetacarpal, kRingMetacarpal, kLittleMetacarpal}) {
    add(kWrist, base);
    const int last = base == kThumbMetacarpal ? kThumbTip : base + 4;
    for (int k = base; k < last; ++k) add(k, k + 1);
  }
  add(kWrist, kPalm);
  add(kIndexProximal, kLittleProximal);  // across the knuckles: the palm's width
  const Eigen::Vector3d along = p[kMiddleMetacarpal] - p[kWrist];
  if (along.norm() > 1e-6)
    c.push_back({p[kWrist], p[kWrist] - forearm_m * along.normalized(), forearm_radius_m, forearm_radius_m});
  return c;
}

// Distance from `x` to the capsules' surface (negative inside).
double CapsuleDistance(const std::vector<Capsule>& capsules, const Eigen::Vector3d& x) {
  double best = std::numeric_limits<double>::infinity();
  for (const Capsule& c : capsules) {
    const Eigen::Vector3d ab = c.b - c.a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((x - c.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (x - (c.a + t * ab)).norm() - (c.ra + t * (c.rb - c.ra)));
  }
  return best;
}

// One hand of this frame before identities: its centroid and pixels (working resolution),
// and the active track whose model owns it (-1: none, a detection of its own).
struct Candidate {
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  std::vector<int> pixels;
  int owner = -1;
  bool from_model = false;  // its pixels are those its owner's model took (not a detection)
};

Eigen::Vector3d BackProject(const Camera& c, int p, float z) {
  const int x = p % c.width, y = p / c.width;
  return {(x - c.cx) * z / c.fx, (y - c.cy) * z / c.fy, z};
}

}  // namespace

struct MultiHandTracker::Impl {
  MultiHandOptions options;
  HandModel right_model, left_model;
  std::shared_ptr<const RandomForest> forest;
  HandFinder finder;
  HandIdentityTracker identity;
  HandFinding finding;
  // Per identity: a tracker per handedness (created when first needed) and the last result.
  struct Slot {
    std::unique_ptr<Tracker> trackers[2];  // [0] right, [1] left
    bool has_last = false;
    TrackResult last;
    int frames_since_tracked = 1000;  // frames since its last tracked frame (1: the last one)
    bool has_previous = false;        // previous_joints: the tracked frame before `last`, consecutive
    HandJoints previous_joints;
    Handedness last_model = Handedness::kRight;
    long last_run[2] = {-1, -1};  // the frame each tracker last ran on
  };
  std::map<int, Slot> slots;
  Frame hand_frame;
  DepthImage no_planes;  // all zero: "through plane removal, nothing removed"
  std::vector<int8_t> owner;  // per working pixel: the active hand whose model is nearest, -1 none
  std::vector<Candidate> candidates;
  long frame_index = 0;

  // Moves the per-id state with the identity tracker's id changes (HandIdentityTracker::renamed).
  void ApplyRenames();

  // The hands of this frame (candidates) from the hand finding and the active tracks'
  // models: the models competing for pixels split a detection two of them share and give
  // a track the finder missed (hands touching, crossing) its own pixels.
  void MakeCandidates(const Frame& working, const std::vector<HandJoints>& active);

  explicit Impl(const MultiHandOptions& o) : options(o), identity(o.identity) {}
  Status TrackerFor(Slot* slot, Handedness h, Tracker** out);
};

MultiHandTracker::MultiHandTracker() = default;
MultiHandTracker::~MultiHandTracker() = default;

Status MultiHandTracker::Create(const HandModel& right_model, const MultiHandOptions& options,
                                std::shared_ptr<const RandomForest> forest, std::unique_ptr<MultiHandTracker>* out) {
  GH_CHECK(out != nullptr, "multi-hand tracker output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!right_model.IsValid(&error)) return Status::Error("hand model '" + right_model.name + "': " + error);
  if (right_model.skeleton.handedness != Handedness::kRight)
    return Status::Error("hand model '" + right_model.name + "': the multi-hand tracker needs a right-hand model");
  if (options.tracker.guidance.enabled && forest == nullptr) {
    const std::string path = options.tracker.guidance.forest_path.empty() ? ShippedModelPath("forest.bin")
                                                                          : options.tracker.guidance.forest_path;
    auto loaded = std::make_shared<RandomForest>();
    GH_RETURN_IF_ERROR(RandomForest::Load(path, loaded.get()));
    forest = std::move(loaded);
  }
  std::unique_ptr<MultiHandTracker> t(new MultiHandTracker());
  t->impl_ = std::make_unique<Impl>(options);
  t->impl_->options.finder.segmentation = options.tracker.segmentation;
  t->impl_->right_model = right_model;
  t->impl_->left_model = MirrorModel(right_model);
  t->impl_->forest = std::move(forest);
  // A first tracker checks the model and options now rather than on the first hand.
  Impl::Slot probe;
  Tracker* unused = nullptr;
  GH_RETURN_IF_ERROR(t->impl_->TrackerFor(&probe, Handedness::kRight, &unused));
  *out = std::move(t);
  return Status::Ok();
}

Status MultiHandTracker::Impl::TrackerFor(Slot* slot, Handedness h, Tracker** out) {
  std::unique_ptr<Tracker>& t = slot->trackers[h == Handedness::kRight ? 0 : 1];
  if (!t) {
    TrackerOptions hand_options = options.tracker;
    hand_options.open_hand_starts = options.open_hand_starts;
    GH_RETURN_IF_ERROR(Tracker::Create(h == Handedness::kRight ? right_model : left_model, hand_options, forest, &t));
  }
  *out = t.get();
  return Status::Ok();
}

const HandFinding& MultiHandTracker::last_finding() const { return impl_->finding; }

void MultiHandTracker::Reset() {
  impl_->identity.Reset();
  impl_->slots.clear();
  impl_->frame_index = 0;
}

void MultiHandTracker::Impl::ApplyRenames() {
  for (const IdRename& r : identity.renamed()) {
    auto from = slots.find(r.from);
    if (from == slots.end()) continue;
    Slot moved = std::move(from->second);
    slots.erase(from);
    slots[r.to] = std::move(moved);  // the state of `to` was stale: its hand is this one
  }
}

void MultiHandTracker::Impl::MakeCandidates(const Frame& working, const std::vector<HandJoints>& active) {
  const Camera& cam = working.depth_camera;
  const std::vector<float>& z = working.depth.data;
  const int w = cam.width, h = cam.height;
  owner.assign(z.size(), -1);
  candidates.clear();
  // Ownership: each pixel of a cluster near an active model goes to the nearest model
  // within `kOwnGateM` of its surface.
  constexpr double kOwnGateM = 0.03;
  std::vector<std::vector<Capsule>> capsules;
  std::vector<std::array<int, 4>> boxes;  // x0, y0, x1, y1 of each model's projection, widened
  for (const HandJoints& joints : active) {
    capsules.push_back(HandCapsules(joints, 0.12, 0.03));
    std::array<int, 4> box = {w, h, -1, -1};
    for (const Capsule& c : capsules.back())
      for (const Eigen::Vector3d& q : {c.a, c.b}) {
        if (q.z() < 0.05) continue;
        const Eigen::Vector2d u = cam.Project(q);
        box[0] = std::min(box[0], static_cast<int>(u.x()) - 20), box[1] = std::min(box[1], static_cast<int>(u.y()) - 20);
        box[2] = std::max(box[2], static_cast<int>(u.x()) + 20), box[3] = std::max(box[3], static_cast<int>(u.y()) + 20);
      }
    boxes.push_back({std::max(box[0], 0), std::max(box[1], 0), std::min(box[2], w - 1), std::min(box[3], h - 1)});
  }
  // Decided on the even pixels, each for its 2x2 block (a quarter of the distances).
  std::vector<uint8_t> decided(z.size(), 0);
  for (size_t k = 0; k < active.size(); ++k)
    for (int y = boxes[k][1] & ~1; y <= boxes[k][3]; y += 2)
      for (int x = boxes[k][0] & ~1; x <= boxes[k][2]; x += 2) {
        const int p = y * w + x;
        if (decided[p]) continue;
        decided[p] = 1;
        // The block's first pixel in a cluster stands for it.
        int q = -1;
        for (int k2 = 0; k2 < 4 && q < 0; ++k2) {
          const int xx = x + (k2 & 1), yy = y + (k2 >> 1);
          if (xx < w && yy < h && z[yy * w + xx] > 0.0f && finding.cluster_labels.data[yy * w + xx] >= 0) q = yy * w + xx;
        }
        if (q < 0) continue;
        const Eigen::Vector3d point = BackProject(cam, q, z[q]);
        double best = kOwnGateM;
        int8_t who = -1;
        for (size_t j = 0; j < active.size(); ++j) {
          const double d = CapsuleDistance(capsules[j], point);
          if (d < best) best = d, who = static_cast<int8_t>(j);
        }
        if (who < 0) continue;
        for (int k2 = 0; k2 < 4; ++k2) {
          const int xx = x + (k2 & 1), yy = y + (k2 >> 1);
          if (xx < w && yy < h && z[yy * w + xx] > 0.0f && finding.cluster_labels.data[yy * w + xx] >= 0)
            owner[yy * w + xx] = who;
        }
      }
  auto make = [&](const std::vector<int>& pixels, int who, bool from_model) {
    Candidate c;
    c.pixels = pixels;
    c.owner = who;
    c.from_model = from_model;
    for (int p : pixels) c.centroid_m += BackProject(cam, p, z[p]);
    c.centroid_m /= std::max<size_t>(1, pixels.size());
    candidates.push_back(std::move(c));
  };
  std::vector<uint8_t> covered(active.size(), 0);
  std::vector<int> pixels;
  for (const FoundHand& f : finding.hands) {
    pixels.clear();
    std::vector<int> count(active.size(), 0);
    for (int p = 0; p < w * h; ++p)
      if (f.segmentation.mask.data[p]) {
        pixels.push_back(p);
        if (owner[p] >= 0) ++count[owner[p]];
      }
    std::vector<int> owners;
    for (size_t k = 0; k < active.size(); ++k)
      if (count[k] >= 0.2 * pixels.size()) owners.push_back(static_cast<int>(k));
    if (owners.size() < 2) {  // one hand (or a new one)
      if (owners.size() == 1) covered[owners[0]] = 1;
      make(pixels, owners.size() == 1 ? owners[0] : -1, false);
      continue;
    }
    for (int k : owners) {  // two models share it: each takes its own pixels
      covered[k] = 1;
      std::vector<int> mine;
      for (int p : pixels)
        if (owner[p] == k) mine.push_back(p);
      make(mine, k, true);
    }
  }
  // Active hands the finder did not find (merged with the other into one region it did not
  // take for a hand): their own pixels, when there are enough.
  constexpr int kMinOwnedPixels = 150;
  for (size_t k = 0; k < active.size(); ++k) {
      if (covered[k]) continue;
      pixels.clear();
      for (int p = 0; p < w * h; ++p)
        if (owner[p] == static_cast<int>(k)) pixels.push_back(p);
      if (static_cast<int>(pixels.size()) >= kMinOwnedPixels) make(pixels, static_cast<int>(k), true);
    }
  if (static_cast<int>(candidates.size()) > options.max_hands) candidates.resize(options.max_hands);
}

MultiTrackResult MultiHandTracker::track(const Frame& input) {
  const auto start = std::chrono::steady_clock::now();
  const double cpu0 = tracker_internal::ThreadCpuMs();
  MultiTrackResult out;
  Impl& m = *impl_;
  out.status = input.Validate();
  if (!out.status.ok()) return out;
  Frame reduced_frame;
  bool reduced = false;
  out.status = ReduceToWorkingResolution(input, m.options.tracker, &reduced_frame, &reduced);
  if (!out.status.ok()) return out;
  const Frame& working = reduced ? reduced_frame : input;

  // Hands, with the tracked hands' last wrists as hints.
  std::vector<WristHint> hints;
  for (const auto& [id, slot] : m.slots)
    if (slot.has_last && slot.last.tracked) hints.push_back(HintFrom(slot.last));
  HandFinderOptions finder_options = m.options.finder;
  finder_options.max_hands = m.options.max_hands;
  out.status = m.finder.Find(working.depth, working.depth_camera, finder_options, hints, &m.finding,
                             working.removed_by_planes.empty() ? nullptr : &working.removed_by_planes);
  if (!out.status.ok()) return out;

  // Active hands: tracked within the last kActiveFrames frames (0.1 s at 30 fps); their
  // last tracked poses compete
  // for this frame's pixels.
  constexpr int kActiveFrames = 3;
  std::vector<HandJoints> active;  // where their joints are predicted (constant velocity)
  for (auto& [id, slot] : m.slots) {
    ++slot.frames_since_tracked;
    if (!(slot.has_last && slot.last.tracked && slot.frames_since_tracked <= kActiveFrames)) continue;
    HandJoints predicted = slot.last.joints;
    if (slot.has_previous && slot.frames_since_tracked == 1)
      for (int j = 0; j < kNumJoints; ++j)
        predicted.positions[j] += slot.last.joints.positions[j] - slot.previous_joints.positions[j];
    active.push_back(predicted);
  }
  m.MakeCandidates(working, active);

  // This frame's model evidence comes from tracking, after the assignment; the identities
  // are updated first with the place and shape rules only, then the evidence is added.
  std::vector<HandObservation> observations(m.candidates.size());
  for (size_t i = 0; i < m.candidates.size(); ++i) observations[i].centroid_m = m.candidates[i].centroid_m;
  m.identity.Update(observations);
  m.ApplyRenames();
  out.finding_ms = Milliseconds(start);
  ++m.frame_index;

  for (size_t i = 0; i < m.candidates.size(); ++i) {
    const HandTrack* track = m.identity.TrackOf(static_cast<int>(i));
    if (track == nullptr) continue;
    Impl::Slot& slot = m.slots[track->id];
    // The working frame without the other hands' pixels: those of the other candidates,
    // and those the other active models own.
    m.hand_frame = working;
    // Marked as through plane removal already (no plane removed: all zero), so that the
    // hand's tracker does not look for planes again (ReduceToWorkingResolution).
    if (m.hand_frame.removed_by_planes.empty()) {
      if (m.no_planes.width != working.depth.width || m.no_planes.height != working.depth.height)
        m.no_planes = DepthImage(working.depth.width, working.depth.height, 0.0f);
      m.hand_frame.removed_by_planes = m.no_planes;
    }
    std::vector<float>& depth = m.hand_frame.depth.data;
    for (size_t k = 0; k < m.candidates.size(); ++k)
      if (k != i)
        for (int p : m.candidates[k].pixels) depth[p] = 0.0f;
    const int own = m.candidates[i].owner;
    for (size_t p = 0; p < depth.size(); ++p)
      if (m.owner[p] >= 0 && m.owner[p] != own) depth[p] = 0.0f;
    if (m.candidates[i].from_model) {
      // A hand its model found: of the regions it is in, only the pixels its model owns
      // (the rest is the other hand, touching it, that no model owns yet).
      std::vector<uint8_t> in_region(m.finding.clusters.size(), 0);
      for (int p : m.candidates[i].pixels)
        if (m.finding.cluster_labels.data[p] >= 0) in_region[m.finding.cluster_labels.data[p]] = 1;
      for (size_t p = 0; p < depth.size(); ++p) {
        const int c = m.finding.cluster_labels.data[p];
        if (c >= 0 && in_region[c] && m.owner[p] != own) depth[p] = 0.0f;
      }
    }
    for (int p : m.candidates[i].pixels) depth[p] = working.depth.data[p];
    const bool deciding = track->frames_seen <= m.options.handedness_frames;
    TrackResult results[2];
    bool ran[2] = {false, false};
    for (Handedness h : {Handedness::kRight, Handedness::kLeft}) {
      const int k = h == Handedness::kRight ? 0 : 1;
      if (!deciding && h != track->handedness) continue;
      Tracker* tracker = nullptr;
      out.status = m.TrackerFor(&slot, h, &tracker);
      if (!out.status.ok()) return out;
      // A tracker that did not run on the frame before (its hand was not found, or the id
      // was taken over by re-identification) holds a pose of another time, maybe of the
      // other hand: it starts over from this frame's hand.
      if (slot.last_run[k] >= 0 && slot.last_run[k] != m.frame_index - 1) tracker->Reset();
      slot.last_run[k] = m.frame_index;
      results[k] = tracker->Track(m.hand_frame);
      ran[k] = true;
      if (!results[k].status.ok()) {
        out.status = results[k].status;
        return out;
      }
    }
    double evidence = 0.0;
    if (ran[0] && ran[1])
      evidence = m.options.model_evidence_weight * (LogOdds(results[0].confidence) - LogOdds(results[1].confidence));
    // The model evidence goes to the identity after every hand is tracked (AddModelEvidence).
    observations[i].right_log_odds = evidence;
    HandTrackResult hand;
    hand.id = track->id;
    hand.handedness = track->handedness;
    const int chosen = ran[track->handedness == Handedness::kRight ? 0 : 1] ? (track->handedness == Handedness::kRight ? 0 : 1)
                                                                           : (ran[0] ? 0 : 1);
    hand.result = results[chosen];
    // An untracked frame's pose is not a prediction: the last tracked one stays.
    if (hand.result.tracked) {
      slot.has_previous = slot.has_last && slot.last.tracked && slot.frames_since_tracked == 1;
      if (slot.has_previous) slot.previous_joints = slot.last.joints;
      slot.frames_since_tracked = 0;
    }
    if (hand.result.tracked || !slot.has_last) slot.last = hand.result;
    slot.has_last = true;
    if (!m.options.report_established_only || track->established) out.hands.push_back(std::move(hand));
  }
  m.identity.AddModelEvidence(observations);
  out.hands_found = static_cast<int>(m.candidates.size());
  // Labels may have changed with the evidence.
  for (HandTrackResult& h : out.hands)
    for (const HandTrack& t : m.identity.hands())
      if (t.id == h.id) h.handedness = t.handedness;
  // Slots of identities that are gone.
  for (auto it = m.slots.begin(); it != m.slots.end();) {
    bool alive = false;
    for (const HandTrack& t : m.identity.hands()) alive = alive || t.id == it->first;
    it = alive ? std::next(it) : m.slots.erase(it);
  }
  std::sort(out.hands.begin(), out.hands.end(), [](const HandTrackResult& a, const HandTrackResult& b) { return a.id < b.id; });
  out.total_ms = Milliseconds(start);
  out.cpu_ms = tracker_internal::ThreadCpuMs() - cpu0;
  return out;
}

}  // namespace gausshand

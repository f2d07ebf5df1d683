#include "gausshand/tracker/multi_hand.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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
    Handedness last_model = Handedness::kRight;
  };
  std::map<int, Slot> slots;
  Frame hand_frame;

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
  if (!t)
    GH_RETURN_IF_ERROR(Tracker::Create(h == Handedness::kRight ? right_model : left_model, options.tracker, forest, &t));
  *out = t.get();
  return Status::Ok();
}

const HandFinding& MultiHandTracker::last_finding() const { return impl_->finding; }

void MultiHandTracker::Reset() {
  impl_->identity.Reset();
  impl_->slots.clear();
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
  out.hands_found = static_cast<int>(m.finding.hands.size());

  // This frame's model evidence comes from tracking, after the assignment; the identities
  // are updated first with the place and shape rules only, then the evidence is added.
  std::vector<HandObservation> observations(m.finding.hands.size());
  for (size_t i = 0; i < m.finding.hands.size(); ++i) {
    const HandSegmentation& seg = m.finding.hands[i].segmentation;
    observations[i].centroid_m = seg.centroid_m;
  }
  m.identity.Update(observations);
  out.finding_ms = Milliseconds(start);

  for (size_t i = 0; i < m.finding.hands.size(); ++i) {
    const HandTrack* track = m.identity.TrackOf(static_cast<int>(i));
    if (track == nullptr) continue;
    Impl::Slot& slot = m.slots[track->id];
    // The working frame without the other hands' pixels.
    m.hand_frame = working;
    for (size_t k = 0; k < m.finding.hands.size(); ++k) {
      if (k == i) continue;
      const Image<uint8_t>& other = m.finding.hands[k].segmentation.mask;
      for (size_t p = 0; p < other.data.size(); ++p)
        if (other.data[p]) m.hand_frame.depth.data[p] = 0.0f;
    }
    const bool deciding = track->frames_seen <= m.options.handedness_frames;
    TrackResult results[2];
    bool ran[2] = {false, false};
    for (Handedness h : {Handedness::kRight, Handedness::kLeft}) {
      const int k = h == Handedness::kRight ? 0 : 1;
      if (!deciding && h != track->handedness) continue;
      Tracker* tracker = nullptr;
      out.status = m.TrackerFor(&slot, h, &tracker);
      if (!out.status.ok()) return out;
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
    // Feed the model evidence to the identity (its next update decays and adds it).
    observations[i].right_log_odds = evidence;
    HandTrackResult hand;
    hand.id = track->id;
    hand.handedness = track->handedness;
    const int chosen = ran[track->handedness == Handedness::kRight ? 0 : 1] ? (track->handedness == Handedness::kRight ? 0 : 1)
                                                                           : (ran[0] ? 0 : 1);
    hand.result = results[chosen];
    slot.last = hand.result;
    slot.has_last = true;
    if (!m.options.report_established_only || track->established) out.hands.push_back(std::move(hand));
  }
  m.identity.AddModelEvidence(observations);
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

#include "gausshand/hands/identity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "gausshand/core/assignment.h"
#include "gausshand/core/status.h"

namespace gausshand {

bool HandIdentityOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { return Invalid(error, std::string("hand identity options: ") + m); };
  if (!(gate_m > 0)) return fail("gate_m must be positive");
  if (keep_unseen_frames < 0) return fail("keep_unseen_frames must be >= 0");
  if (established_after < 1) return fail("established_after must be >= 1");
  if (!(velocity_damping >= 0 && velocity_damping <= 1)) return fail("velocity_damping must be in [0, 1]");
  if (label_frames < 1) return fail("label_frames must be >= 1");
  if (!(rule_weight >= 0 && std::isfinite(rule_weight))) return fail("rule_weight must be finite and >= 0");
  if (remember_frames < 0) return fail("remember_frames must be >= 0");
  return true;
}

HandIdentityTracker::HandIdentityTracker(const HandIdentityOptions& options) : options_(options) {
  std::string error;
  GH_CHECK(options_.IsValid(&error), error);
}

void HandIdentityTracker::Reset() {
  tracks_.clear();
  remembered_.clear();
  renamed_.clear();
  next_id_ = 0;
}

const HandTrack* HandIdentityTracker::TrackOf(int observation) const {
  for (const HandTrack& t : tracks_)
    if (t.observation == observation && observation >= 0) return &t;
  return nullptr;
}

void HandIdentityTracker::Assign(const std::vector<HandObservation>& observations,
                                 std::vector<int>* track_of_observation) const {
  const size_t n = observations.size(), m = tracks_.size();
  track_of_observation->assign(n, -1);
  if (n == 0 || m == 0) return;
  std::vector<std::vector<double>> cost(n, std::vector<double>(m));
  for (size_t i = 0; i < n; ++i)
    for (size_t t = 0; t < m; ++t) {
      const HandTrack& track = tracks_[t];
      // Unseen tracks are expected where they were last seen (their velocity is stale).
      Eigen::Vector3d predicted = track.position_m;
      if (track.frames_unseen == 0) predicted += options_.velocity_damping * track.velocity_m;
      cost[i][t] = (observations[i].centroid_m - predicted).norm();
    }
  *track_of_observation = GatedAssignment(cost, options_.gate_m);
}

void HandIdentityTracker::Update(const std::vector<HandObservation>& observations) {
  renamed_.clear();
  std::vector<int> track_of;
  Assign(observations, &track_of);
  for (HandTrack& t : tracks_) t.observation = -1;
  for (size_t i = 0; i < observations.size(); ++i) {
    const Eigen::Vector3d& c = observations[i].centroid_m;
    if (track_of[i] >= 0) {
      HandTrack& t = tracks_[track_of[i]];
      t.velocity_m = t.frames_unseen == 0 ? Eigen::Vector3d(c - t.position_m) : Eigen::Vector3d::Zero();
      t.position_m = c;
      t.observation = static_cast<int>(i);
      continue;
    }
    HandTrack t;
    t.id = next_id_++;
    t.position_m = c;
    t.observation = static_cast<int>(i);
    tracks_.push_back(t);
  }
  // While an id may be taken over (remembered, or of a decided track unseen now), a new
  // track is established only with its label decided.
  bool may_take = !remembered_.empty();
  for (const HandTrack& t : tracks_) may_take = may_take || (t.observation < 0 && !Deciding(t));
  std::vector<int> decided_now;  // ids whose label is decided with this frame
  for (HandTrack& t : tracks_) {
    if (t.observation >= 0) {
      ++t.frames_seen;
      t.frames_unseen = 0;
      if (t.frames_seen >= options_.established_after && !(may_take && Deciding(t))) t.established = true;
      if (t.frames_seen == options_.label_frames + 1) decided_now.push_back(t.id);
    } else {
      ++t.frames_unseen;
    }
  }
  for (HandTrack& t : remembered_) ++t.frames_unseen;
  remembered_.erase(std::remove_if(remembered_.begin(), remembered_.end(),
                                   [&](const HandTrack& t) {
                                     return t.frames_unseen > options_.keep_unseen_frames + options_.remember_frames;
                                   }),
                    remembered_.end());
  for (const HandTrack& t : tracks_)
    if (t.frames_unseen > options_.keep_unseen_frames && options_.remember_frames > 0 && t.established && !Deciding(t))
      remembered_.push_back(t);
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const HandTrack& t) { return t.frames_unseen > options_.keep_unseen_frames; }),
                tracks_.end());
  ApplyRules(observations);
  Reidentify(decided_now);
  Label();
}

void HandIdentityTracker::Reidentify(const std::vector<int>& decided_now) {
  // A label just decided is its evidence's (not the one it may have been shown).
  for (HandTrack& t : tracks_)
    if (std::find(decided_now.begin(), decided_now.end(), t.id) != decided_now.end())
      t.handedness = t.right_log_odds >= 0 ? Handedness::kRight : Handedness::kLeft;
  for (size_t i = 0; i < tracks_.size(); ++i) {
    HandTrack& s = tracks_[i];
    if (s.observation < 0 || Deciding(s)) continue;
    auto same = [&](const HandTrack& t) { return t.handedness == s.handedness && !Deciding(t); };
    // A remembered id of its label, else that of an older live track of its label not seen now.
    int taken = -1;
    bool established = false;
    auto r = std::find_if(remembered_.begin(), remembered_.end(), same);
    if (r != remembered_.end()) {
      taken = r->id, established = r->established;
      remembered_.erase(r);
    } else {
      auto u = std::find_if(tracks_.begin(), tracks_.end(),
                            [&](const HandTrack& t) { return t.observation < 0 && t.id < s.id && same(t); });
      if (u != tracks_.end()) {
        taken = u->id, established = u->established;
        renamed_.push_back({s.id, taken});
        s.id = taken;
        s.established = s.established || established;
        tracks_.erase(u);
        break;  // `s` has moved; one such re-identification per frame
      }
    }
    if (taken < 0) continue;
    renamed_.push_back({s.id, taken});
    s.id = taken;
    s.established = s.established || established;
  }
  std::sort(tracks_.begin(), tracks_.end(), [](const HandTrack& a, const HandTrack& b) { return a.id < b.id; });
}

void HandIdentityTracker::ApplyRules(const std::vector<HandObservation>& observations) {
  // The user's right is the image's left when the camera faces the user.
  const double right_side = options_.camera_faces_user ? -1.0 : 1.0;
  std::vector<HandTrack*> seen;
  for (HandTrack& t : tracks_)
    if (t.observation >= 0) seen.push_back(&t);
  auto deciding = [&](const HandTrack* t) { return Deciding(*t); };
  for (HandTrack* t : seen) {
    if (!deciding(t)) continue;
    const HandObservation& o = observations[t->observation];
    double evidence = o.right_log_odds;
    if (o.forearm_direction.squaredNorm() > 0.25) {
      // Shape rule: the forearm leaves towards its own shoulder.
      const double x = o.forearm_direction.normalized().x();
      if (std::abs(x) > 0.3) evidence += (x * right_side > 0 ? 1.0 : -1.0) * options_.rule_weight;
    }
    t->right_log_odds += evidence;
  }
  if (seen.size() == 2) {
    // Place rule: each hand on its own side.
    const double dx = seen[0]->position_m.x() - seen[1]->position_m.x();
    const double first_right = (dx * right_side > 0 ? 1.0 : -1.0) * options_.rule_weight;
    if (deciding(seen[0])) seen[0]->right_log_odds += first_right;
    if (deciding(seen[1])) seen[1]->right_log_odds -= first_right;
  }
}

void HandIdentityTracker::AddModelEvidence(const std::vector<HandObservation>& observations) {
  for (HandTrack& t : tracks_)
    if (t.observation >= 0 && t.observation < static_cast<int>(observations.size()) &&
        Deciding(t))
      t.right_log_odds += observations[t.observation].right_log_odds;
  Label();
}

void HandIdentityTracker::Label() {
  std::vector<HandTrack*> seen;
  for (HandTrack& t : tracks_) {
    if (Deciding(t))
      t.handedness = t.right_log_odds >= 0 ? Handedness::kRight : Handedness::kLeft;
    if (t.observation >= 0) seen.push_back(&t);
  }
  // Two hands in view at once are one of each.
  if (seen.size() != 2 || seen[0]->handedness != seen[1]->handedness) return;
  const bool decided0 = !Deciding(*seen[0]);
  const bool decided1 = !Deciding(*seen[1]);
  HandTrack* gives_way;
  if (decided0 != decided1) gives_way = decided0 ? seen[1] : seen[0];
  else gives_way = std::abs(seen[0]->right_log_odds) < std::abs(seen[1]->right_log_odds) ? seen[0] : seen[1];
  gives_way->handedness = gives_way->handedness == Handedness::kRight ? Handedness::kLeft : Handedness::kRight;
  // A track still deciding is only shown the other label: its own evidence goes on (it
  // may be the other hand's track found again, to be re-identified by its label). A
  // decided track's evidence follows, so that the label holds.
  if (Deciding(*gives_way)) return;
  gives_way->right_log_odds = (gives_way->handedness == Handedness::kRight ? 1.0 : -1.0) *
                              std::max(std::abs(gives_way->right_log_odds), options_.rule_weight);
}

}  // namespace gausshand

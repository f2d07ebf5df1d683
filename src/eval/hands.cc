#include "gausshand/eval/hands.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "gausshand/core/assignment.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

bool HandsEvalOptions::IsValid(std::string* error) const {
  if (!(match_gate_m > 0 && std::isfinite(match_gate_m))) return Invalid(error, "match_gate_m must be positive");
  return true;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double MeanJointDistance(const std::array<Eigen::Vector3d, kNumJoints>& a,
                         const std::array<Eigen::Vector3d, kNumJoints>& b) {
  double sum = 0.0;
  for (int j = 0; j < kNumJoints; ++j) sum += (a[j] - b[j]).norm();
  return sum / kNumJoints;
}

double FingertipErrorMm(const std::array<Eigen::Vector3d, kNumJoints>& a,
                        const std::array<Eigen::Vector3d, kNumJoints>& b) {
  double sum = 0.0;
  for (int j : FingertipJoints()) sum += (a[j] - b[j]).norm();
  return 1000.0 * sum / kNumFingers;
}

}  // namespace

Status EvaluateHands(const std::vector<GroundTruthFrame>& ground_truth, const std::vector<PoseRecord>& predictions,
                     const HandsEvalOptions& options, HandsEvalReport* report) {
  if (report == nullptr) return Status::Error("hands evaluation: report is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("hands evaluation options: " + error);
  std::map<int, const PoseRecord*> by_frame;
  for (const PoseRecord& r : predictions) by_frame[r.frame] = &r;
  HandsEvalReport out;
  std::vector<double> error_sum;
  std::vector<int> below, last_id;
  int matched_total = 0, correct_total = 0;
  for (const GroundTruthFrame& gt : ground_truth) {
    ++out.frames;
    if (out.hands.size() < gt.hands.size()) {
      out.hands.resize(gt.hands.size());
      error_sum.resize(gt.hands.size(), 0.0);
      below.resize(gt.hands.size(), 0);
      last_id.resize(gt.hands.size(), -1);
    }
    const auto it = by_frame.find(gt.frame);
    std::vector<const TrackedHand*> tracked;
    if (it != by_frame.end())
      for (const TrackedHand& h : it->second->hands)
        if (h.tracked) tracked.push_back(&h);
    std::vector<std::vector<double>> d(gt.hands.size(), std::vector<double>(tracked.size()));
    for (size_t g = 0; g < gt.hands.size(); ++g)
      for (size_t p = 0; p < tracked.size(); ++p) d[g][p] = MeanJointDistance(gt.hands[g].joints, tracked[p]->joints);
    const std::vector<int> best = GatedAssignment(d, options.match_gate_m);
    for (size_t g = 0; g < gt.hands.size(); ++g) {
      PerHandReport& h = out.hands[g];
      h.handedness = gt.hands[g].handedness;
      ++h.frames;
      if (best[g] < 0) continue;
      const TrackedHand& p = *tracked[best[g]];
      ++h.matched_frames;
      ++matched_total;
      const double e = FingertipErrorMm(gt.hands[g].joints, p.joints);
      error_sum[g] += e;
      below[g] += e < 20.0;
      if (last_id[g] >= 0 && p.id != last_id[g]) ++h.identity_swaps;
      last_id[g] = p.id;
      if (p.handedness == gt.hands[g].handedness) ++h.handedness_correct, ++correct_total;
    }
  }
  for (size_t g = 0; g < out.hands.size(); ++g) {
    PerHandReport& h = out.hands[g];
    h.mean_fingertip_error_mm = h.matched_frames > 0 ? error_sum[g] / h.matched_frames : kNaN;
    h.fraction_below_20mm = h.frames > 0 ? static_cast<double>(below[g]) / h.frames : 0.0;
    h.handedness_accuracy = h.matched_frames > 0 ? static_cast<double>(h.handedness_correct) / h.matched_frames : kNaN;
    out.identity_swaps += h.identity_swaps;
  }
  out.swaps_per_1000_frames = out.frames > 0 ? 1000.0 * out.identity_swaps / out.frames : 0.0;
  out.handedness_accuracy = matched_total > 0 ? static_cast<double>(correct_total) / matched_total : kNaN;
  *report = out;
  return Status::Ok();
}

std::string FormatHandsEvalTable(const HandsEvalReport& r) {
  std::string s;
  char line[256];
  std::snprintf(line, sizeof(line), "%-6s %-7s %7s %9s %10s %6s %10s\n", "hand", "gt", "frames", "matched",
                "tip_mm", "<20mm", "handed_ok");
  s += line;
  for (size_t g = 0; g < r.hands.size(); ++g) {
    const PerHandReport& h = r.hands[g];
    std::snprintf(line, sizeof(line), "%-6zu %-7s %7d %9d %10.2f %5.1f%% %9.1f%%  swaps %d\n", g, h.handedness.c_str(),
                  h.frames, h.matched_frames, h.mean_fingertip_error_mm, 100.0 * h.fraction_below_20mm,
                  100.0 * h.handedness_accuracy, h.identity_swaps);
    s += line;
  }
  std::snprintf(line, sizeof(line), "identity swaps %d (%.2f per 1000 frames), handedness right on %.1f%% of matched hand-frames\n",
                r.identity_swaps, r.swaps_per_1000_frames, 100.0 * r.handedness_accuracy);
  s += line;
  return s;
}

std::string HandsEvalReportToJson(const HandsEvalReport& r) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["frames"] = r.frames;
  j["identity_swaps"] = r.identity_swaps;
  j["swaps_per_1000_frames"] = r.swaps_per_1000_frames;
  j["handedness_accuracy"] = number(r.handedness_accuracy);
  j["hands"] = nlohmann::json::array();
  for (const PerHandReport& h : r.hands)
    j["hands"].push_back({{"handedness", h.handedness},
                          {"frames", h.frames},
                          {"matched_frames", h.matched_frames},
                          {"mean_fingertip_error_mm", number(h.mean_fingertip_error_mm)},
                          {"fraction_below_20mm", h.fraction_below_20mm},
                          {"identity_swaps", h.identity_swaps},
                          {"handedness_accuracy", number(h.handedness_accuracy)}});
  return j.dump(2) + "\n";
}

}  // namespace gausshand

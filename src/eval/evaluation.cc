#include "gausshand/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gausshand/core/statistics.h"
#include "gausshand/skeleton/joints.h"
#include "eval/plot.h"

namespace gausshand {
namespace {

// ordered_json keeps the documented key order of report.json (docs/sequences.md, "gausshand eval").
using Json = nlohmann::ordered_json;

constexpr double kInf = std::numeric_limits<double>::infinity();
const char* const kFingerNames[kNumFingers] = {"thumb", "index", "middle", "ring", "little"};

double MeanJointDistance(const std::array<Eigen::Vector3d, kNumJoints>& a,
                         const std::array<Eigen::Vector3d, kNumJoints>& b) {
  double sum = 0;
  for (int k = 0; k < kNumJoints; ++k) sum += (a[k] - b[k]).norm();
  return sum / kNumJoints;
}

// The active gesture with the highest score, or "" for none.
std::string PredictedGesture(const TrackedHand* hand) {
  if (hand == nullptr) return "";
  const GestureScore* best = nullptr;
  for (const GestureScore& g : hand->gestures)
    if (g.active && (best == nullptr || g.score > best->score)) best = &g;
  return best == nullptr ? "" : best->name;
}

std::string ThresholdKey(double mm) { return eval_internal::FormatTick(mm); }

Json NumberOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace

std::vector<double> EvalOptions::DefaultThresholdsMm() {
  std::vector<double> t;
  for (int mm = 10; mm <= 100; mm += 5) t.push_back(mm);
  return t;
}

bool EvalOptions::IsValid(std::string* error) const {
  if (thresholds_mm.empty()) return Invalid(error, "thresholds_mm: must not be empty");
  if (!(std::isfinite(tip_match_mm) && tip_match_mm > 0))
    return Invalid(error, "tip_match_mm: must be positive");
  for (size_t i = 0; i < thresholds_mm.size(); ++i) {
    if (!(std::isfinite(thresholds_mm[i]) && thresholds_mm[i] > 0) ||
        (i > 0 && thresholds_mm[i] <= thresholds_mm[i - 1]))
      return Invalid(error, "thresholds_mm: must be positive and increasing");
  }
  return true;
}

namespace {

// How far a predicted hand is from a ground-truth hand: the mean joint distance, or for a
// hand without a skeleton the palm's distance to the palm joint.
double HandDistance(const TrackedHand& hand, const GroundTruthHand& gt) {
  return hand.skeleton ? MeanJointDistance(hand.joints, gt.joints)
                       : (HandPalm(hand) - gt.joints[kPalm]).norm();
}

// Matches every ground-truth hand of `gt` to a distinct tracked hand of `record` (the
// closest by HandDistance, of the same handedness when the options say so).
// Returns whether every hand found one; `matched` holds null for those that did not.
bool MatchHands(const GroundTruthFrame& gt, const PoseRecord* record, const EvalOptions& options,
                std::vector<const TrackedHand*>* matched) {
  matched->assign(gt.hands.size(), nullptr);
  if (record == nullptr) return false;
  bool all_matched = true;
  std::vector<bool> used(record->hands.size(), false);
  for (size_t h = 0; h < gt.hands.size(); ++h) {
    double best = kInf;
    int best_index = -1;
    for (size_t p = 0; p < record->hands.size(); ++p) {
      const TrackedHand& candidate = record->hands[p];
      if (used[p] || !candidate.tracked) continue;
      if (options.match_handedness && candidate.handedness != gt.hands[h].handedness) continue;
      const double d = HandDistance(candidate, gt.hands[h]);
      if (d < best) {
        best = d;
        best_index = static_cast<int>(p);
      }
    }
    if (best_index < 0) {
      all_matched = false;
    } else {
      used[best_index] = true;
      (*matched)[h] = &record->hands[best_index];
    }
  }
  return all_matched;
}

// Counts the gesture label of `gt` (when it has one) as right or wrong: the prediction is
// that of the hand matched to the first ground-truth hand, or of the first tracked hand
// when the ground truth has none.
void ScoreGestureLabel(const GroundTruthFrame& gt, const PoseRecord* record,
                       const std::vector<const TrackedHand*>& matched, EvalReport* out) {
  if (!gt.gesture.has_value()) return;
  const TrackedHand* hand = nullptr;
  if (!gt.hands.empty()) {
    hand = matched[0];
  } else if (record != nullptr) {
    for (const TrackedHand& p : record->hands)
      if (p.tracked) {
        hand = &p;
        break;
      }
  }
  ++out->gesture_frames;
  const bool correct = PredictedGesture(hand) == *gt.gesture;
  if (correct) ++out->gesture_correct;
  const std::string label = gt.gesture->empty() ? "none" : *gt.gesture;
  EvalReport::LabelCount& count = out->gesture_by_label[label];
  ++count.frames;
  if (correct) ++count.correct;
  EvalReport::LabelCount& active = out->gesture_active_by_label[label];
  ++active.frames;
  if (hand != nullptr)
    for (const GestureScore& g : hand->gestures)
      active.correct += g.active && g.name == label ? 1 : 0;
}

// Sums of the fingertip detection, turned into EvalReport::FingertipDetection by Summarize.
struct DetectionSums {
  int ground_truth = 0, detected = 0, matched = 0, palms = 0;
  double matched_mm = 0, palm_mm = 0;
};

// Pairs `detected` with `truth` greedily, the closest first, below `match_mm`.
void MatchTips(const std::vector<Eigen::Vector3d>& detected,
               const std::vector<Eigen::Vector3d>& truth, double match_mm, DetectionSums* sums) {
  struct Pair {
    double mm;
    size_t d, t;
  };
  std::vector<Pair> pairs;
  for (size_t d = 0; d < detected.size(); ++d)
    for (size_t t = 0; t < truth.size(); ++t) {
      const double mm = 1000.0 * (detected[d] - truth[t]).norm();
      if (mm < match_mm) pairs.push_back({mm, d, t});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.mm < b.mm || (a.mm == b.mm && (a.d < b.d || (a.d == b.d && a.t < b.t)));
  });
  std::vector<bool> used_d(detected.size(), false), used_t(truth.size(), false);
  for (const Pair& p : pairs) {
    if (used_d[p.d] || used_t[p.t]) continue;
    used_d[p.d] = used_t[p.t] = true;
    ++sums->matched;
    sums->matched_mm += p.mm;
  }
  sums->detected += static_cast<int>(detected.size());
  sums->ground_truth += static_cast<int>(truth.size());
}

// Adds one frame to the fingertip detection (EvalReport::FingertipDetection).
void ScoreFingertips(const GroundTruthFrame& gt, const PoseRecord* record,
                     const std::vector<const TrackedHand*>& matched, const EvalOptions& options,
                     DetectionSums* sums) {
  std::vector<bool> used(record == nullptr ? 0 : record->hands.size(), false);
  for (size_t h = 0; h < gt.hands.size(); ++h) {
    std::vector<Eigen::Vector3d> truth;
    for (int j : FingertipJoints()) truth.push_back(gt.hands[h].joints[j]);
    std::vector<Eigen::Vector3d> detected;
    if (matched[h] != nullptr) {
      detected = HandFingertips(*matched[h]);
      used[matched[h] - record->hands.data()] = true;
      sums->palm_mm += 1000.0 * (HandPalm(*matched[h]) - gt.hands[h].joints[kPalm]).norm();
      ++sums->palms;
    }
    MatchTips(detected, truth, options.tip_match_mm, sums);
  }
  // Tracked hands matched to no ground-truth hand: their tips are false detections.
  for (size_t p = 0; p < used.size(); ++p)
    if (!used[p] && record->hands[p].tracked)
      sums->detected += static_cast<int>(HandFingertips(record->hands[p]).size());
}

// Sums over the evaluated frames, turned into the report's means by Summarize.
struct ErrorSums {
  std::vector<double> frame_errors_mm;  // fingertip error of each evaluated frame
  double joint_error_mm = 0;            // sum of the frames' mean joint errors
  std::array<double, kNumFingers> finger_mm{};
  std::array<double, kNumJoints> joint_mm{};
  int hands = 0;
};

// Adds a frame whose hands are all matched; returns its fingertip error (mm).
double AddMatchedFrame(const GroundTruthFrame& gt, const std::vector<const TrackedHand*>& matched,
                       ErrorSums* sums) {
  const auto& tips = FingertipJoints();
  double tip_sum = 0, joint_frame_sum = 0;
  for (size_t h = 0; h < gt.hands.size(); ++h) {
    const auto& g = gt.hands[h].joints;
    const auto& p = matched[h]->joints;
    for (int f = 0; f < kNumFingers; ++f) {
      const double d_mm = 1000.0 * (p[tips[f]] - g[tips[f]]).norm();
      tip_sum += d_mm;
      sums->finger_mm[f] += d_mm;
    }
    for (int k = 0; k < kNumJoints; ++k) {
      const double d_mm = 1000.0 * (p[k] - g[k]).norm();
      joint_frame_sum += d_mm;
      sums->joint_mm[k] += d_mm;
    }
    ++sums->hands;
  }
  const double frame_tip_mm = tip_sum / (kNumFingers * gt.hands.size());
  sums->frame_errors_mm.push_back(frame_tip_mm);
  sums->joint_error_mm += joint_frame_sum / (kNumJoints * gt.hands.size());
  return frame_tip_mm;
}

// The means, the median, the fraction-below curve, the gesture accuracy and the fingertip
// detection.
void Summarize(const ErrorSums& sums, const DetectionSums& detection, const EvalOptions& options,
               EvalReport* out) {
  out->evaluated_frames = static_cast<int>(sums.frame_errors_mm.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (out->evaluated_frames > 0) {
    double sum = 0;
    for (double e : sums.frame_errors_mm) sum += e;
    out->mean_fingertip_error_mm = sum / out->evaluated_frames;
    out->median_fingertip_error_mm = Median(sums.frame_errors_mm);
    out->mean_joint_error_mm = sums.joint_error_mm / out->evaluated_frames;
    for (int f = 0; f < kNumFingers; ++f) out->per_finger_error_mm[f] = sums.finger_mm[f] / sums.hands;
    for (int k = 0; k < kNumJoints; ++k) out->per_joint_error_mm[k] = sums.joint_mm[k] / sums.hands;
  } else {
    out->mean_fingertip_error_mm = out->median_fingertip_error_mm = out->mean_joint_error_mm = nan;
    out->per_finger_error_mm.fill(nan);
    out->per_joint_error_mm.fill(nan);
  }
  const int scored = out->frames - out->frames_without_skeleton;
  for (double t : out->thresholds_mm) {
    int below = 0;
    for (double e : out->frame_fingertip_error_mm) below += e <= t ? 1 : 0;
    out->fraction_below.push_back(scored > 0 ? static_cast<double>(below) / scored : 0.0);
  }
  EvalReport::FingertipDetection& d = out->fingertip_detection;
  d.match_mm = options.tip_match_mm;
  d.ground_truth_tips = detection.ground_truth;
  d.detected_tips = detection.detected;
  d.matched_tips = detection.matched;
  d.precision =
      detection.detected > 0 ? static_cast<double>(detection.matched) / detection.detected : nan;
  d.recall = detection.ground_truth > 0
                 ? static_cast<double>(detection.matched) / detection.ground_truth
                 : nan;
  d.mean_matched_error_mm = detection.matched > 0 ? detection.matched_mm / detection.matched : nan;
  d.mean_palm_error_mm = detection.palms > 0 ? detection.palm_mm / detection.palms : nan;
  d.palm_hands = detection.palms;
  if (out->gesture_frames > 0)
    out->gesture_accuracy = static_cast<double>(out->gesture_correct) / out->gesture_frames;
}

}  // namespace

Status Evaluate(const std::vector<GroundTruthFrame>& ground_truth,
                const std::vector<PoseRecord>& predictions, const EvalOptions& options,
                EvalReport* report) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("evaluation options: " + error);
  std::map<int, const PoseRecord*> by_frame;
  for (const PoseRecord& r : predictions) {
    if (!by_frame.emplace(r.frame, &r).second)
      return Status::Error("predictions: frame " + std::to_string(r.frame) + " appears twice");
  }
  EvalReport out;
  out.thresholds_mm = options.thresholds_mm;
  ErrorSums sums;
  DetectionSums detection;
  std::vector<const TrackedHand*> matched;
  for (const GroundTruthFrame& gt : ground_truth) {
    const auto it = by_frame.find(gt.frame);
    const PoseRecord* record = it == by_frame.end() ? nullptr : it->second;
    const bool all_matched = MatchHands(gt, record, options, &matched);
    ScoreGestureLabel(gt, record, matched, &out);
    ScoreFingertips(gt, record, matched, options, &detection);
    if (gt.hands.empty()) {
      ++out.frames_without_hand;
      if (record != nullptr && std::any_of(record->hands.begin(), record->hands.end(),
                                           [](const TrackedHand& p) { return p.tracked; }))
        ++out.false_hand_frames;
      continue;
    }
    ++out.frames;
    out.frame_numbers.push_back(gt.frame);
    if (!all_matched) {
      ++out.failed_frames;
      ++(record == nullptr ? out.missing_frames : out.untracked_frames);
      out.frame_fingertip_error_mm.push_back(kInf);
      continue;
    }
    if (std::any_of(matched.begin(), matched.end(),
                    [](const TrackedHand* p) { return !p->skeleton; })) {
      ++out.frames_without_skeleton;
      out.frame_fingertip_error_mm.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    out.frame_fingertip_error_mm.push_back(AddMatchedFrame(gt, matched, &sums));
  }
  Summarize(sums, detection, options, &out);
  *report = std::move(out);
  return Status::Ok();
}

std::string EvalReportToJson(const EvalReport& report) {
  Json j;
  j["mean_fingertip_error_mm"] = NumberOrNull(report.mean_fingertip_error_mm);
  j["median_fingertip_error_mm"] = NumberOrNull(report.median_fingertip_error_mm);
  j["mean_joint_error_mm"] = NumberOrNull(report.mean_joint_error_mm);
  Json fingers = Json::object();
  for (int f = 0; f < kNumFingers; ++f) fingers[kFingerNames[f]] = NumberOrNull(report.per_finger_error_mm[f]);
  j["per_finger_error_mm"] = std::move(fingers);
  Json fractions = Json::object();
  for (size_t i = 0; i < report.thresholds_mm.size(); ++i)
    fractions[ThresholdKey(report.thresholds_mm[i])] = report.fraction_below[i];
  j["fraction_below_mm"] = std::move(fractions);
  j["frames"] = report.frames;
  j["evaluated_frames"] = report.evaluated_frames;
  j["failed_frames"] = report.failed_frames;
  j["missing_frames"] = report.missing_frames;
  j["untracked_frames"] = report.untracked_frames;
  j["frames_without_hand"] = report.frames_without_hand;
  j["false_hand_frames"] = report.false_hand_frames;
  j["gesture_frames"] = report.gesture_frames;
  j["gesture_accuracy"] = report.gesture_accuracy ? Json(*report.gesture_accuracy) : Json(nullptr);
  Json by_label = Json::object();
  for (const auto& [label, count] : report.gesture_by_label)
    by_label[label] = {{"frames", count.frames}, {"correct", count.correct}};
  j["gesture_by_label"] = std::move(by_label);
  Json active = Json::object();
  for (const auto& [label, count] : report.gesture_active_by_label)
    active[label] = {{"frames", count.frames}, {"correct", count.correct}};
  j["gesture_active_by_label"] = std::move(active);
  j["frames_without_skeleton"] = report.frames_without_skeleton;
  const EvalReport::FingertipDetection& d = report.fingertip_detection;
  j["fingertip_detection"] = {{"match_mm", d.match_mm},
                              {"ground_truth_tips", d.ground_truth_tips},
                              {"detected_tips", d.detected_tips},
                              {"matched_tips", d.matched_tips},
                              {"precision", NumberOrNull(d.precision)},
                              {"recall", NumberOrNull(d.recall)},
                              {"mean_matched_error_mm", NumberOrNull(d.mean_matched_error_mm)},
                              {"mean_palm_error_mm", NumberOrNull(d.mean_palm_error_mm)},
                              {"palm_hands", d.palm_hands}};
  Json joints = Json::object();
  for (int k = 0; k < kNumJoints; ++k) joints[JointNames()[k]] = NumberOrNull(report.per_joint_error_mm[k]);
  j["per_joint_error_mm"] = std::move(joints);
  // Invalid UTF-8 in a gesture label is replaced by U+FFFD instead of throwing.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

Status WriteEvalReport(const std::string& path, const EvalReport& report) {
  return WriteFileAtomically(path, EvalReportToJson(report));
}

namespace {

// The lines of hands without a skeleton: frames, the fingertip detection and, per label,
// the frames with that gesture active.
std::string FormatFingertipDetection(const EvalReport& report) {
  std::ostringstream s;
  char line[200];
  const EvalReport::FingertipDetection& d = report.fingertip_detection;
  std::snprintf(line, sizeof(line), "without a skeleton   %6d frames (palm and fingertips only)\n",
                report.frames_without_skeleton);
  s << line;
  std::snprintf(line, sizeof(line),
                "fingertip detection at %s mm: precision %.1f %% (%d of %d detected), recall %.1f "
                "%% (%d of %d)\n",
                ThresholdKey(d.match_mm).c_str(), 100.0 * d.precision, d.matched_tips,
                d.detected_tips, 100.0 * d.recall, d.matched_tips, d.ground_truth_tips);
  s << line;
  std::snprintf(line, sizeof(line),
                "matched fingertip error mean %.2f mm; palm error mean %.2f mm (%d hands)\n",
                d.mean_matched_error_mm, d.mean_palm_error_mm, d.palm_hands);
  s << line;
  if (!report.gesture_active_by_label.empty()) {
    s << "gesture active while labelled:\n";
    for (const auto& [label, count] : report.gesture_active_by_label) {
      std::snprintf(line, sizeof(line), "  %-18s %5.1f %% (%d of %d)\n", label.c_str(),
                    100.0 * count.correct / std::max(1, count.frames), count.correct, count.frames);
      s << line;
    }
  }
  return s.str();
}

}  // namespace

std::string FormatEvalTable(const EvalReport& report) {
  std::ostringstream s;
  char line[160];
  auto mm = [](double v) {
    char b[32];
    if (std::isfinite(v))
      std::snprintf(b, sizeof(b), "%8.2f mm", v);
    else
      std::snprintf(b, sizeof(b), "%11s", "n/a");
    return std::string(b);
  };
  std::snprintf(line, sizeof(line), "frames with a hand   %6d  (evaluated %d, failed %d: %d missing, %d untracked)\n",
                report.frames, report.evaluated_frames, report.failed_frames, report.missing_frames,
                report.untracked_frames);
  s << line;
  if (report.frames_without_hand > 0)
    s << "frames without hand  " << report.frames_without_hand << "  (a hand reported on " << report.false_hand_frames
      << ")\n";
  if (report.evaluated_frames == 0 && report.frames_without_skeleton > 0) {
    s << "fingertip error      n/a (no skeleton: see the fingertip detection below)\n";
  } else {
    s << "fingertip error  mean " << mm(report.mean_fingertip_error_mm) << "   median "
      << mm(report.median_fingertip_error_mm) << "\n";
    s << "joint error (26) mean " << mm(report.mean_joint_error_mm) << "\n";
    s << "per fingertip   ";
    for (int f = 0; f < kNumFingers; ++f) {
      std::snprintf(line, sizeof(line), " %s %.2f", kFingerNames[f], report.per_finger_error_mm[f]);
      s << line;
    }
    s << "  (mm)\nframes within threshold (mean fingertip error):\n";
    for (size_t i = 0; i < report.thresholds_mm.size(); ++i) {
      std::snprintf(line, sizeof(line), "  <= %5s mm  %6.1f %%\n",
                    ThresholdKey(report.thresholds_mm[i]).c_str(),
                    100.0 * report.fraction_below[i]);
      s << line;
    }
  }
  if (report.gesture_accuracy) {
    std::snprintf(line, sizeof(line), "gesture accuracy     %.1f %% (%d of %d labelled frames)\n",
                  100.0 * *report.gesture_accuracy, report.gesture_correct, report.gesture_frames);
    s << line;
    for (const auto& [label, count] : report.gesture_by_label) {
      std::snprintf(line, sizeof(line), "  %-18s %5.1f %% (%d of %d)\n", label.c_str(),
                    100.0 * count.correct / std::max(1, count.frames), count.correct, count.frames);
      s << line;
    }
  } else {
    s << "gesture accuracy     n/a (no gesture labels)\n";
  }
  if (report.frames_without_skeleton > 0) s << FormatFingertipDetection(report);
  return s.str();
}

Status WriteErrorCurvePng(const std::string& path, const EvalReport& report, const std::string& label,
                          int width, int height) {
  return WriteErrorCurvesPng(path, {&report}, {label}, width, height);
}

Status WriteErrorCurvesPng(const std::string& path, const std::vector<const EvalReport*>& reports,
                           const std::vector<std::string>& labels, int width, int height) {
  if (reports.empty() || reports.size() != labels.size())
    return Status::Error(path + ": need one label per report and at least one report");
  eval_internal::PlotAxes axes;
  axes.title = "Frames with mean fingertip error within threshold";
  axes.x_label = "error threshold (mm)";
  axes.y_label = "fraction of frames";
  axes.x_max = 0;
  for (const EvalReport* report : reports) {
    if (report == nullptr || report->thresholds_mm.empty())
      return Status::Error(path + ": a report has no thresholds");
    axes.x_max = std::max(axes.x_max, report->thresholds_mm.back());
  }
  axes.x_step = axes.x_max >= 50 ? 10.0 : axes.x_max / 10.0;
  // The curves: the exact fraction of frames within x, one sample per pixel column of the
  // plot (from the per-frame errors), with markers at each report's thresholds.
  const int plot_w = width - eval_internal::kPlotMarginX;
  std::vector<eval_internal::PlotCurve> curves;
  for (size_t r = 0; r < reports.size(); ++r) {
    const EvalReport& report = *reports[r];
    eval_internal::PlotCurve curve;
    const double denominator = std::max<size_t>(1, report.frame_fingertip_error_mm.size());
    for (int column = 0; column <= std::max(1, plot_w); ++column) {
      const double mm = axes.x_max * column / std::max(1, plot_w);
      int within = 0;
      for (double e : report.frame_fingertip_error_mm) within += e <= mm ? 1 : 0;
      curve.points.emplace_back(mm, within / denominator);
    }
    for (size_t i = 0; i < report.thresholds_mm.size(); ++i)
      curve.markers.emplace_back(report.thresholds_mm[i], report.fraction_below[i]);
    char legend[240];
    if (std::isfinite(report.mean_fingertip_error_mm))
      std::snprintf(legend, sizeof(legend), "%s (mean %.1f mm, %d/%d failed)", labels[r].c_str(),
                    report.mean_fingertip_error_mm, report.failed_frames, report.frames);
    else
      std::snprintf(legend, sizeof(legend), "%s (%d/%d failed)", labels[r].c_str(), report.failed_frames,
                    report.frames);
    curve.legend = legend;
    curves.push_back(std::move(curve));
  }
  return eval_internal::WriteLinePlotPng(path, axes, curves, width, height);
}

}  // namespace gausshand

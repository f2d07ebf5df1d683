#include "gausshand/eval/roc.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "gausshand/skeleton/joints.h"
#include "eval/plot.h"

namespace gausshand {

bool ConfidenceSampleOptions::IsValid(std::string* error) const {
  if (!(good_fit_mm > 0 && std::isfinite(good_fit_mm)))
    return Invalid(error, "confidence sample options: good_fit_mm must be > 0");
  return true;
}

Status LabelConfidenceSamples(const std::vector<GroundTruthFrame>& ground_truth,
                              const std::vector<PoseRecord>& predictions, const ConfidenceSampleOptions& options,
                              std::vector<ConfidenceSample>* samples) {
  GH_CHECK(samples != nullptr, "samples output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  std::map<int, const PoseRecord*> by_frame;
  for (const PoseRecord& r : predictions)
    if (!by_frame.emplace(r.frame, &r).second)
      return Status::Error("predictions: frame " + std::to_string(r.frame) + " appears twice");
  samples->clear();
  const auto& tips = FingertipJoints();
  for (const GroundTruthFrame& gt : ground_truth) {
    ConfidenceSample s;
    s.frame = gt.frame;
    s.hand = !gt.hands.empty();
    s.error_mm = std::numeric_limits<double>::quiet_NaN();
    const auto it = by_frame.find(gt.frame);
    const TrackedHand* reported = nullptr;
    if (it != by_frame.end()) {
      for (const TrackedHand& h : it->second->hands) {
        if (s.hand && options.match_handedness && h.handedness != gt.hands[0].handedness) continue;
        reported = &h;
        break;
      }
    }
    if (reported != nullptr) {
      s.reported = true;
      s.tracked = reported->tracked;
      s.confidence = reported->confidence;
      s.cues = reported->confidence_cues;
      if (s.hand) {
        double sum = 0;
        for (int f = 0; f < kNumFingers; ++f) sum += (reported->joints[tips[f]] - gt.hands[0].joints[tips[f]]).norm();
        s.error_mm = 1e3 * sum / kNumFingers;
        s.good = s.error_mm < options.good_fit_mm;
      }
    }
    samples->push_back(std::move(s));
  }
  return Status::Ok();
}

Status ComputeRoc(const std::vector<double>& scores, const std::vector<bool>& labels, RocCurve* curve) {
  GH_CHECK(curve != nullptr, "ROC output is null");
  if (scores.size() != labels.size())
    return Status::Error("ROC: " + std::to_string(scores.size()) + " scores, " + std::to_string(labels.size()) +
                         " labels");
  for (double s : scores)
    if (std::isnan(s)) return Status::Error("ROC: a score is NaN");
  RocCurve c;
  c.positives = static_cast<int>(std::count(labels.begin(), labels.end(), true));
  c.negatives = static_cast<int>(labels.size()) - c.positives;
  if (c.positives == 0 || c.negatives == 0) return Status::Error("ROC: need positives and negatives");
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  c.thresholds.push_back(std::numeric_limits<double>::infinity());
  c.tpr.push_back(0.0);
  c.fpr.push_back(0.0);
  int tp = 0, fp = 0;
  for (size_t i = 0; i < order.size();) {
    // All samples of one score at once (a tie is one step, diagonal in the plot).
    const double t = scores[order[i]];
    for (; i < order.size() && scores[order[i]] == t; ++i) (labels[order[i]] ? tp : fp) += 1;
    const double tpr = static_cast<double>(tp) / c.positives, fpr = static_cast<double>(fp) / c.negatives;
    c.auc += 0.5 * (tpr + c.tpr.back()) * (fpr - c.fpr.back());
    c.thresholds.push_back(t);
    c.tpr.push_back(tpr);
    c.fpr.push_back(fpr);
  }
  *curve = std::move(c);
  return Status::Ok();
}

RocOperatingPoint RocAtThreshold(const std::vector<double>& scores, const std::vector<bool>& labels,
                                 double threshold) {
  GH_CHECK(scores.size() == labels.size(), "one label per score");
  RocOperatingPoint p;
  p.threshold = threshold;
  for (size_t i = 0; i < scores.size(); ++i) {
    const bool positive = scores[i] >= threshold;
    if (labels[i]) (positive ? p.true_positives : p.false_negatives) += 1;
    else (positive ? p.false_positives : p.true_negatives) += 1;
  }
  const int pos = p.true_positives + p.false_negatives, neg = p.false_positives + p.true_negatives;
  p.tpr = pos > 0 ? static_cast<double>(p.true_positives) / pos : std::numeric_limits<double>::quiet_NaN();
  p.fpr = neg > 0 ? static_cast<double>(p.false_positives) / neg : std::numeric_limits<double>::quiet_NaN();
  return p;
}

Status WriteRocPng(const std::string& path, const std::string& title, const std::vector<const RocCurve*>& curves,
                   const std::vector<std::string>& labels, const std::vector<RocOperatingPoint>& points, int width,
                   int height) {
  if (curves.empty() || curves.size() != labels.size() || (!points.empty() && points.size() != curves.size()))
    return Status::Error(path + ": need one label (and one operating point, if any) per ROC curve");
  eval_internal::PlotAxes axes;
  axes.title = title;
  axes.x_label = "false-positive rate";
  axes.y_label = "true-positive rate";
  axes.diagonal = true;
  std::vector<eval_internal::PlotCurve> plotted;
  for (size_t k = 0; k < curves.size(); ++k) {
    if (curves[k] == nullptr) return Status::Error(path + ": a ROC curve is null");
    eval_internal::PlotCurve p;
    for (size_t i = 0; i < curves[k]->tpr.size(); ++i) p.points.emplace_back(curves[k]->fpr[i], curves[k]->tpr[i]);
    char legend[240];
    if (points.empty()) {
      std::snprintf(legend, sizeof(legend), "%s (AUC %.3f)", labels[k].c_str(), curves[k]->auc);
    } else {
      p.markers.emplace_back(points[k].fpr, points[k].tpr);
      std::snprintf(legend, sizeof(legend), "%s (AUC %.3f; at %.2f: TPR %.3f, FPR %.3f)", labels[k].c_str(),
                    curves[k]->auc, points[k].threshold, points[k].tpr, points[k].fpr);
    }
    p.legend = legend;
    plotted.push_back(std::move(p));
  }
  return eval_internal::WriteLinePlotPng(path, axes, plotted, width, height);
}

}  // namespace gausshand

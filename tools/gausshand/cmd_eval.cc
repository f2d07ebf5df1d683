// gausshand eval --gt SEQ --pred DIR/poses.jsonl [--out report.json] [--plot curve.png]:
// scores tracker output against a sequence's ground truth (eval/evaluation.h) and prints the
// error table.
// gausshand eval --fit-quality --seq SEQ --pred DIR/poses.jsonl [--out report.json]: fit
// quality without ground truth, E3D and E2D per frame and overall (eval/fit_quality.h).
// gausshand eval --roc --gt SEQ --pred DIR/poses.jsonl (or --roc-list FILE, lines "SEQ POSES",
// pooled) [--plot roc.png] [--out roc.json] [--fit-confidence]: the ROC of the confidence
// (eval/roc.h, docs/hand_finding.md "Confidence").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/core/file_util.h"
#include "gausshand/eval/evaluation.h"
#include "gausshand/eval/hands.h"
#include "gausshand/eval/fit_quality.h"
#include "gausshand/eval/roc.h"
#include "gausshand/io/sequence.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "eval",
    "Score tracked poses against ground truth: fingertip/joint errors in mm, fraction of "
    "frames within 10..100 mm, failures, gesture accuracy",
    "Print only errors"};

struct EvalCliOptions {
  std::string gt;    // sequence folder, or a groundtruth.jsonl file
  std::string pred;  // poses.jsonl, or the folder holding it
  std::string out;
  std::string plot;
  std::string hands_out;
  std::string label;
  std::vector<std::string> compare;         // more poses.jsonl, extra curves in the plot
  std::vector<std::string> compare_labels;  // their legend names
  bool any_handedness = false;
  bool fit_quality = false;
  std::string seq;  // --fit-quality: the tracked sequence
  bool roc = false;
  std::string roc_list;  // --roc: lines "SEQ POSES", pooled
  double threshold = TrackerOptions().lost_confidence;
  double similarity_threshold = 0.1;  // lost_confidence before the calibrated confidence
  bool fit_confidence = false;
  double min_tpr = 0.99;
  bool quiet = false;
};

Status LoadGroundTruth(const std::string& gt, std::vector<GroundTruthFrame>* frames) {
  std::error_code ec;
  if (std::filesystem::is_directory(gt, ec)) {
    SequenceInfo info;
    GH_RETURN_IF_ERROR(ReadSequenceInfo(gt, &info));
    const std::string path = (std::filesystem::path(gt) / "groundtruth.jsonl").string();
    if (!std::filesystem::is_regular_file(path, ec))
      return Status::Error(path + ": missing (the sequence has no ground truth)");
    GH_RETURN_IF_ERROR(ReadGroundTruthJsonl(path, frames));
    if (static_cast<int>(frames->size()) != info.frame_count)
      return Status::Error(path + ": has " + std::to_string(frames->size()) +
                           " frames, sequence.json's frame_count is " + std::to_string(info.frame_count));
    return Status::Ok();
  }
  return ReadGroundTruthJsonl(gt, frames);
}

std::string PosesPath(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return (std::filesystem::path(path) / "poses.jsonl").string();
  return path;
}

std::string DefaultLabel(const std::string& poses_path) {
  const std::string label = std::filesystem::path(poses_path).parent_path().filename().string();
  return label.empty() || label == "." ? "gausshand" : label;
}

Status RunFitQuality(const EvalCliOptions& o) {
  if (o.seq.empty()) return Status::Error("--fit-quality needs --seq SEQ (the tracked sequence)");
  SequenceReader reader;
  GH_RETURN_IF_ERROR(reader.Open(o.seq));
  const std::string pred_path = PosesPath(o.pred);
  std::vector<PoseRecord> predictions;
  GH_RETURN_IF_ERROR(ReadPosesJsonl(pred_path, &predictions));
  FitQualityReport report;
  GH_RETURN_IF_ERROR(EvaluateSequenceFitQuality(reader, predictions, pred_path, FitQualityOptions(), &report));
  if (!o.quiet) {
    std::printf("sequence      %s\npredictions   %s\n", o.seq.c_str(), pred_path.c_str());
    std::printf("%6s %9s %12s %14s %14s  %s\n", "frame", "E3D mm", "E2D disagr.", "model->data px",
                "data->model px", "note");
    for (const FitQualityFrame& f : report.frames) {
      if (f.scored)
        std::printf("%6d %9.2f %12.3f %14.2f %14.2f\n", f.frame, f.e3d_mm, f.e2d_disagreement,
                    f.e2d_model_to_data_px, f.e2d_data_to_model_px);
      else
        std::printf("%6d %9s %12s %14s %14s  %s\n", f.frame, "-", "-", "-", "-", f.note.c_str());
    }
    std::printf("scored %d/%zu frames: E3D %.2f mm, E2D disagreement %.3f, model->data %.2f px, "
                "data->model %.2f px\n",
                report.scored_frames, report.frames.size(), report.mean_e3d_mm, report.mean_e2d_disagreement,
                report.mean_e2d_model_to_data_px, report.mean_e2d_data_to_model_px);
  }
  if (!o.out.empty()) {
    GH_RETURN_IF_ERROR(WriteFileAtomically(o.out, FitQualityReportJson(report)));
    if (!o.quiet) std::printf("wrote %s\n", o.out.c_str());
  }
  return Status::Ok();
}

// The three questions the confidence answers (docs/hand_finding.md, "Confidence"), as
// (score, label) sets over the samples; `score` of a sample with a reported pose.
struct RocSet {
  const char* name;
  std::vector<double> scores;
  std::vector<bool> labels;
};
std::vector<RocSet> RocSets(const std::vector<ConfidenceSample>& samples,
                            const std::function<double(const ConfidenceSample&)>& score) {
  std::vector<RocSet> sets = {{"hand / no hand", {}, {}}, {"good / bad fit", {}, {}}, {"good hand pose / rest", {}, {}}};
  for (const ConfidenceSample& s : samples) {
    // All frames: is there a hand (nothing reported scores below every confidence).
    sets[0].scores.push_back(s.reported ? score(s) : -1.0);
    sets[0].labels.push_back(s.hand);
    if (!s.reported) continue;
    if (s.hand) {  // frames with a hand and a pose: is the pose good
      sets[1].scores.push_back(score(s));
      sets[1].labels.push_back(s.good);
    }
    sets[2].scores.push_back(score(s));  // every pose: a good pose of a hand, or not
    sets[2].labels.push_back(s.good);
  }
  return sets;
}

// The (sequence, poses) pairs to pool: the lines "SEQ POSES" of --roc-list, or --gt/--pred.
Status ReadRocPairs(const EvalCliOptions& o, std::vector<std::pair<std::string, std::string>>* pairs) {
  if (o.roc_list.empty()) {
    if (o.gt.empty() || o.pred.empty())
      return Status::Error("--roc needs --gt SEQ --pred POSES or --roc-list FILE");
    pairs->emplace_back(o.gt, o.pred);
    return Status::Ok();
  }
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(o.roc_list, &text));
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    std::istringstream words(line);
    std::string seq, pred, extra;
    if (!(words >> seq) || seq[0] == '#') continue;
    if (!(words >> pred) || (words >> extra))
      return Status::Error(o.roc_list + ":" + std::to_string(number) + ": need \"SEQ POSES\"");
    pairs->emplace_back(seq, pred);
  }
  if (pairs->empty()) return Status::Error(o.roc_list + ": no \"SEQ POSES\" lines");
  return Status::Ok();
}

// The labelled confidence samples of every pair, pooled in order.
Status CollectConfidenceSamples(const std::vector<std::pair<std::string, std::string>>& pairs,
                                std::vector<ConfidenceSample>* samples) {
  for (const auto& [seq, pred] : pairs) {
    std::vector<GroundTruthFrame> gt;
    GH_RETURN_IF_ERROR(LoadGroundTruth(seq, &gt));
    std::vector<PoseRecord> predictions;
    const std::string pred_path = PosesPath(pred);
    GH_RETURN_IF_ERROR(ReadPosesJsonl(pred_path, &predictions));
    std::vector<ConfidenceSample> part;
    GH_RETURN_IF_ERROR(
        LabelConfidenceSamples(gt, predictions, ConfidenceSampleOptions(), &part).WithContext(pred_path));
    samples->insert(samples->end(), part.begin(), part.end());
  }
  return Status::Ok();
}

// Refits the logistic confidence on the reported poses (--fit-confidence), picks the
// highest threshold that keeps min_tpr of the good poses, and prints the fit and other
// operating points.
Status RefitConfidence(const EvalCliOptions& o, const std::vector<ConfidenceSample>& samples,
                       const std::vector<ConfidenceCues>& cues, ConfidenceOptions* fitted,
                       double* fitted_threshold) {
  std::vector<std::array<double, kNumConfidenceFeatures>> features;
  std::vector<bool> labels;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].reported) continue;
    features.push_back(ConfidenceFeatures(cues[i], *fitted));
    labels.push_back(samples[i].good);
  }
  ConfidenceFitSummary summary;
  GH_RETURN_IF_ERROR(FitConfidenceModel(features, labels, ConfidenceFitOptions(), fitted, &summary));
  // The threshold: the highest that keeps min_tpr of the good poses.
  std::vector<double> good_scores;
  for (size_t i = 0; i < samples.size(); ++i)
    if (samples[i].reported && samples[i].good) good_scores.push_back(ConfidenceFromCues(cues[i], *fitted));
  std::sort(good_scores.begin(), good_scores.end());
  const size_t lost = static_cast<size_t>(std::floor((1.0 - o.min_tpr) * good_scores.size()));
  *fitted_threshold = good_scores.empty() ? 0.5 : good_scores[std::min(lost, good_scores.size() - 1)];
  std::printf("logistic fit on %zu poses (%s, %d iterations, mean log-likelihood %.4f):\n", features.size(),
              summary.message.c_str(), summary.iterations, summary.log_likelihood);
  std::printf("  bias = %.4f;\n  weights = {", fitted->bias);
  for (int k = 0; k < kNumConfidenceFeatures; ++k)
    std::printf("%s%.4f", k ? ", " : "", fitted->weights[k]);
  std::printf("};  // ");
  for (int k = 0; k < kNumConfidenceFeatures; ++k) std::printf("%s%s", k ? ", " : "", ConfidenceFeatureNames()[k]);
  std::printf("\n  threshold keeping %.1f %% of the good poses: %.4f\n", 100 * o.min_tpr, *fitted_threshold);
  // Other operating points of the refitted confidence, over all poses.
  std::vector<double> all_scores;
  std::vector<bool> all_labels;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].reported) continue;
    all_scores.push_back(ConfidenceFromCues(cues[i], *fitted));
    all_labels.push_back(samples[i].good);
  }
  for (double tpr : {0.95, 0.98, 0.99, 0.995, 0.999}) {
    const size_t k = std::min(good_scores.size() - 1, static_cast<size_t>(std::floor((1.0 - tpr) * good_scores.size())));
    const RocOperatingPoint p = RocAtThreshold(all_scores, all_labels, good_scores[k]);
    std::printf("  TPR %.3f: threshold %.4f, FPR %.4f (%d of %d bad poses kept)\n", p.tpr, p.threshold, p.fpr,
                p.false_positives, p.false_positives + p.true_negatives);
  }
  return Status::Ok();
}

void PrintSampleCounts(const std::vector<ConfidenceSample>& samples, size_t sequences) {
  int hand = 0, reported_hand = 0, good = 0, nohand_reported = 0, nohand_tracked = 0, hand_tracked = 0;
  for (const ConfidenceSample& s : samples) {
    hand += s.hand;
    reported_hand += s.hand && s.reported;
    good += s.good;
    hand_tracked += s.hand && s.tracked;
    nohand_reported += !s.hand && s.reported;
    nohand_tracked += !s.hand && s.tracked;
  }
  std::printf("%zu frames from %zu sequences: %d with a hand (%d with a pose: %d good < 20 mm, %d bad; %d "
              "tracked), %zu without (%d with a pose, %d tracked)\n",
              samples.size(), sequences, hand, reported_hand, good, reported_hand - good, hand_tracked,
              samples.size() - hand, nohand_reported, nohand_tracked);
}

// A confidence score to judge, with its operating threshold.
struct RocScore {
  std::string name;
  std::function<double(const ConfidenceSample&)> score;
  double threshold;
};

// The ROC curves and operating points of every score on every set, as printed, drawn and
// written to --out.
struct RocResults {
  std::vector<RocCurve> curves;
  std::vector<std::string> labels;
  std::vector<RocOperatingPoint> points;
  nlohmann::ordered_json json;  // --out
};

RocResults ComputeRocTable(const std::vector<ConfidenceSample>& samples, const std::vector<RocScore>& scores) {
  RocResults r;
  r.curves.reserve(scores.size() * 3);
  r.json = {{"frames", samples.size()}, {"scores", nlohmann::ordered_json::array()}};
  // A value or null (JSON has no NaN).
  auto number = [](bool valid, double v) { return valid && std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  std::printf("%-26s %-22s %7s %9s %7s %7s\n", "score", "set", "AUC", "threshold", "TPR", "FPR");
  for (size_t k = 0; k < scores.size(); ++k) {
    const std::vector<RocSet> sets = RocSets(samples, scores[k].score);
    nlohmann::ordered_json score = {
        {"score", scores[k].name}, {"threshold", scores[k].threshold}, {"sets", nlohmann::ordered_json::array()}};
    for (size_t j = 0; j < sets.size(); ++j) {
      RocCurve curve;
      const Status s = ComputeRoc(sets[j].scores, sets[j].labels, &curve);
      const RocOperatingPoint p = RocAtThreshold(sets[j].scores, sets[j].labels, scores[k].threshold);
      score["sets"].push_back({{"set", sets[j].name},
                               {"auc", number(s.ok(), curve.auc)},
                               {"tpr", number(true, p.tpr)},
                               {"fpr", number(true, p.fpr)},
                               {"positives", p.true_positives + p.false_negatives},
                               {"negatives", p.false_positives + p.true_negatives}});
      if (!s.ok()) {
        std::printf("%-26s %-22s %7s %9.4f %7.4f %7.4f  (%s)\n", scores[k].name.c_str(), sets[j].name, "-",
                    scores[k].threshold, p.tpr, p.fpr, s.message().c_str());
        continue;
      }
      std::printf("%-26s %-22s %7.4f %9.4f %7.4f %7.4f  (%d+ / %d-)\n", scores[k].name.c_str(), sets[j].name,
                  curve.auc, scores[k].threshold, p.tpr, p.fpr, curve.positives, curve.negatives);
      r.curves.push_back(std::move(curve));
      r.labels.push_back(scores[k].name + ", " + sets[j].name);
      r.points.push_back(p);
    }
    r.json["scores"].push_back(std::move(score));
  }
  return r;
}

Status RunRoc(const EvalCliOptions& o) {
  std::vector<std::pair<std::string, std::string>> pairs;
  GH_RETURN_IF_ERROR(ReadRocPairs(o, &pairs));
  if (!(o.min_tpr > 0 && o.min_tpr <= 1)) return Status::Error("--min-tpr must be in (0, 1]");
  std::vector<ConfidenceSample> samples;
  GH_RETURN_IF_ERROR(CollectConfidenceSamples(pairs, &samples));
  const TrackerOptions tracker_options;
  // The cues of every reported pose (poses.jsonl's confidence_cues).
  std::vector<ConfidenceCues> cues(samples.size());
  bool have_cues = true;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].reported) continue;
    const Status s = ConfidenceCuesFromMap(samples[i].cues, &cues[i]);
    if (!s.ok()) {
      if (o.fit_confidence) return s.WithContext("frame " + std::to_string(samples[i].frame));
      have_cues = false;
    }
  }
  ConfidenceOptions fitted = tracker_options.confidence;
  double fitted_threshold = o.threshold;
  if (o.fit_confidence) GH_RETURN_IF_ERROR(RefitConfidence(o, samples, cues, &fitted, &fitted_threshold));
  PrintSampleCounts(samples, pairs.size());

  std::vector<RocScore> scores;
  if (have_cues)
    scores.push_back({"similarity (before)",
                      [&](const ConfidenceSample& s) {
                        return SimilarityConfidence(cues[&s - samples.data()].similarity,
                                                    tracker_options.confidence_low, tracker_options.confidence_high);
                      },
                      o.similarity_threshold});
  scores.push_back({"confidence (poses.jsonl)", [](const ConfidenceSample& s) { return s.confidence; }, o.threshold});
  if (o.fit_confidence)
    scores.push_back({"refitted",
                      [&](const ConfidenceSample& s) { return ConfidenceFromCues(cues[&s - samples.data()], fitted); },
                      fitted_threshold});
  const RocResults results = ComputeRocTable(samples, scores);
  if (!o.out.empty()) {
    GH_RETURN_IF_ERROR(WriteFileAtomically(o.out, results.json.dump(2) + "\n"));
    if (!o.quiet) std::printf("wrote %s\n", o.out.c_str());
  }
  if (!o.plot.empty()) {
    std::vector<const RocCurve*> drawn;
    for (const RocCurve& c : results.curves) drawn.push_back(&c);
    GH_RETURN_IF_ERROR(WriteRocPng(o.plot, o.label.empty() ? "ROC of the confidence" : o.label, drawn,
                                   results.labels, results.points, 900, 640));
    if (!o.quiet) std::printf("wrote %s\n", o.plot.c_str());
  }
  return Status::Ok();
}

Status RunEval(const EvalCliOptions& o) {
  if (o.roc) return RunRoc(o);
  if (o.fit_quality) return RunFitQuality(o);
  if (o.gt.empty()) return Status::Error("--gt SEQ is required (or --fit-quality --seq SEQ)");
  std::vector<GroundTruthFrame> gt;
  GH_RETURN_IF_ERROR(LoadGroundTruth(o.gt, &gt));
  if (o.pred.empty()) return Status::Error("--pred POSES is required");
  const std::string pred_path = PosesPath(o.pred);
  if (!o.compare_labels.empty() && o.compare_labels.size() != o.compare.size())
    return Status::Error("--compare-label: give one per --compare (" + std::to_string(o.compare.size()) + ")");
  std::vector<PoseRecord> predictions;
  GH_RETURN_IF_ERROR(ReadPosesJsonl(pred_path, &predictions));

  EvalOptions options;
  options.match_handedness = !o.any_handedness;
  EvalReport report;
  GH_RETURN_IF_ERROR(Evaluate(gt, predictions, options, &report).WithContext(pred_path));

  int extra = 0;
  for (const PoseRecord& r : predictions) extra += r.frame >= static_cast<int>(gt.size()) ? 1 : 0;
  if (!o.quiet) {
    std::printf("ground truth  %s\npredictions   %s\n", o.gt.c_str(), pred_path.c_str());
    if (extra > 0) std::printf("note: %d predicted frames beyond the ground truth were ignored\n", extra);
    std::fputs(FormatEvalTable(report).c_str(), stdout);
  }
  // Several hands in the ground truth: per hand, identities and left/right (eval/hands.h).
  bool several_hands = false;
  for (const GroundTruthFrame& g : gt) several_hands = several_hands || g.hands.size() > 1;
  if (several_hands || !o.hands_out.empty()) {
    HandsEvalReport hands;
    GH_RETURN_IF_ERROR(EvaluateHands(gt, predictions, HandsEvalOptions(), &hands).WithContext(pred_path));
    if (!o.quiet) std::fputs(("per hand:\n" + FormatHandsEvalTable(hands)).c_str(), stdout);
    if (!o.hands_out.empty()) GH_RETURN_IF_ERROR(WriteFileAtomically(o.hands_out, HandsEvalReportToJson(hands)));
  }
  if (!o.out.empty()) {
    GH_RETURN_IF_ERROR(WriteEvalReport(o.out, report));
    if (!o.quiet) std::printf("wrote %s\n", o.out.c_str());
  }
  // Extra curves: the same ground truth against other predictions.
  std::vector<EvalReport> others(o.compare.size());
  std::vector<const EvalReport*> curves = {&report};
  std::vector<std::string> labels = {o.label.empty() ? DefaultLabel(pred_path) : o.label};
  for (size_t c = 0; c < o.compare.size(); ++c) {
    const std::string path = PosesPath(o.compare[c]);
    std::vector<PoseRecord> records;
    GH_RETURN_IF_ERROR(ReadPosesJsonl(path, &records));
    GH_RETURN_IF_ERROR(Evaluate(gt, records, options, &others[c]).WithContext(path));
    curves.push_back(&others[c]);
    labels.push_back(o.compare_labels.empty() ? DefaultLabel(path) : o.compare_labels[c]);
    if (!o.quiet)
      std::printf("compare %-20s fingertip mean %.2f mm, median %.2f mm, %d/%d failed  (%s)\n",
                  labels.back().c_str(), others[c].mean_fingertip_error_mm,
                  others[c].median_fingertip_error_mm, others[c].failed_frames, others[c].frames, path.c_str());
  }
  if (!o.plot.empty()) {
    GH_RETURN_IF_ERROR(WriteErrorCurvesPng(o.plot, curves, labels));
    if (!o.quiet) std::printf("wrote %s\n", o.plot.c_str());
  }
  return Status::Ok();
}

void AddEvalFlags(CLI::App* sub, EvalCliOptions* opts) {
  sub->add_option("--gt", opts->gt, "Sequence folder with groundtruth.jsonl (or the .jsonl itself)");
  sub->add_option("--pred", opts->pred, "poses.jsonl written by `gausshand track` (or its folder)");
  sub->add_option("--out", opts->out, "Write the report as JSON (report.json)");
  sub->add_option("--plot", opts->plot, "Write the fraction-of-frames curve as a PNG");
  sub->add_option("--hands-out", opts->hands_out,
                  "Write the per-hand report (identities, left/right; docs/two_hands.md) as JSON");
  sub->add_option("--label", opts->label, "Name of the curve in the plot's legend (default: the "
                                          "predictions' folder name)");
  sub->add_option("--compare", opts->compare,
                  "More poses.jsonl to score against the same ground truth, drawn as extra curves "
                  "(repeatable)");
  sub->add_option("--compare-label", opts->compare_labels, "Legend name per --compare (repeatable)");
  sub->add_flag("--any-handedness", opts->any_handedness,
                "Match predicted hands to ground-truth hands regardless of handedness");
  sub->add_flag("--fit-quality", opts->fit_quality,
                "No ground truth: score how well the poses explain the depth of --seq (E3D, E2D; "
                "docs/sequences.md)");
  sub->add_option("--seq", opts->seq, "--fit-quality: the sequence folder the poses were tracked on");
  sub->add_flag("--roc", opts->roc,
                "The confidence's ROC (hand / no hand, good / bad fit < 20 mm, good hand pose / rest): AUC and "
                "TPR/FPR at --threshold; --plot draws the curves, --out writes them as JSON");
  sub->add_option("--roc-list", opts->roc_list, "--roc: a file of \"SEQ POSES\" lines, pooled");
  sub->add_option("--threshold", opts->threshold,
                  "--roc: the confidence's threshold (default TrackerOptions::lost_confidence)");
  sub->add_option("--similarity-threshold", opts->similarity_threshold,
                  "--roc: the threshold of the similarity confidence (the confidence before calibration)");
  sub->add_flag("--fit-confidence", opts->fit_confidence,
                "--roc: fit the logistic confidence to the samples (ConfidenceOptions) and choose the "
                "threshold keeping --min-tpr of the good poses");
  sub->add_option("--min-tpr", opts->min_tpr, "--fit-confidence: true-positive rate to keep (default 0.99)");
}

}  // namespace

void AddEvalCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddEvalFlags, RunEval);
}

}  // namespace gausshand::cli

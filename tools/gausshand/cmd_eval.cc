// gausshand eval --gt SEQ --pred DIR/poses.jsonl [--out report.json] [--plot curve.png]:
// scores tracker output against a sequence's ground truth (io/evaluation.h) and prints the
// error table.
// gausshand eval --fit-quality --seq SEQ --pred DIR/poses.jsonl [--out report.json]: fit
// quality without ground truth, E3D and E2D per frame and overall (io/fit_quality.h).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/core/file_util.h"
#include "gausshand/io/evaluation.h"
#include "gausshand/io/fit_quality.h"
#include "gausshand/io/sequence.h"

namespace gausshand::cli {
namespace {

struct EvalCliOptions {
  std::string gt;    // sequence folder, or a groundtruth.jsonl file
  std::string pred;  // poses.jsonl, or the folder holding it
  std::string out;
  std::string plot;
  std::string label;
  std::vector<std::string> compare;         // more poses.jsonl, extra curves in the plot
  std::vector<std::string> compare_labels;  // their legend names
  bool any_handedness = false;
  bool fit_quality = false;
  std::string seq;  // --fit-quality: the tracked sequence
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

int RunFitQuality(const EvalCliOptions& o) {
  if (o.seq.empty()) return Fail("eval", Status::Error("--fit-quality needs --seq SEQ (the tracked sequence)"));
  SequenceReader reader;
  Status s = reader.Open(o.seq);
  if (!s.ok()) return Fail("eval", s);
  const std::string pred_path = PosesPath(o.pred);
  std::vector<PoseRecord> predictions;
  s = ReadPosesJsonl(pred_path, &predictions);
  if (!s.ok()) return Fail("eval", s);
  FitQualityOptions options;
  FitQualityReport report;
  size_t next = 0;
  for (int i = 0; i < reader.info().frame_count; ++i) {
    while (next < predictions.size() && predictions[next].frame < i) ++next;
    FitQualityFrame f;
    f.frame = i;
    if (next >= predictions.size() || predictions[next].frame != i) {
      f.note = "no record in " + pred_path;
    } else {
      Frame frame;
      s = reader.ReadFrame(i, &frame);
      if (s.ok()) s = EvaluateFitQuality(frame, predictions[next], options, &f);
      if (!s.ok()) return Fail("eval", s);
    }
    report.frames.push_back(f);
  }
  SummarizeFitQuality(&report);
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
    s = WriteFileAtomically(o.out, FitQualityReportJson(report));
    if (!s.ok()) return Fail("eval", s);
    if (!o.quiet) std::printf("wrote %s\n", o.out.c_str());
  }
  return 0;
}

int RunEval(const EvalCliOptions& o) {
  if (o.fit_quality) return RunFitQuality(o);
  if (o.gt.empty()) return Fail("eval", Status::Error("--gt SEQ is required (or --fit-quality --seq SEQ)"));
  std::vector<GroundTruthFrame> gt;
  Status s = LoadGroundTruth(o.gt, &gt);
  if (!s.ok()) return Fail("eval", s);
  const std::string pred_path = PosesPath(o.pred);
  if (!o.compare_labels.empty() && o.compare_labels.size() != o.compare.size())
    return Fail("eval", Status::Error("--compare-label: give one per --compare (" +
                                      std::to_string(o.compare.size()) + ")"));
  std::vector<PoseRecord> predictions;
  s = ReadPosesJsonl(pred_path, &predictions);
  if (!s.ok()) return Fail("eval", s);

  EvalOptions options;
  options.match_handedness = !o.any_handedness;
  EvalReport report;
  s = Evaluate(gt, predictions, options, &report);
  if (!s.ok()) return Fail("eval", s.WithContext(pred_path));

  int extra = 0;
  for (const PoseRecord& r : predictions) extra += r.frame >= static_cast<int>(gt.size()) ? 1 : 0;
  if (!o.quiet) {
    std::printf("ground truth  %s\npredictions   %s\n", o.gt.c_str(), pred_path.c_str());
    if (extra > 0) std::printf("note: %d predicted frames beyond the ground truth were ignored\n", extra);
    std::fputs(FormatEvalTable(report).c_str(), stdout);
  }
  if (!o.out.empty()) {
    s = WriteEvalReport(o.out, report);
    if (!s.ok()) return Fail("eval", s);
    if (!o.quiet) std::printf("wrote %s\n", o.out.c_str());
  }
  // Extra curves: the same ground truth against other predictions.
  std::vector<EvalReport> others(o.compare.size());
  std::vector<const EvalReport*> curves = {&report};
  std::vector<std::string> labels = {o.label.empty() ? DefaultLabel(pred_path) : o.label};
  for (size_t c = 0; c < o.compare.size(); ++c) {
    const std::string path = PosesPath(o.compare[c]);
    std::vector<PoseRecord> records;
    s = ReadPosesJsonl(path, &records);
    if (s.ok()) s = Evaluate(gt, records, options, &others[c]).WithContext(path);
    if (!s.ok()) return Fail("eval", s);
    curves.push_back(&others[c]);
    labels.push_back(o.compare_labels.empty() ? DefaultLabel(path) : o.compare_labels[c]);
    if (!o.quiet)
      std::printf("compare %-20s fingertip mean %.2f mm, median %.2f mm, %d/%d failed  (%s)\n",
                  labels.back().c_str(), others[c].mean_fingertip_error_mm,
                  others[c].median_fingertip_error_mm, others[c].failed_frames, others[c].frames, path.c_str());
  }
  if (!o.plot.empty()) {
    s = WriteErrorCurvesPng(o.plot, curves, labels);
    if (!s.ok()) return Fail("eval", s);
    if (!o.quiet) std::printf("wrote %s\n", o.plot.c_str());
  }
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App* app, int* exit_code) {
  auto opts = std::make_shared<EvalCliOptions>();
  CLI::App* sub = app->add_subcommand(
      "eval", "Score tracked poses against ground truth: fingertip/joint errors in mm, "
              "fraction of frames within 10..100 mm, failures, gesture accuracy");
  sub->add_option("--gt", opts->gt, "Sequence folder with groundtruth.jsonl (or the .jsonl itself)");
  sub->add_option("--pred", opts->pred, "poses.jsonl written by `gausshand track` (or its folder)")
      ->required();
  sub->add_option("--out", opts->out, "Write the report as JSON (report.json)");
  sub->add_option("--plot", opts->plot, "Write the fraction-of-frames curve as a PNG");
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
  sub->add_flag("--quiet", opts->quiet, "Print only errors");
  sub->callback([opts, exit_code]() { *exit_code = RunEval(*opts); });
}

}  // namespace gausshand::cli

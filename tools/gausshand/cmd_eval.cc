// gausshand eval --gt SEQ --pred DIR/poses.jsonl [--out report.json] [--plot curve.png]:
// scores tracker output against a sequence's ground truth (io/evaluation.h) and prints the
// error table.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/io/evaluation.h"
#include "gausshand/io/sequence.h"

namespace gausshand::cli {
namespace {

struct EvalCliOptions {
  std::string gt;    // sequence folder, or a groundtruth.jsonl file
  std::string pred;  // poses.jsonl, or the folder holding it
  std::string out;
  std::string plot;
  std::string label;
  bool any_handedness = false;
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

int RunEval(const EvalCliOptions& o) {
  std::vector<GroundTruthFrame> gt;
  Status s = LoadGroundTruth(o.gt, &gt);
  if (!s.ok()) return Fail("eval", s);
  std::string pred_path = o.pred;
  std::error_code ec;
  if (std::filesystem::is_directory(pred_path, ec))
    pred_path = (std::filesystem::path(pred_path) / "poses.jsonl").string();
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
  if (!o.plot.empty()) {
    std::string label = o.label;
    if (label.empty()) {
      label = std::filesystem::path(pred_path).parent_path().filename().string();
      if (label.empty() || label == ".") label = "gausshand";
    }
    s = WriteErrorCurvePng(o.plot, report, label);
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
  sub->add_option("--gt", opts->gt, "Sequence folder with groundtruth.jsonl (or the .jsonl itself)")
      ->required();
  sub->add_option("--pred", opts->pred, "poses.jsonl written by `gausshand track` (or its folder)")
      ->required();
  sub->add_option("--out", opts->out, "Write the report as JSON (report.json)");
  sub->add_option("--plot", opts->plot, "Write the fraction-of-frames curve as a PNG");
  sub->add_option("--label", opts->label, "Name of the curve in the plot's legend (default: the "
                                          "predictions' folder name)");
  sub->add_flag("--any-handedness", opts->any_handedness,
                "Match predicted hands to ground-truth hands regardless of handedness");
  sub->add_flag("--quiet", opts->quiet, "Print only errors");
  sub->callback([opts, exit_code]() { *exit_code = RunEval(*opts); });
}

}  // namespace gausshand::cli

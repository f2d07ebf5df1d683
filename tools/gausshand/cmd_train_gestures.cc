// gausshand train-gestures [--out-dir DIR] [--train N] [--test N] [--states S]
//   [--out-degree D] [--seed S]: regenerates the shipped gesture models from synthetic data:
// robot_hmms.json (left-right HMMs of the five robot commands, Baum-Welch on synthetic
// performances, then tested on unseen ones: prints the recognition rate and confusion
// matrix) and dollar_templates.json (parametric digit and shape strokes for tracing).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/core/file_util.h"
#include "gausshand/gestures/dollar.h"
#include "gausshand/gestures/dynamic.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "train-gestures",
    "Train the robot-command HMMs on synthetic performances (report the recognition "
    "rate on unseen ones) and write the $1 tracing templates",
    "Print only errors"};

struct TrainGesturesCliOptions {
  std::string out_dir;
  std::string rules;
  RobotTrainingOptions training;
  std::string report;
  bool quiet = false;
};

Status RunTrainGestures(const TrainGesturesCliOptions& o) {
  const std::string dir = PathOrShipped(o.out_dir, "gestures");
  GH_RETURN_IF_ERROR(CreateDirectories(dir));
  RuleSet rules;
  GH_RETURN_IF_ERROR(LoadRules(PathOrShipped(o.rules, "gestures/rules.json"), &rules));
  DynamicGestureModelSet set;
  RobotTrainingReport report;
  GH_RETURN_IF_ERROR(TrainRobotCommandModels(o.training, rules, &set, &report));
  const std::string hmm_path = (std::filesystem::path(dir) / "robot_hmms.json").string();
  GH_RETURN_IF_ERROR(SaveDynamicModels(hmm_path, set));
  std::vector<NamedStroke> templates;
  for (const std::string& name : SyntheticStrokeNames()) {
    Stroke stroke = SyntheticStroke(name, 32);
    for (auto& p : stroke) p *= 100.0;  // unit box -> 100 units
    templates.push_back({name, stroke});
  }
  const std::string template_path = (std::filesystem::path(dir) / "dollar_templates.json").string();
  GH_RETURN_IF_ERROR(SaveDollarTemplates(template_path, templates));
  char head[256];
  std::snprintf(head, sizeof(head),
                "robot commands: %d training segments (%d performances per command), %d-state "
                "left-right HMMs, out-degree %d; test on %d unseen performances per command\n\n",
                report.training_segments, o.training.train_per_command, o.training.states,
                o.training.out_degree, o.training.test_per_command);
  const std::string text = std::string(head) + report.Table();
  if (!o.report.empty()) GH_RETURN_IF_ERROR(WriteFileAtomically(o.report, text));
  if (!o.quiet) {
    std::fputs(text.c_str(), stdout);
    std::printf("wrote %s\nwrote %s\n", hmm_path.c_str(), template_path.c_str());
  }
  return Status::Ok();
}

void AddTrainGesturesFlags(CLI::App* sub, TrainGesturesCliOptions* o) {
  sub->add_option("--out-dir", o->out_dir, "Folder for robot_hmms.json and dollar_templates.json "
                                          "(default: models/gestures)");
  sub->add_option("--rules", o->rules, "Gesture rules giving the shapes (default: shipped)");
  sub->add_option("--train", o->training.train_per_command, "Training performances per command")
      ->capture_default_str();
  sub->add_option("--test", o->training.test_per_command, "Test performances per command")
      ->capture_default_str();
  sub->add_option("--states", o->training.states, "HMM states")->capture_default_str();
  sub->add_option("--out-degree", o->training.out_degree, "Allowed forward jumps per state")
      ->capture_default_str();
  sub->add_option("--seed", o->training.train_seed, "First training seed")->capture_default_str();
  sub->add_option("--report", o->report, "Write the confusion matrix (Markdown)");
}

}  // namespace

void AddTrainGesturesCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddTrainGesturesFlags, RunTrainGestures);
}

}  // namespace gausshand::cli

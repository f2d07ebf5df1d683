// Shared helpers of the gausshand subcommands: the one way a subcommand is registered and
// turns its Status into a message and an exit code, locating shipped defaults, list flags,
// frames of poses and ground truth, progress bars.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/model/hand_model.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/tracker/tracker.h"

namespace gausshand::cli {

// Folder of shipped defaults: $GAUSSHAND_MODELS_DIR, else the source tree's models/ (when
// built from source), else the installed share/gausshand/models.
std::string ModelsDir();
// Path of a shipped default file, e.g. DefaultModelPath("hand_sog.json").
std::string DefaultModelPath(const std::string& file);
// `path` as given on the command line, or when it is empty the shipped `file`
// (DefaultModelPath).
std::string PathOrShipped(const std::string& path, const std::string& file);

// Prints "gausshand <command>: <message>" to stderr and returns exit code 1.
int Fail(const std::string& command, const Status& status);

// What a subcommand says about itself.
struct CommandText {
  std::string name;         // e.g. "track"; also the prefix of its error messages
  std::string description;  // its line in `gausshand --help`
  std::string quiet_help;   // the help of its --quiet flag
};

// Registers the subcommand `text.name` on `app`, every subcommand the same way: its
// `Options` (default-constructed, shared by the flags and the callback; a struct with a
// `bool quiet`), `add_flags(sub, &options)` declaring its positionals and flags, then
// --quiet (last in its help); after parsing `run(options)` runs, and its Status is the exit
// code: 0, or 1 with Fail's one line. Returns the subcommand.
template <typename Options>
CLI::App* AddCommand(CLI::App* app, int* exit_code, const CommandText& text,
                     void (*add_flags)(CLI::App* sub, Options* options),
                     Status (*run)(const Options& options)) {
  auto options = std::make_shared<Options>();
  CLI::App* sub = app->add_subcommand(text.name, text.description);
  add_flags(sub, options.get());
  sub->add_flag("--quiet", options->quiet, text.quiet_help);
  sub->callback([options, exit_code, run, name = text.name] {
    const Status status = run(*options);
    *exit_code = status.ok() ? 0 : Fail(name, status);
  });
  return sub;
}

// The subcommand as it was called, for provenance: "gausshand NAME" and every option given
// with its values (the positionals left over included).
std::string CommandLine(const CLI::App& sub);

// The handedness a sequence.json or poses.jsonl names: "left", else right.
Handedness HandednessNamed(const std::string& name);
// `model` for the hand of a sequence (SequenceInfo::handedness): mirrored when it is the
// other hand, as track, fit-model and eval-guidance use it.
void MatchSequenceHand(const SequenceInfo& info, HandModel* model);

// One line of poses.jsonl for frame number `i` (track: the sequence index; live: the
// source's frame index): hand 0 in the world frame when one was found (with the
// confidence and its cues), and the stage timings of `r`.
PoseRecord TrackedPoseRecord(int i, const Frame& frame, const HandModel& model, const TrackResult& r);

// Ground truth as read (the sequence's world frame) moved into the depth camera's frame, to
// start or score the tracker, detections and fits: joints and DOFs of every hand.
void GroundTruthToDepthCamera(const Camera& depth_camera, std::vector<GroundTruthFrame>* frames);

// The items of a comma-separated list ("0.1,2,-3" -> "0.1", "2", "-3"; "" -> none; an
// empty item where two commas meet).
std::vector<std::string> SplitCommas(const std::string& text);
// A finite number written out whole ("2.5", "-3e-2"); false for "", "2x", "nan", "inf".
bool ParseFiniteNumber(const std::string& text, double* value);
// Comma-separated finite numbers ("0.1,2,-3") of the option `flag`; an error naming the
// flag and the item that is not a number.
Status ParseNumberList(const std::string& flag, const std::string& text,
                       std::vector<double>* values);
// Comma-separated positive integers ("24,42,100") of the option `flag`; an error naming the
// flag and the item that is not one.
Status ParsePositiveInts(const std::string& flag, const std::string& text,
                         std::vector<int>* values);

// A one-line progress bar on stderr, drawn only when stderr is a terminal and not quiet.
class Progress {
 public:
  Progress(const std::string& label, int total, bool quiet);
  ~Progress();
  void Update(int done);

 private:
  std::string label_;
  int total_;
  bool enabled_;
};

}  // namespace gausshand::cli

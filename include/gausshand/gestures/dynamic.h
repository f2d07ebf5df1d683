// Dynamic gestures: a hand shape that changes while the hand moves ("close the fist and
// push right"), recognized by left-right discrete HMMs (hmm.h) over symbols that combine the
// static gesture and the quantized palm motion, as in the HMM gesture systems that
// gausshand's gesture layer follows (e.g. the five robot commands closed-open-forward,
// closed-open-right, closed-open-left, open-closed-right, open-closed-left).
//
// Symbols: every k frames (frames_per_symbol) one symbol s = shape * 7 + motion, where
// shape is the index in `shapes` of the first listed static gesture whose rule holds in
// most of the k frames (or shapes.size() for "other"), and motion is the palm displacement
// over those frames quantized to still (speed below still_speed_mps) or its dominant camera
// axis: 1 +x right, 2 -x left, 3 -y up, 4 +y down, 5 -z forward (towards the camera),
// 6 +z backward. The palm position is the mean of the rigid palm joints (wrist, palm,
// metacarpals and knuckles), which averages out joint jitter.
//
// Spotting (automatic start and end): a symbol is "rest" when the palm is still and the
// shape equals the previous symbol's. A segment starts at the first non-rest symbol (with
// `pre_roll_symbols` rest symbols before it, which carry the starting shape) and ends after
// `end_rest_symbols` consecutive rest symbols (kept: they carry the final shape) or at
// `max_symbols`. Segments with fewer than `min_active_symbols` non-rest symbols are
// dropped. A segment is classified by the highest forward log-likelihood among the models
// and accepted when it beats a garbage (threshold) model, a unigram over all training
// symbols, by `min_margin` nats.
//
// File format (models/gestures/robot_hmms.json; see docs/gestures.md):
//   {"format": "gausshand.dynamic_gestures", "version": 1,
//    "symbols": {"frames_per_symbol": 3, "still_speed_mps": 0.06, "shapes": ["fist", "open"]},
//    "spotting": {"pre_roll_symbols": 2, "end_rest_symbols": 3, "min_active_symbols": 3,
//                 "max_symbols": 60, "min_margin": 0.0},
//    "models": [{"name": ..., "end_in_last_state": true, "pi": [...], "a": [[...]],
//                "b": [[...]]}, ...],
//    "garbage": {"pi": [1], "a": [[1]], "b": [[...]]},
//    "training": {...free-form provenance...}}
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/gestures/hmm.h"
#include "gausshand/gestures/rules.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand {

constexpr int kNumMotionSymbols = 7;
// "still", "right", "left", "up", "down", "forward", "backward".
const char* MotionSymbolName(int motion);

struct DynamicSymbolOptions {
  int frames_per_symbol = 3;                       // k
  double still_speed_mps = 0.06;                   // below: motion symbol "still"
  std::vector<std::string> shapes = {"fist", "open"};

  bool IsValid(std::string* error) const;
  int num_symbols() const { return static_cast<int>(shapes.size() + 1) * kNumMotionSymbols; }
};

struct DynamicSpottingOptions {
  int pre_roll_symbols = 2;
  int end_rest_symbols = 3;
  int min_active_symbols = 3;
  int max_symbols = 60;
  double min_margin = 0.0;  // nats over the garbage model

  bool IsValid(std::string* error) const;
};

// Quantized motion (0..6) of a displacement over dt seconds.
int MotionSymbol(const Eigen::Vector3d& displacement_m, double dt_s, double still_speed_mps);
// Mean of the rigid palm joints (metres, camera frame).
Eigen::Vector3d PalmCentroid(const HandJoints& joints);

struct DynamicSegment {
  std::vector<int> symbols;
  int start_frame = 0;
  int end_frame = 0;
  double start_time_s = 0.0;
  double end_time_s = 0.0;
};

// Turns per-frame (shape, palm position) into symbols and spots segments.
class DynamicGestureSpotter {
 public:
  DynamicGestureSpotter(const DynamicSymbolOptions& symbols, const DynamicSpottingOptions& spotting);

  // `shape` in [0, shapes.size()] (the last value = other). Returns true when a segment
  // ended in this frame, and fills *segment.
  bool Push(int frame, double time_s, int shape, const Eigen::Vector3d& palm_m,
            DynamicSegment* segment);
  // Ends a segment still open at the end of a stream; true (and *segment) when it counts.
  bool Flush(DynamicSegment* segment);
  void Reset();
  // Symbols emitted so far (for inspection and training).
  const std::vector<int>& history() const { return history_; }

 private:
  bool EndSegment(DynamicSegment* segment);

  DynamicSymbolOptions symbol_options_;
  DynamicSpottingOptions spotting_options_;
  std::vector<int> shape_votes_;
  int frames_in_symbol_ = 0;
  bool have_anchor_ = false;
  Eigen::Vector3d anchor_palm_ = Eigen::Vector3d::Zero();
  double anchor_time_s_ = 0.0;
  int previous_shape_ = -1;
  std::vector<int> history_;
  std::vector<int> recent_;  // last pre_roll_symbols symbols while idle
  bool in_segment_ = false;
  DynamicSegment current_;
  int active_count_ = 0;
  int rest_run_ = 0;
  int symbol_start_frame_ = 0;
  double symbol_start_time_s_ = 0.0;
};

struct DynamicGestureModelSet {
  DynamicSymbolOptions symbols;
  DynamicSpottingOptions spotting;
  std::vector<std::string> names;
  std::vector<DiscreteHmm> models;
  DiscreteHmm garbage;
  std::string training_note;  // provenance, stored in "training"
};

struct DynamicRecognition {
  int model = -1;  // best model, -1 when there are none
  std::string name;
  double log_likelihood = 0.0;
  double garbage_log_likelihood = 0.0;
  bool accepted = false;
  // Per-symbol margin over the garbage model mapped to (0, 1): 1 / (1 + exp(-margin / T)).
  double score = 0.0;
};

DynamicRecognition ClassifyDynamicSegment(const DynamicGestureModelSet& set,
                                          const std::vector<int>& symbols);

// The shape index of one frame: the first of `shapes` that is active in `scores` (the
// EvaluateRules output of `rules`), else shapes.size(). Shapes missing from the rules never
// match.
int ShapeIndex(const DynamicSymbolOptions& options, const RuleSet& rules,
               const std::vector<RuleScore>& scores);

Status ParseDynamicModels(const std::string& text, const std::string& source,
                          DynamicGestureModelSet* set);
Status LoadDynamicModels(const std::string& path, DynamicGestureModelSet* set);
std::string SerializeDynamicModels(const DynamicGestureModelSet& set);
Status SaveDynamicModels(const std::string& path, const DynamicGestureModelSet& set);

// Training the robot commands on synthetic performances (synthetic.h).
struct RobotTrainingOptions {
  int train_per_command = 40;
  int test_per_command = 40;
  uint32_t train_seed = 1000;   // performance seeds train_seed + i
  uint32_t test_seed = 900000;  // disjoint from the training seeds
  // Training draws speed in [0.7, 1.4] and hand scale in [0.85, 1.15]; testing uses wider,
  // partly unseen ranges: speed [0.6, 1.7], hand scale [0.75, 1.3], and left hands too.
  int states = 6;
  int out_degree = 2;
  HmmTrainOptions train;
  DynamicSymbolOptions symbols;
  DynamicSpottingOptions spotting;

  bool IsValid(std::string* error) const;
};

struct RobotTrainingReport {
  std::vector<std::string> names;  // commands; confusion columns add "none" at the end
  std::vector<std::vector<int>> confusion;  // [true][predicted]
  int tests = 0;
  int correct = 0;
  int training_segments = 0;
  double recognition_rate() const { return tests > 0 ? static_cast<double>(correct) / tests : 0; }
  std::string Table() const;  // Markdown confusion matrix
};

// Generates training performances, spots their segments, trains one left-right HMM per
// command and the garbage model, then tests on unseen performances (the whole stream of
// each performance: correct when the only accepted segment carries the right label).
Status TrainRobotCommandModels(const RobotTrainingOptions& options, const RuleSet& rules,
                               DynamicGestureModelSet* set, RobotTrainingReport* report);
// Recognizes the accepted dynamic gestures in a stream of joints (one hand).
std::vector<DynamicRecognition> RecognizeDynamicStream(const DynamicGestureModelSet& set,
                                                       const RuleSet& rules,
                                                       const std::vector<HandJoints>& joints,
                                                       const std::vector<double>& time_s,
                                                       Handedness handedness);

}  // namespace gausshand

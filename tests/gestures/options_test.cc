// IsValid of the gestures module's options: each invalid field is rejected by name (nested
// options by their path, "dollar.num_points"), and the functions taking them return it.
#include <cmath>

#include <gtest/gtest.h>

#include "gausshand/gestures/dollar.h"
#include "gausshand/gestures/dollar_eval.h"
#include "gausshand/gestures/dynamic.h"
#include "gausshand/gestures/engine.h"
#include "gausshand/gestures/features.h"
#include "gausshand/gestures/hmm.h"
#include "gausshand/gestures/spotting.h"
#include "gausshand/gestures/synthetic.h"
#include "support/options_test_util.h"

namespace gausshand {
namespace {

TEST(GestureOptionsTest, DollarOptionsNameTheInvalidField) {
  const DollarOptions valid;
  ExpectInvalidField(valid, [](DollarOptions& o) { o.num_points = 7; }, "num_points");
  ExpectInvalidField(valid, [](DollarOptions& o) { o.square_size = INFINITY; }, "square_size");
  ExpectInvalidField(valid, [](DollarOptions& o) { o.angle_range_rad = 4; }, "angle_range_rad");
  ExpectInvalidField(valid, [](DollarOptions& o) { o.angle_precision_rad = 0; }, "angle_precision_rad");
}

TEST(GestureOptionsTest, DollarEvalOptionsNameTheInvalidField) {
  const DollarEvalOptions valid;
  ExpectInvalidField(valid, [](DollarEvalOptions& o) { o.templates_per_gesture.clear(); }, "templates_per_gesture");
  ExpectInvalidField(valid, [](DollarEvalOptions& o) { o.templates_per_gesture = {1, 0}; }, "templates_per_gesture");
  ExpectInvalidField(valid, [](DollarEvalOptions& o) { o.repetitions = 0; }, "repetitions");
  ExpectInvalidField(valid, [](DollarEvalOptions& o) { o.dollar.num_points = 1; }, "dollar.num_points");
}

TEST(GestureOptionsTest, DynamicOptionsNameTheInvalidField) {
  const DynamicSymbolOptions symbols;
  ExpectInvalidField(symbols, [](DynamicSymbolOptions& o) { o.frames_per_symbol = 0; }, "frames_per_symbol");
  ExpectInvalidField(symbols, [](DynamicSymbolOptions& o) { o.still_speed_mps = NAN; }, "still_speed_mps");
  ExpectInvalidField(symbols, [](DynamicSymbolOptions& o) { o.shapes.push_back(""); }, "shape");
  const DynamicSpottingOptions spotting;
  ExpectInvalidField(spotting, [](DynamicSpottingOptions& o) { o.pre_roll_symbols = -1; }, "pre_roll_symbols");
  ExpectInvalidField(spotting, [](DynamicSpottingOptions& o) { o.end_rest_symbols = 0; }, "end_rest_symbols");
  ExpectInvalidField(spotting, [](DynamicSpottingOptions& o) { o.min_active_symbols = 0; }, "min_active_symbols");
  ExpectInvalidField(spotting, [](DynamicSpottingOptions& o) { o.max_symbols = 3; }, "max_symbols");
  ExpectInvalidField(spotting, [](DynamicSpottingOptions& o) { o.min_margin = NAN; }, "min_margin");
  const RobotTrainingOptions robot;
  ExpectInvalidField(robot, [](RobotTrainingOptions& o) { o.train_per_command = 0; }, "train_per_command");
  ExpectInvalidField(robot, [](RobotTrainingOptions& o) { o.test_per_command = -1; }, "test_per_command");
  ExpectInvalidField(robot, [](RobotTrainingOptions& o) { o.states = 0; }, "states");
  ExpectInvalidField(robot, [](RobotTrainingOptions& o) { o.out_degree = 0; }, "out_degree");
  ExpectInvalidField(robot, [](RobotTrainingOptions& o) { o.train.tolerance = -1; }, "train.tolerance");
  ExpectInvalidField(robot, [](RobotTrainingOptions& o) { o.symbols.frames_per_symbol = 0; },
                     "symbols.frames_per_symbol");
  ExpectInvalidField(robot, [](RobotTrainingOptions& o) { o.spotting.end_rest_symbols = 0; },
                     "spotting.end_rest_symbols");
}

TEST(GestureOptionsTest, HmmTrainOptionsNameTheInvalidFieldAndTrainReturnsIt) {
  const HmmTrainOptions valid;
  ExpectInvalidField(valid, [](HmmTrainOptions& o) { o.max_iterations = -1; }, "max_iterations");
  ExpectInvalidField(valid, [](HmmTrainOptions& o) { o.tolerance = NAN; }, "tolerance");
  ExpectInvalidField(valid, [](HmmTrainOptions& o) { o.min_emission = 0.5; }, "min_emission");
  HmmTrainOptions bad;
  bad.min_emission = -1;
  DiscreteHmm hmm = DiscreteHmm::LeftRight(3, 4, 1, true);
  HmmTrainSummary summary;
  const Status s = hmm.Train({{0, 1, 2, 3}}, bad, &summary);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("min_emission"), std::string::npos) << s.message();
}

TEST(GestureOptionsTest, FeatureSpottingAndEngineOptionsNameTheInvalidField) {
  const FeatureOptions features;
  ExpectInvalidField(features, [](FeatureOptions& o) { o.extended_threshold = 1; }, "extended_threshold");
  ExpectInvalidField(features, [](FeatureOptions& o) { o.thumb_extended_threshold = 0; },
                     "thumb_extended_threshold");
  ExpectInvalidField(features, [](FeatureOptions& o) { o.thumb_lateral_threshold = NAN; },
                     "thumb_lateral_threshold");
  ExpectInvalidField(features, [](FeatureOptions& o) { o.finger_max_bend_rad = 0; }, "finger_max_bend_rad");
  ExpectInvalidField(features, [](FeatureOptions& o) { o.thumb_max_bend_rad = 4; }, "thumb_max_bend_rad");
  const SpottingFilterOptions filter;
  ExpectInvalidField(filter, [](SpottingFilterOptions& o) { o.order = 0; }, "order");
  ExpectInvalidField(filter, [](SpottingFilterOptions& o) { o.on_threshold = 1; }, "on_threshold");
  ExpectInvalidField(filter, [](SpottingFilterOptions& o) { o.off_threshold = 0.3; }, "off_threshold");
  ExpectInvalidField(filter, [](SpottingFilterOptions& o) { o.start_window = -1; }, "start_window");
  const GestureEngineOptions engine;
  ExpectInvalidField(engine, [](GestureEngineOptions& o) { o.filter.order = 0; }, "order");
  ExpectInvalidField(engine, [](GestureEngineOptions& o) { o.trajectory_joint = 26; }, "trajectory_joint");
  ExpectInvalidField(engine, [](GestureEngineOptions& o) { o.min_trajectory_points = 1; },
                     "min_trajectory_points");
  ExpectInvalidField(engine, [](GestureEngineOptions& o) { o.min_trajectory_length = NAN; },
                     "min_trajectory_length");
  ExpectInvalidField(engine, [](GestureEngineOptions& o) { o.min_trajectory_score = INFINITY; },
                     "min_trajectory_score");
  ExpectInvalidField(engine, [](GestureEngineOptions& o) { o.dollar.angle_precision_rad = 0; },
                     "angle_precision_rad");
}

TEST(GestureOptionsTest, PerformanceOptionsNameTheInvalidField) {
  const PerformanceOptions valid;
  ExpectInvalidField(valid, [](PerformanceOptions& o) { o.fps = 0; }, "fps");
  ExpectInvalidField(valid, [](PerformanceOptions& o) { o.speed = 10; }, "speed");
  ExpectInvalidField(valid, [](PerformanceOptions& o) { o.hand_scale = 0.2; }, "hand_scale");
  ExpectInvalidField(valid, [](PerformanceOptions& o) { o.joint_jitter_m = -1; }, "joint_jitter_m");
  ExpectInvalidField(valid, [](PerformanceOptions& o) { o.dof_jitter_rad = NAN; }, "dof_jitter_rad");
  ExpectInvalidField(valid, [](PerformanceOptions& o) { o.move_distance_m = 0; }, "move_distance_m");
}

}  // namespace
}  // namespace gausshand

// Helpers shared by the gesture subcommands: converting between poses.jsonl /
// groundtruth.jsonl records (io) and the gesture engine's per-frame input and output
// (gestures). The engine itself is built by gestures/engine.h's MakeGestureEngine.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <Eigen/Geometry>

#include "gausshand/gestures/engine.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"

namespace gausshand::cli {

// The gesture flags of `track` and `live`: --gestures on|off and --gesture-rules.
struct GestureFlags {
  std::string gestures = "on";  // on: gestures and events from the gesture models
  GestureModelFiles files;
  void Add(CLI::App* sub);
  // The engine of the shipped (or --gesture-rules) models with the default options; null
  // with --gestures off. Error for another --gestures value or a model file that fails.
  Status MakeEngine(std::unique_ptr<GestureEngine>* engine) const;
};

// The spotting flags gestures and gesture-eval share: --start-window (frames of the start
// test, SpottingFilterOptions::start_window) and --groups (on: a rules-file group's
// gestures exclude each other, GestureEngineOptions::exclusive_groups).
void AddSpottingFlags(CLI::App* sub, int* start_window, std::string* groups);

// The gesture engine's input: the hands of a record or of a ground-truth frame (files are in
// the world frame) moved into the depth camera's frame, where the pose features are defined
// (direction_camera, facing_camera: docs/gestures.md); `world_from_camera` is the depth
// camera's pose (identity: world = camera).
std::vector<HandFrameInput> InputsFromRecord(const PoseRecord& record,
                                             const Eigen::Isometry3d& world_from_camera = Eigen::Isometry3d::Identity());
std::vector<HandFrameInput> InputsFromGroundTruth(
    const GroundTruthFrame& frame, const Eigen::Isometry3d& world_from_camera = Eigen::Isometry3d::Identity());
// Writes the engine's output into the record: per hand "gestures" (score = filtered y_t,
// active = spotted state) and the frame's "events".
void AnnotateRecord(const GestureFrameOutput& output, PoseRecord* record);

}  // namespace gausshand::cli

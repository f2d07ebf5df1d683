// Helpers shared by the gesture subcommands: loading the shipped gesture models, and
// converting between poses.jsonl / groundtruth.jsonl records (io) and the gesture engine's
// per-frame input and output (gestures).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "gausshand/gestures/engine.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"

namespace gausshand::cli {

struct GestureModelFiles {
  std::string rules;      // empty: shipped models/gestures/rules.json
  std::string templates;  // empty: shipped dollar_templates.json; "none" disables
  std::string hmms;       // empty: shipped robot_hmms.json; "none" disables
};

// The spotting flags gestures and gesture-eval share: --start-window (frames of the start
// test, SpottingFilterOptions::start_window) and --groups (on: a rules-file group's
// gestures exclude each other, GestureEngineOptions::exclusive_groups).
void AddSpottingFlags(CLI::App* sub, int* start_window, std::string* groups);

// Builds an engine with rules, $1 templates and dynamic models.
Status MakeGestureEngine(const GestureModelFiles& files, const GestureEngineOptions& options,
                         std::unique_ptr<GestureEngine>* engine);

std::vector<HandFrameInput> InputsFromRecord(const PoseRecord& record);
std::vector<HandFrameInput> InputsFromGroundTruth(const GroundTruthFrame& frame);
// Writes the engine's output into the record: per hand "gestures" (score = filtered y_t,
// active = spotted state) and the frame's "events".
void AnnotateRecord(const GestureFrameOutput& output, PoseRecord* record);

}  // namespace gausshand::cli

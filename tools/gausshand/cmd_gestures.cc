// gausshand gestures POSES.jsonl [--out annotated.jsonl] [--rules FILE] [--templates FILE]
//   [--hmms FILE] [--order N] [--on T] [--off T] [--start-window W] [--groups on|off]
//   [--osc host:port]: runs the gesture layer
// (gestures/engine.h) over tracked poses and writes poses.jsonl with per-hand "gestures"
// and per-frame "events" (docs/sequences.md, "poses.jsonl"); optionally streams OSC (docs/osc.md).
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "cli_common.h"
#include "commands.h"
#include "gausshand/gestures/osc.h"
#include "gausshand/io/sequence.h"
#include "gesture_cli_util.h"

namespace gausshand::cli {
namespace {

const CommandText kCommand = {
    "gestures",
    "Static, trajectory ($1) and dynamic (HMM) gestures and start/end events from "
    "tracked poses; writes annotated poses.jsonl, optionally streams OSC",
    "Print only errors"};

struct GesturesCliOptions {
  std::string poses;
  std::string seq;  // the sequence the poses were tracked on (its depth camera's pose)
  std::string out;
  GestureModelFiles files;
  GestureEngineOptions engine;
  std::string osc;
  double osc_rate = 0.0;  // frames per second when streaming (0: as fast as possible)
  std::string groups = "on";
  bool quiet = false;
};

Status RunGestures(const GesturesCliOptions& o) {
  GestureEngineOptions engine_options = o.engine;
  engine_options.exclusive_groups = o.groups == "on";
  std::vector<PoseRecord> records;
  GH_RETURN_IF_ERROR(ReadPosesJsonl(o.poses, &records));
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  if (!o.seq.empty()) {
    SequenceInfo info;
    GH_RETURN_IF_ERROR(ReadSequenceInfo(o.seq, &info));
    world_from_camera = info.depth_camera().world_from_camera;
  }
  std::unique_ptr<GestureEngine> engine;
  GH_RETURN_IF_ERROR(MakeGestureEngine(o.files, engine_options, &engine));
  OscSender osc;
  if (!o.osc.empty()) {
    std::string host;
    int port = 0;
    GH_RETURN_IF_ERROR(ParseHostPort(o.osc, &host, &port));
    GH_RETURN_IF_ERROR(osc.Open(host, port));
  }
  std::map<std::string, int> counts;
  Progress progress("gestures", static_cast<int>(records.size()), o.quiet);
  for (size_t i = 0; i < records.size(); ++i) {
    PoseRecord& r = records[i];
    const std::vector<HandFrameInput> inputs = InputsFromRecord(r, world_from_camera);
    GestureFrameOutput out = engine->ProcessFrame(r.frame, r.time_s, inputs);
    if (i + 1 == records.size()) {
      const auto tail = engine->Finish(r.frame, r.time_s);
      out.events.insert(out.events.end(), tail.begin(), tail.end());
    }
    AnnotateRecord(out, &r);
    for (const auto& e : out.events) ++counts[std::string(GestureEventTypeName(e.type)) + " " + e.name];
    if (osc.is_open()) {
      GH_RETURN_IF_ERROR(osc.SendFrame(out, inputs));
      if (o.osc_rate > 0)
        std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(1e6 / o.osc_rate)));
    }
    progress.Update(static_cast<int>(i + 1));
  }
  if (!o.out.empty()) GH_RETURN_IF_ERROR(WritePosesJsonl(o.out, records));
  if (!o.quiet) {
    std::printf("%zu frames, filter order %d (on %.2f, off %.2f, start window %d)\n",
                records.size(), o.engine.filter.order, o.engine.filter.on_threshold,
                o.engine.filter.off_threshold, o.engine.filter.start_window);
    for (const auto& [k, v] : counts) std::printf("  %-40s %d\n", k.c_str(), v);
    if (!o.out.empty()) std::printf("wrote %s\n", o.out.c_str());
  }
  return Status::Ok();
}

void AddGesturesFlags(CLI::App* sub, GesturesCliOptions* o) {
  sub->add_option("poses", o->poses, "poses.jsonl written by `gausshand track`")->required();
  sub->add_option("--seq", o->seq,
                  "The sequence the poses were tracked on: the features and OSC positions are in its depth "
                  "camera's frame (default: the file's frame)");
  sub->add_option("--out", o->out, "Write poses.jsonl with \"gestures\" and \"events\"");
  sub->add_option("--rules", o->files.rules, "Gesture rules (default: models/gestures/rules.json)");
  sub->add_option("--templates", o->files.templates,
                  "$1 templates (default: models/gestures/dollar_templates.json; 'none' = off)");
  sub->add_option("--hmms", o->files.hmms,
                  "Dynamic gesture HMMs (default: models/gestures/robot_hmms.json; 'none' = off)");
  sub->add_option("--order", o->engine.filter.order, "FIR integrator order N (frames)")
      ->capture_default_str();
  sub->add_option("--on", o->engine.filter.on_threshold, "Start when the filtered signal > this")
      ->capture_default_str();
  sub->add_option("--off", o->engine.filter.off_threshold, "End when the filtered signal < this")
      ->capture_default_str();
  AddSpottingFlags(sub, &o->engine.filter.start_window, &o->groups);
  sub->add_option("--trajectory-gesture", o->engine.trajectory_gesture,
                  "Static gesture held while tracing a $1 stroke")->capture_default_str();
  sub->add_option("--osc", o->osc, "Send Open Sound Control to host:port over UDP");
  sub->add_option("--osc-rate", o->osc_rate, "Frames per second when streaming OSC (0: no pacing)");
}

}  // namespace

void AddGesturesCommand(CLI::App* app, int* exit_code) {
  AddCommand(app, exit_code, kCommand, AddGesturesFlags, RunGestures);
}

}  // namespace gausshand::cli

#include "gesture_cli_util.h"

#include "cli_common.h"
#include "gausshand/skeleton/frames.h"

namespace gausshand::cli {

void AddSpottingFlags(CLI::App* sub, int* start_window, std::string* groups) {
  sub->add_option("--start-window", *start_window, "Start test window in frames (0 = the order N: the plain FIR)")
      ->capture_default_str();
  sub->add_option("--groups", *groups,
                  "on: at most one gesture of a rules-file group is on at a time; off: each gesture on its own")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
}

void GestureFlags::Add(CLI::App* sub) {
  sub->add_option("--gestures", gestures,
                  "on: gestures and events in poses.jsonl from the gesture models (default); off: poses only")
      ->capture_default_str();
  sub->add_option("--gesture-rules", files.rules,
                  "Static gesture rules (default: the shipped models/gestures/rules.json)");
}

Status GestureFlags::MakeEngine(std::unique_ptr<GestureEngine>* engine) const {
  engine->reset();
  if (gestures != "on" && gestures != "off")
    return Status::Error("--gestures must be on or off, not '" + gestures + "'");
  if (gestures == "off") return Status::Ok();
  return MakeGestureEngine(files, GestureEngineOptions(), engine);
}

std::vector<HandFrameInput> InputsFromRecord(const PoseRecord& record, const Eigen::Isometry3d& world_from_camera) {
  std::vector<HandFrameInput> out;
  for (const TrackedHand& h : record.hands) {
    if (!h.skeleton) continue;  // the classical mode's hands: no joints to take features from
    HandFrameInput in;
    in.id = h.id;
    in.handedness = HandednessNamed(h.handedness);
    in.tracked = h.tracked;
    in.joints.positions = h.joints;
    in.joints.orientations = h.joint_rotations;
    in.joints.radii = h.joint_radii;
    in.joints = HandJointsToCamera(world_from_camera, in.joints);
    out.push_back(in);
  }
  return out;
}

std::vector<HandFrameInput> InputsFromGroundTruth(const GroundTruthFrame& frame,
                                                  const Eigen::Isometry3d& world_from_camera) {
  std::vector<HandFrameInput> out;
  for (size_t i = 0; i < frame.hands.size(); ++i) {
    HandFrameInput in;
    in.id = static_cast<int>(i);
    in.handedness = HandednessNamed(frame.hands[i].handedness);
    in.joints.positions = frame.hands[i].joints;
    in.joints.orientations.fill(Eigen::Quaterniond::Identity());  // not in the file: no orientation features
    in.joints = HandJointsToCamera(world_from_camera, in.joints);
    out.push_back(in);
  }
  return out;
}

void AnnotateRecord(const GestureFrameOutput& output, PoseRecord* record) {
  for (TrackedHand& h : record->hands) {
    h.gestures.clear();
    for (const HandGestureOutput& ho : output.hands) {
      if (ho.id != h.id) continue;
      for (const GestureState& g : ho.gestures) {
        GestureScore s;
        s.name = g.name;
        s.score = g.spotting;
        s.active = g.active;
        h.gestures.push_back(s);
      }
    }
  }
  record->events.clear();
  for (const GestureEngineEvent& e : output.events)
    record->events.push_back({GestureEventTypeName(e.type), e.name, e.hand, e.score});
}

}  // namespace gausshand::cli

#include "cli_common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "gausshand/core/shipped_models.h"
#include "gausshand/skeleton/frames.h"

namespace gausshand::cli {

std::string ModelsDir() { return ShippedModelsDir(); }

std::string DefaultModelPath(const std::string& file) { return ShippedModelPath(file); }

std::string PathOrShipped(const std::string& path, const std::string& file) {
  return path.empty() ? DefaultModelPath(file) : path;
}

int Fail(const std::string& command, const Status& status) {
  std::fprintf(stderr, "gausshand %s: %s\n", command.c_str(), status.message().c_str());
  return 1;
}

std::string CommandLine(const CLI::App& sub) {
  std::string line = "gausshand " + sub.get_name();
  for (const std::string& s : sub.remaining()) line += " " + s;
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0 || opt->get_name() == "--help") continue;
    line += " " + opt->get_name();
    if (opt->get_type_size() != 0)
      for (const std::string& r : opt->results()) line += " " + r;
  }
  return line;
}

Handedness HandednessNamed(const std::string& name) {
  return name == "left" ? Handedness::kLeft : Handedness::kRight;
}

void MatchSequenceHand(const SequenceInfo& info, HandModel* model) {
  if (model->skeleton.handedness != HandednessNamed(info.handedness)) *model = MirrorModel(*model);
}

void GroundTruthToDepthCamera(const Camera& depth_camera, std::vector<GroundTruthFrame>* frames) {
  const Eigen::Isometry3d& world_from_camera = depth_camera.world_from_camera;
  for (GroundTruthFrame& frame : *frames)
    for (GroundTruthHand& hand : frame.hands) {
      hand.joints = JointPositionsToCamera(world_from_camera, hand.joints);
      if (hand.has_dofs) hand.dofs = DofsToCamera(world_from_camera, hand.dofs);
    }
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) items.push_back(item);
  return items;
}

bool ParseFiniteNumber(const std::string& text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(*value);
}

Status ParseNumberList(const std::string& flag, const std::string& text,
                       std::vector<double>* values) {
  values->clear();
  for (const std::string& item : SplitCommas(text)) {
    double x = 0;
    if (!ParseFiniteNumber(item, &x))
      return Status::Error(flag + ": '" + item + "' is not a number");
    values->push_back(x);
  }
  return Status::Ok();
}

Status ParsePositiveInts(const std::string& flag, const std::string& text,
                         std::vector<int>* values) {
  values->clear();
  for (const std::string& item : SplitCommas(text)) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 1 || v > std::numeric_limits<int>::max())
      return Status::Error(flag + ": '" + item + "' is not a positive integer");
    values->push_back(static_cast<int>(v));
  }
  return Status::Ok();
}

Progress::Progress(const std::string& label, int total, bool quiet)
    : label_(label), total_(total), enabled_(!quiet && total > 0 && ::isatty(2)) {}

Progress::~Progress() {
  if (enabled_) std::fprintf(stderr, "\n");
}

void Progress::Update(int done) {
  if (!enabled_) return;
  const int width = 40;
  const int filled = total_ > 0 ? width * done / total_ : width;
  std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d", label_.c_str(), filled,
               "########################################", width - filled, "", done, total_);
  std::fflush(stderr);
}

PoseRecord TrackedPoseRecord(int i, const Frame& frame, const HandModel& model, const TrackResult& r) {
  PoseRecord record;
  record.frame = i;
  record.time_s = frame.time_s;
  if (r.hand_found) {
    TrackedHand hand;
    hand.id = 0;
    hand.handedness = HandednessName(model.skeleton.handedness);
    hand.tracked = r.tracked;
    hand.confidence = r.confidence;
    hand.confidence_cues = ConfidenceCuesToMap(r.confidence_cues);
    SetTrackedPose(r.dofs, r.joints, frame.depth_camera, &hand);  // to the world frame
    record.hands.push_back(hand);
  }
  record.timing_ms = StageTimingToMap(r.timing_ms);
  return record;
}

}  // namespace gausshand::cli

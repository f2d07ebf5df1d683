// Ground truth of a sequence: `groundtruth.jsonl`, one JSON object per frame, line i for
// frame i (docs/sequences.md, "Layout"). Each frame lists the hands in view with their 26
// OpenXR joints, optionally the 26 skeleton DOFs that generated them, and optionally the
// static gesture held in the frame. Joints and DOFs are in the sequence's WORLD frame
// (sequence.json; docs/design.md, "Conventions"), not the depth camera's: to compare with or
// start the tracker, move them by skeleton/frames.h's ...ToCamera with the depth camera's
// world_from_camera.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gausshand/core/status.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct GroundTruthHand {
  std::string handedness = "right";  // "right" | "left"
  std::array<Eigen::Vector3d, kNumJoints> joints;  // metres, world frame
  bool has_dofs = false;
  Dofs dofs = Dofs::Zero();  // valid when has_dofs; the wrist (DOFs 0-5) in the world frame

  GroundTruthHand() { joints.fill(Eigen::Vector3d::Zero()); }
};

struct GroundTruthFrame {
  int frame = 0;
  std::vector<GroundTruthHand> hands;
  // Gesture label: nullopt = the frame carries no label (key absent); "" = labelled as
  // "no gesture" (JSON null); otherwise the gesture's name, e.g. "open".
  std::optional<std::string> gesture;
};

// Reads a groundtruth.jsonl file. Line i must hold frame i. Errors name the file, the line
// and the field ("groundtruth.jsonl:3: hands[0].joints: must have 26 entries").
Status ReadGroundTruthJsonl(const std::string& path, std::vector<GroundTruthFrame>* frames);

// One frame as a single JSON line (no trailing newline). Error on non-finite values.
Status FormatGroundTruthLine(const GroundTruthFrame& frame, std::string* line);

// Writes all frames atomically, one line each. Precondition-free: frames[i].frame must be
// i (else an error).
Status WriteGroundTruthJsonl(const std::string& path, const std::vector<GroundTruthFrame>& frames);

}  // namespace gausshand

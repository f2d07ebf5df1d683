// Tracker output: `poses.jsonl` (docs/sequences.md "poses.jsonl"), one JSON object per input
// frame in frame order, and `summary.json` of `gausshand track`. A frame with no hand
// tracked has "hands": [] or "tracked": false; it is never missing. Poses in the file are in
// the sequence's WORLD frame (as groundtruth.jsonl), while the tracker's TrackResult is in
// the depth camera's frame: writers convert with skeleton/frames.h (docs/design.md,
// "Conventions").
//
// PosesWriter streams records to `path.tmp` and renames it to `path` on Close(), so a
// crashed or interrupted run never leaves a truncated poses.jsonl in place of a good one.
// ReadPosesJsonl reports errors with the file, the line and the field
// ("poses.jsonl:17: hands[0].joints: must have 26 entries").
#pragma once

#include <array>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/skeleton/joints.h"
#include "gausshand/skeleton/skeleton.h"

namespace gausshand {

struct GestureScore {
  std::string name;
  double score = 0.0;  // 0..1
  bool active = false;
};

struct TrackedHand {
  int id = 0;
  std::string handedness = "right";  // "right" | "left"
  bool tracked = true;
  double confidence = 0.0;  // 0..1
  // false: a method that gives no skeleton (the classical contour mode, classic/): the file
  // says "skeleton": false and carries `palm` and `fingertips` instead of dofs, joints,
  // joint_rotations and joint_radii (which stay at their defaults here).
  bool skeleton = true;
  // "palm" and "fingertips" (metres, world frame): required without a skeleton (fingertips:
  // 0 to 5 entries, thumb first where the fingers are named, else in image order); optional
  // with one, then joint 0 and the five *_tip joints (written when `palm` is set).
  std::optional<Eigen::Vector3d> palm;
  std::vector<Eigen::Vector3d> fingertips;
  Dofs dofs = Dofs::Zero();  // the wrist (DOFs 0-5) in the world frame
  std::array<Eigen::Vector3d, kNumJoints> joints;               // metres, world frame
  std::array<Eigen::Quaterniond, kNumJoints> joint_rotations;   // OpenXR axes, unit, world frame
  std::array<double, kNumJoints> joint_radii{};                 // metres
  std::vector<GestureScore> gestures;
  // Optional "confidence_cues": what the confidence was computed from (tracker/confidence.h,
  // ConfidenceCuesToMap), name -> value; written when not empty.
  std::map<std::string, double> confidence_cues;

  TrackedHand() {
    joints.fill(Eigen::Vector3d::Zero());
    joint_rotations.fill(Eigen::Quaterniond::Identity());
  }
};

struct GestureEvent {
  std::string type;  // e.g. "gesture_start", "gesture_end"
  std::string name;  // gesture name
  int hand = 0;      // TrackedHand::id
  // Optional "score" (0..1 for the shipped gesture layer: the spotting statistic of a
  // start/end, the $1 score of a trajectory_gesture, the HMM score of a dynamic_gesture);
  // written when set.
  std::optional<double> score;
};

struct PoseRecord {
  int frame = 0;
  double time_s = 0.0;
  std::vector<TrackedHand> hands;
  std::vector<GestureEvent> events;
  std::map<std::string, double> timing_ms;  // e.g. {"total": 2.1}
};

// Sets `hand`'s DOFs, joints, rotations (unit quaternions) and radii from a pose in the
// depth camera's frame (the tracker's TrackResult), moved into the sequence's world frame
// by the depth camera's world_from_camera, as poses.jsonl stores them (skeleton/frames.h).
void SetTrackedPose(const Dofs& dofs_in_camera, const HandJoints& joints_in_camera,
                    const Camera& depth_camera, TrackedHand* hand);

// Sets a hand without a skeleton (skeleton = false) from a palm and fingertips in the depth
// camera's frame, moved into the sequence's world frame by the depth camera's
// world_from_camera, as poses.jsonl stores them.
void SetContourHand(const Eigen::Vector3d& palm_in_camera,
                    const std::vector<Eigen::Vector3d>& fingertips_in_camera,
                    const Camera& depth_camera, TrackedHand* hand);

// The fingertips of a hand as a list, world frame: `fingertips` without a skeleton, else the
// five *_tip joints, thumb first (for scoring both kinds alike).
std::vector<Eigen::Vector3d> HandFingertips(const TrackedHand& hand);
// The palm, world frame: `palm` when set, else joint 0.
Eigen::Vector3d HandPalm(const TrackedHand& hand);

// One record as a single JSON line (no newline). Error on non-finite numbers.
Status FormatPoseRecord(const PoseRecord& record, std::string* line);
// Parses one line. `where` prefixes errors ("poses.jsonl:17").
// Required: "frame", "hands" and each hand's "joints" ("palm" and "fingertips" instead for
// a hand with "skeleton": false, which must not carry dofs, joints, joint_rotations or
// joint_radii); other fields are optional (defaults as in the structs above; a missing
// "tracked" means true, a missing "skeleton" true) but checked when present (entry counts,
// finite numbers, unit quaternions).
Status ParsePoseRecord(const std::string& line, const std::string& where, PoseRecord* record);

// Reads a whole poses.jsonl. Frames must be strictly increasing (gaps are allowed: they are
// missing frames, which evaluation counts as failures). Empty lines are skipped.
Status ReadPosesJsonl(const std::string& path, std::vector<PoseRecord>* records);
// Writes all records atomically.
Status WritePosesJsonl(const std::string& path, const std::vector<PoseRecord>& records);

class PosesWriter {
 public:
  PosesWriter() = default;
  PosesWriter(const PosesWriter&) = delete;
  PosesWriter& operator=(const PosesWriter&) = delete;
  ~PosesWriter();  // an unclosed writer removes its temporary file

  // Starts writing `path` (to `path.tmp`; `path` itself is untouched until Close()).
  Status Open(const std::string& path);
  // Appends one record (one line, flushed).
  Status Append(const PoseRecord& record);
  // Flushes, fsyncs and renames `path.tmp` to `path`.
  Status Close();
  bool is_open() const { return file_ != nullptr; }

 private:
  std::string path_;
  std::string tmp_path_;
  std::FILE* file_ = nullptr;
  int last_frame_ = -1;
};

// summary.json of `gausshand track`.
struct TrackSummary {
  int frames = 0;
  double fps = 0.0;  // frames processed per second of wall time
  double mean_ms_per_frame = 0.0;
  double median_ms_per_frame = 0.0;
};
// Fills a summary from per-frame times (milliseconds): frames = size, fps = 1000 / mean.
TrackSummary SummarizeFrameTimes(const std::vector<double>& frame_ms);
// Writes {"frames", "fps", "mean_ms_per_frame", "median_ms_per_frame"} atomically.
Status WriteTrackSummary(const std::string& path, const TrackSummary& summary);
Status ReadTrackSummary(const std::string& path, TrackSummary* summary);

}  // namespace gausshand

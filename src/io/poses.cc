#include "gausshand/io/poses.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "gausshand/core/file_util.h"
#include "gausshand/core/statistics.h"
#include "gausshand/skeleton/frames.h"
#include "gausshand/skeleton/joints.h"
#include "io/json_util.h"

namespace gausshand {
namespace {

using io_internal::FieldError;
using io_internal::Json;
using io_internal::ReadOptional;
using io_internal::ReadRequired;
using io_internal::Sub;
using io_internal::ToBool;
using io_internal::ToDouble;
using io_internal::ToInt;
using io_internal::ToString;

// dofs, joints (required), joint_rotations and joint_radii of a skeleton hand.
Status ParseSkeleton(const Json& hj, const std::string& where, const std::string& field,
                     TrackedHand* hand) {
  const Json* v = io_internal::Find(hj, "dofs");
  if (v != nullptr)
    GH_RETURN_IF_ERROR(io_internal::ToDoubles(*v, where, Sub(field, "dofs"), kNumDofs, hand->dofs.data()));
  GH_RETURN_IF_ERROR(io_internal::RequireMember(hj, "joints", where, field, &v));
  GH_RETURN_IF_ERROR(io_internal::ToVec3Array(*v, where, Sub(field, "joints"), &hand->joints));
  v = io_internal::Find(hj, "joint_rotations");
  if (v != nullptr) {
    const std::string f = Sub(field, "joint_rotations");
    if (!v->is_array() || v->size() != static_cast<size_t>(kNumJoints))
      return FieldError(where, f, "must have " + std::to_string(kNumJoints) + " entries");
    for (int k = 0; k < kNumJoints; ++k) {
      double q[4];
      GH_RETURN_IF_ERROR(io_internal::ToDoubles((*v)[k], where, Sub(f, k), 4, q));
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (std::abs(norm - 1.0) > 1e-3)
        return FieldError(where, Sub(f, k), "quaternion [x, y, z, w] must have unit length");
      hand->joint_rotations[k] = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
    }
  }
  v = io_internal::Find(hj, "joint_radii");
  if (v != nullptr)
    GH_RETURN_IF_ERROR(io_internal::ToDoubles(*v, where, Sub(field, "joint_radii"), kNumJoints,
                                              hand->joint_radii.data()));
  return Status::Ok();
}

Status ToVec3(const Json& v, const std::string& where, const std::string& field,
              Eigen::Vector3d* out) {
  double xyz[3];
  GH_RETURN_IF_ERROR(io_internal::ToDoubles(v, where, field, 3, xyz));
  *out = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return Status::Ok();
}

// "palm" and "fingertips": required without a skeleton, optional (together) with one.
Status ParseContourPoints(const Json& hj, const std::string& where, const std::string& field,
                          TrackedHand* hand) {
  const Json* palm = io_internal::Find(hj, "palm");
  const Json* tips = io_internal::Find(hj, "fingertips");
  if (hand->skeleton && palm == nullptr && tips == nullptr) return Status::Ok();
  if (palm == nullptr) return FieldError(where, Sub(field, "palm"), "missing");
  if (tips == nullptr) return FieldError(where, Sub(field, "fingertips"), "missing");
  Eigen::Vector3d p;
  GH_RETURN_IF_ERROR(ToVec3(*palm, where, Sub(field, "palm"), &p));
  hand->palm = p;
  const std::string f = Sub(field, "fingertips");
  if (!tips->is_array()) return FieldError(where, f, "must be an array");
  if (hand->skeleton ? tips->size() != static_cast<size_t>(kNumFingers)
                     : tips->size() > static_cast<size_t>(kNumFingers))
    return FieldError(where, f,
                      std::string(hand->skeleton ? "must have 5 entries with a skeleton"
                                                 : "must have at most 5 entries") +
                          ", has " + std::to_string(tips->size()));
  hand->fingertips.resize(tips->size());
  for (size_t k = 0; k < tips->size(); ++k)
    GH_RETURN_IF_ERROR(ToVec3((*tips)[k], where, Sub(f, k), &hand->fingertips[k]));
  return Status::Ok();
}

Status ParseHand(const Json& hj, const std::string& where, const std::string& field,
                 TrackedHand* hand) {
  if (!hj.is_object()) return FieldError(where, field, "must be an object");
  GH_RETURN_IF_ERROR(ReadOptional(hj, "id", where, field, ToInt, &hand->id));
  GH_RETURN_IF_ERROR(ReadOptional(hj, "handedness", where, field, ToString, &hand->handedness));
  if (hand->handedness != "right" && hand->handedness != "left")
    return FieldError(where, Sub(field, "handedness"), "must be \"right\" or \"left\"");
  GH_RETURN_IF_ERROR(ReadOptional(hj, "tracked", where, field, ToBool, &hand->tracked));
  GH_RETURN_IF_ERROR(ReadOptional(hj, "confidence", where, field, ToDouble, &hand->confidence));
  GH_RETURN_IF_ERROR(ReadOptional(hj, "skeleton", where, field, ToBool, &hand->skeleton));
  if (hand->skeleton) {
    GH_RETURN_IF_ERROR(ParseSkeleton(hj, where, field, hand));
  } else {
    for (const char* key : {"dofs", "joints", "joint_rotations", "joint_radii"})
      if (io_internal::Find(hj, key) != nullptr)
        return FieldError(where, Sub(field, key), "not allowed with \"skeleton\": false");
  }
  GH_RETURN_IF_ERROR(ParseContourPoints(hj, where, field, hand));
  const Json* v = io_internal::Find(hj, "gestures");
  if (v != nullptr) {
    const std::string f = Sub(field, "gestures");
    if (!v->is_array()) return FieldError(where, f, "must be an array");
    for (size_t g = 0; g < v->size(); ++g) {
      const Json& gj = (*v)[g];
      const std::string gf = Sub(f, g);
      if (!gj.is_object()) return FieldError(where, gf, "must be an object");
      GestureScore score;
      GH_RETURN_IF_ERROR(ReadRequired(gj, "name", where, gf, ToString, &score.name));
      GH_RETURN_IF_ERROR(ReadOptional(gj, "score", where, gf, ToDouble, &score.score));
      GH_RETURN_IF_ERROR(ReadOptional(gj, "active", where, gf, ToBool, &score.active));
      hand->gestures.push_back(score);
    }
  }
  v = io_internal::Find(hj, "confidence_cues");
  if (v != nullptr) {
    const std::string f = Sub(field, "confidence_cues");
    if (!v->is_object()) return FieldError(where, f, "must be an object");
    for (auto it = v->begin(); it != v->end(); ++it)
      GH_RETURN_IF_ERROR(
          ToDouble(it.value(), where, Sub(f, it.key()), &hand->confidence_cues[it.key()]));
  }
  return Status::Ok();
}

Status CheckFinite(double v, int frame, const std::string& field) {
  if (!std::isfinite(v))
    return Status::Error("frame " + std::to_string(frame) + ": " + field + ": not finite");
  return Status::Ok();
}

// dofs, joints, joint_rotations and joint_radii of a skeleton hand into `hj`.
Status FormatSkeleton(const TrackedHand& hand, int frame, const std::string& f, Json* hj) {
  if (!hand.dofs.allFinite())
    return Status::Error("frame " + std::to_string(frame) + ": " + f + ".dofs: not finite");
  (*hj)["dofs"] = std::vector<double>(hand.dofs.data(), hand.dofs.data() + kNumDofs);
  Json joints = Json::array(), rotations = Json::array();
  for (int k = 0; k < kNumJoints; ++k) {
    const Eigen::Vector3d& p = hand.joints[k];
    const Eigen::Quaterniond& q = hand.joint_rotations[k];
    if (!p.allFinite() || !q.coeffs().allFinite())
      return Status::Error("frame " + std::to_string(frame) + ": " + f + ".joints[" +
                           std::to_string(k) + "]: not finite");
    joints.push_back({p.x(), p.y(), p.z()});
    rotations.push_back({q.x(), q.y(), q.z(), q.w()});
    GH_RETURN_IF_ERROR(CheckFinite(hand.joint_radii[k], frame, f + ".joint_radii"));
  }
  (*hj)["joints"] = std::move(joints);
  (*hj)["joint_rotations"] = std::move(rotations);
  (*hj)["joint_radii"] = std::vector<double>(hand.joint_radii.begin(), hand.joint_radii.end());
  return Status::Ok();
}

}  // namespace

Status FormatPoseRecord(const PoseRecord& record, std::string* line) {
  Json j;
  j["frame"] = record.frame;
  GH_RETURN_IF_ERROR(CheckFinite(record.time_s, record.frame, "time_s"));
  j["time_s"] = record.time_s;
  Json hands = Json::array();
  for (size_t h = 0; h < record.hands.size(); ++h) {
    const TrackedHand& hand = record.hands[h];
    const std::string f = "hands[" + std::to_string(h) + "]";
    if (hand.handedness != "right" && hand.handedness != "left")
      return Status::Error("frame " + std::to_string(record.frame) + ": " + f +
                           ".handedness: must be right or left");
    Json hj;
    hj["id"] = hand.id;
    hj["handedness"] = hand.handedness;
    hj["tracked"] = hand.tracked;
    GH_RETURN_IF_ERROR(CheckFinite(hand.confidence, record.frame, f + ".confidence"));
    hj["confidence"] = hand.confidence;
    if (hand.skeleton) {
      GH_RETURN_IF_ERROR(FormatSkeleton(hand, record.frame, f, &hj));
    } else {
      hj["skeleton"] = false;
      if (!hand.palm)
        return Status::Error("frame " + std::to_string(record.frame) + ": " + f +
                             ".palm: missing (no skeleton)");
    }
    if (hand.palm) {
      if (hand.skeleton && hand.fingertips.size() != static_cast<size_t>(kNumFingers))
        return Status::Error("frame " + std::to_string(record.frame) + ": " + f +
                             ".fingertips: must have 5 entries with a skeleton");
      if (hand.fingertips.size() > static_cast<size_t>(kNumFingers))
        return Status::Error("frame " + std::to_string(record.frame) + ": " + f +
                             ".fingertips: more than 5");
      GH_RETURN_IF_ERROR(
          CheckFinite(hand.palm->allFinite() ? 0.0 : NAN, record.frame, f + ".palm"));
      hj["palm"] = {hand.palm->x(), hand.palm->y(), hand.palm->z()};
      Json tips = Json::array();
      for (const Eigen::Vector3d& t : hand.fingertips) {
        GH_RETURN_IF_ERROR(CheckFinite(t.allFinite() ? 0.0 : NAN, record.frame, f + ".fingertips"));
        tips.push_back({t.x(), t.y(), t.z()});
      }
      hj["fingertips"] = std::move(tips);
    }
    Json gestures = Json::array();
    for (const GestureScore& g : hand.gestures) {
      GH_RETURN_IF_ERROR(CheckFinite(g.score, record.frame, f + ".gestures.score"));
      gestures.push_back({{"name", g.name}, {"score", g.score}, {"active", g.active}});
    }
    hj["gestures"] = std::move(gestures);
    if (!hand.confidence_cues.empty()) {
      Json cues = Json::object();
      for (const auto& [name, value] : hand.confidence_cues) {
        GH_RETURN_IF_ERROR(CheckFinite(value, record.frame, f + ".confidence_cues." + name));
        cues[name] = value;
      }
      hj["confidence_cues"] = std::move(cues);
    }
    hands.push_back(std::move(hj));
  }
  j["hands"] = std::move(hands);
  Json events = Json::array();
  for (const GestureEvent& e : record.events) {
    Json ej = {{"type", e.type}, {"name", e.name}, {"hand", e.hand}};
    if (e.score) {
      GH_RETURN_IF_ERROR(CheckFinite(*e.score, record.frame, "events.score"));
      ej["score"] = *e.score;
    }
    events.push_back(std::move(ej));
  }
  j["events"] = std::move(events);
  Json timing = Json::object();
  for (const auto& [key, ms] : record.timing_ms) {
    GH_RETURN_IF_ERROR(CheckFinite(ms, record.frame, "timing_ms." + key));
    timing[key] = ms;
  }
  j["timing_ms"] = std::move(timing);
  *line = io_internal::Dump(j);
  return Status::Ok();
}

Status ParsePoseRecord(const std::string& line, const std::string& where, PoseRecord* record) {
  Json j;
  GH_RETURN_IF_ERROR(io_internal::ParseJsonObject(line, where, &j));
  PoseRecord out;
  GH_RETURN_IF_ERROR(ReadRequired(j, "frame", where, "", ToInt, &out.frame));
  if (out.frame < 0) return FieldError(where, "frame", "must be >= 0");
  GH_RETURN_IF_ERROR(ReadOptional(j, "time_s", where, "", ToDouble, &out.time_s));
  const Json* v = nullptr;
  GH_RETURN_IF_ERROR(io_internal::RequireMember(j, "hands", where, "", &v));
  if (!v->is_array()) return FieldError(where, "hands", "must be an array");
  for (size_t h = 0; h < v->size(); ++h) {
    TrackedHand hand;
    GH_RETURN_IF_ERROR(ParseHand((*v)[h], where, Sub("hands", h), &hand));
    out.hands.push_back(std::move(hand));
  }
  v = io_internal::Find(j, "events");
  if (v != nullptr) {
    if (!v->is_array()) return FieldError(where, "events", "must be an array");
    for (size_t e = 0; e < v->size(); ++e) {
      const Json& ej = (*v)[e];
      const std::string f = Sub("events", e);
      if (!ej.is_object()) return FieldError(where, f, "must be an object");
      GestureEvent event;
      GH_RETURN_IF_ERROR(ReadRequired(ej, "type", where, f, ToString, &event.type));
      GH_RETURN_IF_ERROR(ReadOptional(ej, "name", where, f, ToString, &event.name));
      GH_RETURN_IF_ERROR(ReadOptional(ej, "hand", where, f, ToInt, &event.hand));
      if (const Json* m = io_internal::Find(ej, "score"); m != nullptr) {
        double score = 0.0;
        GH_RETURN_IF_ERROR(ToDouble(*m, where, Sub(f, "score"), &score));
        event.score = score;
      }
      out.events.push_back(event);
    }
  }
  v = io_internal::Find(j, "timing_ms");
  if (v != nullptr) {
    if (!v->is_object()) return FieldError(where, "timing_ms", "must be an object");
    for (auto it = v->begin(); it != v->end(); ++it) {
      double ms = 0;
      GH_RETURN_IF_ERROR(ToDouble(it.value(), where, Sub("timing_ms", it.key()), &ms));
      out.timing_ms[it.key()] = ms;
    }
  }
  *record = std::move(out);
  return Status::Ok();
}

Status ReadPosesJsonl(const std::string& path, std::vector<PoseRecord>* records) {
  records->clear();
  return io_internal::ForEachJsonLine(path, [&](const std::string& line, const std::string& where) {
    PoseRecord record;
    GH_RETURN_IF_ERROR(ParsePoseRecord(line, where, &record));
    if (!records->empty() && record.frame <= records->back().frame)
      return FieldError(where, "frame", "is " + std::to_string(record.frame) +
                                            ", must be greater than the previous line's " +
                                            std::to_string(records->back().frame));
    records->push_back(std::move(record));
    return Status::Ok();
  });
}

Status WritePosesJsonl(const std::string& path, const std::vector<PoseRecord>& records) {
  std::string text;
  for (const PoseRecord& r : records) {
    std::string line;
    Status s = FormatPoseRecord(r, &line);
    if (!s.ok()) return s.WithContext(path);
    text += line;
    text += '\n';
  }
  return WriteFileAtomically(path, text);
}

// --- PosesWriter ---

PosesWriter::~PosesWriter() {
  if (file_ != nullptr) {
    std::fclose(file_);
    ::unlink(tmp_path_.c_str());
  }
}

Status PosesWriter::Open(const std::string& path) {
  if (file_ != nullptr) return Status::Error(path + ": PosesWriter is already open for " + path_);
  path_ = path;
  tmp_path_ = path + ".tmp";
  file_ = std::fopen(tmp_path_.c_str(), "wb");
  if (file_ == nullptr)
    return Status::Error(path + ": cannot create " + tmp_path_ + ": " + std::strerror(errno));
  last_frame_ = -1;
  return Status::Ok();
}

Status PosesWriter::Append(const PoseRecord& record) {
  if (file_ == nullptr) return Status::Error("PosesWriter: not open");
  if (record.frame <= last_frame_)
    return Status::Error(path_ + ": frame " + std::to_string(record.frame) +
                         " appended after frame " + std::to_string(last_frame_) +
                         " (frames must increase)");
  std::string line;
  Status s = FormatPoseRecord(record, &line);
  if (!s.ok()) return s.WithContext(path_);
  line += '\n';
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    return Status::Error(tmp_path_ + ": write failed: " + std::strerror(errno));
  last_frame_ = record.frame;
  return Status::Ok();
}

Status PosesWriter::Close() {
  if (file_ == nullptr) return Status::Error("PosesWriter: not open");
  const bool flushed = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  return FinishAtomicWrite(flushed && closed, tmp_path_, path_);
}

// --- summary.json ---

TrackSummary SummarizeFrameTimes(const std::vector<double>& frame_ms) {
  TrackSummary s;
  s.frames = static_cast<int>(frame_ms.size());
  if (frame_ms.empty()) return s;
  double sum = 0;
  for (double t : frame_ms) sum += t;
  s.mean_ms_per_frame = sum / frame_ms.size();
  s.median_ms_per_frame = Median(frame_ms);
  s.fps = s.mean_ms_per_frame > 0 ? 1000.0 / s.mean_ms_per_frame : 0.0;
  return s;
}

Status WriteTrackSummary(const std::string& path, const TrackSummary& summary) {
  for (double v : {summary.fps, summary.mean_ms_per_frame, summary.median_ms_per_frame})
    if (!std::isfinite(v)) return Status::Error(path + ": summary has a non-finite number");
  Json j;
  j["frames"] = summary.frames;
  j["fps"] = summary.fps;
  j["mean_ms_per_frame"] = summary.mean_ms_per_frame;
  j["median_ms_per_frame"] = summary.median_ms_per_frame;
  return WriteFileAtomically(path, io_internal::Dump(j, 2) + "\n");
}

Status ReadTrackSummary(const std::string& path, TrackSummary* summary) {
  Json j;
  GH_RETURN_IF_ERROR(io_internal::ReadJsonObject(path, &j));
  TrackSummary out;
  GH_RETURN_IF_ERROR(ReadRequired(j, "frames", path, "", ToInt, &out.frames));
  for (const auto& [key, dst] : {std::pair<const char*, double*>{"fps", &out.fps},
                                 {"mean_ms_per_frame", &out.mean_ms_per_frame},
                                 {"median_ms_per_frame", &out.median_ms_per_frame}})
    GH_RETURN_IF_ERROR(ReadRequired(j, key, path, "", ToDouble, dst));
  *summary = out;
  return Status::Ok();
}

void SetContourHand(const Eigen::Vector3d& palm_in_camera,
                    const std::vector<Eigen::Vector3d>& fingertips_in_camera,
                    const Camera& depth_camera, TrackedHand* hand) {
  // A point moves as a joint position does (skeleton/frames.h); palm and tips are not a
  // skeleton's 26 joints, so they are moved through a joint array of their own.
  JointPositions points;
  points.fill(Eigen::Vector3d::Zero());
  points[0] = palm_in_camera;
  GH_CHECK(fingertips_in_camera.size() < static_cast<size_t>(kNumJoints), "too many fingertips");
  for (size_t k = 0; k < fingertips_in_camera.size(); ++k) points[k + 1] = fingertips_in_camera[k];
  const JointPositions in_world = JointPositionsToWorld(depth_camera.world_from_camera, points);
  hand->skeleton = false;
  hand->palm = in_world[0];
  hand->fingertips.assign(in_world.begin() + 1, in_world.begin() + 1 + fingertips_in_camera.size());
}

std::vector<Eigen::Vector3d> HandFingertips(const TrackedHand& hand) {
  if (!hand.skeleton || (hand.palm && !hand.fingertips.empty())) return hand.fingertips;
  std::vector<Eigen::Vector3d> tips;
  for (int j : FingertipJoints()) tips.push_back(hand.joints[j]);
  return tips;
}

Eigen::Vector3d HandPalm(const TrackedHand& hand) {
  return hand.palm ? *hand.palm : hand.joints[kPalm];
}

void SetTrackedPose(const Dofs& dofs_in_camera, const HandJoints& joints_in_camera,
                    const Camera& depth_camera, TrackedHand* hand) {
  const Eigen::Isometry3d& world_from_camera = depth_camera.world_from_camera;
  hand->dofs = DofsToWorld(world_from_camera, dofs_in_camera);
  const HandJoints joints = HandJointsToWorld(world_from_camera, joints_in_camera);
  for (int j = 0; j < kNumJoints; ++j) {
    hand->joints[j] = joints.positions[j];
    hand->joint_rotations[j] = joints.orientations[j].normalized();
    hand->joint_radii[j] = joints.radii[j];
  }
}

}  // namespace gausshand

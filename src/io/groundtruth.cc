#include "gausshand/io/groundtruth.h"


#include "gausshand/core/file_util.h"
#include "io/json_util.h"

namespace gausshand {
namespace {

using io_internal::FieldError;
using io_internal::Json;
using io_internal::Sub;

Status ParseHandedness(const Json& v, const std::string& where, const std::string& field,
                       std::string* out) {
  GH_RETURN_IF_ERROR(io_internal::ToString(v, where, field, out));
  if (*out != "right" && *out != "left")
    return FieldError(where, field, "must be \"right\" or \"left\", is \"" + *out + "\"");
  return Status::Ok();
}

Status ParseGroundTruthLine(const std::string& line, const std::string& where,
                            GroundTruthFrame* frame) {
  Json j;
  GH_RETURN_IF_ERROR(io_internal::ParseJsonObject(line, where, &j));
  GH_RETURN_IF_ERROR(
      io_internal::ReadRequired(j, "frame", where, "", io_internal::ToInt, &frame->frame));
  const Json* v = nullptr;
  GH_RETURN_IF_ERROR(io_internal::RequireMember(j, "hands", where, "", &v));
  if (!v->is_array()) return FieldError(where, "hands", "must be an array");
  frame->hands.clear();
  for (size_t h = 0; h < v->size(); ++h) {
    const Json& hj = (*v)[h];
    const std::string field = Sub("hands", h);
    if (!hj.is_object()) return FieldError(where, field, "must be an object");
    GroundTruthHand hand;
    GH_RETURN_IF_ERROR(io_internal::ReadOptional(hj, "handedness", where, field, ParseHandedness,
                                                 &hand.handedness));
    const Json* m = nullptr;
    GH_RETURN_IF_ERROR(io_internal::RequireMember(hj, "joints", where, field, &m));
    GH_RETURN_IF_ERROR(io_internal::ToVec3Array(*m, where, Sub(field, "joints"), &hand.joints));
    m = io_internal::Find(hj, "dofs");
    if (m != nullptr && !m->is_null()) {
      GH_RETURN_IF_ERROR(io_internal::ToDoubles(*m, where, Sub(field, "dofs"), kNumDofs, hand.dofs.data()));
      hand.has_dofs = true;
    }
    frame->hands.push_back(hand);
  }
  frame->gesture.reset();
  const Json* g = io_internal::Find(j, "gesture");
  if (g != nullptr) {
    if (g->is_null()) {
      frame->gesture = std::string();
    } else {
      std::string name;
      GH_RETURN_IF_ERROR(io_internal::ToString(*g, where, "gesture", &name));
      if (name.empty()) return FieldError(where, "gesture", "must be a name or null, is \"\"");
      frame->gesture = name;
    }
  }
  return Status::Ok();
}

}  // namespace

Status ReadGroundTruthJsonl(const std::string& path, std::vector<GroundTruthFrame>* frames) {
  frames->clear();
  return io_internal::ForEachJsonLine(path, [&](const std::string& line, const std::string& where) {
    GroundTruthFrame frame;
    GH_RETURN_IF_ERROR(ParseGroundTruthLine(line, where, &frame));
    if (frame.frame != static_cast<int>(frames->size()))
      return FieldError(where, "frame", "is " + std::to_string(frame.frame) + ", expected " +
                                            std::to_string(frames->size()) + " (line i holds frame i)");
    frames->push_back(std::move(frame));
    return Status::Ok();
  });
}

Status FormatGroundTruthLine(const GroundTruthFrame& frame, std::string* line) {
  Json j;
  j["frame"] = frame.frame;
  Json hands = Json::array();
  for (size_t h = 0; h < frame.hands.size(); ++h) {
    const GroundTruthHand& hand = frame.hands[h];
    if (hand.handedness != "right" && hand.handedness != "left")
      return Status::Error("frame " + std::to_string(frame.frame) + ": hands[" +
                           std::to_string(h) + "].handedness must be right or left");
    Json hj;
    hj["handedness"] = hand.handedness;
    Json joints = Json::array();
    for (const Eigen::Vector3d& p : hand.joints) {
      if (!p.allFinite())
        return Status::Error("frame " + std::to_string(frame.frame) + ": hands[" +
                             std::to_string(h) + "].joints: not finite");
      joints.push_back({p.x(), p.y(), p.z()});
    }
    hj["joints"] = std::move(joints);
    if (hand.has_dofs) {
      if (!hand.dofs.allFinite())
        return Status::Error("frame " + std::to_string(frame.frame) + ": hands[" +
                             std::to_string(h) + "].dofs: not finite");
      hj["dofs"] = std::vector<double>(hand.dofs.data(), hand.dofs.data() + kNumDofs);
    }
    hands.push_back(std::move(hj));
  }
  j["hands"] = std::move(hands);
  if (frame.gesture.has_value()) {
    if (frame.gesture->empty())
      j["gesture"] = nullptr;
    else
      j["gesture"] = *frame.gesture;
  }
  *line = io_internal::Dump(j);
  return Status::Ok();
}

Status WriteGroundTruthJsonl(const std::string& path, const std::vector<GroundTruthFrame>& frames) {
  std::string text;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].frame != static_cast<int>(i))
      return Status::Error(path + ": entry " + std::to_string(i) + " has frame " +
                           std::to_string(frames[i].frame) + ", expected " + std::to_string(i));
    std::string line;
    Status s = FormatGroundTruthLine(frames[i], &line);
    if (!s.ok()) return s.WithContext(path);
    text += line;
    text += '\n';
  }
  return WriteFileAtomically(path, text);
}

}  // namespace gausshand

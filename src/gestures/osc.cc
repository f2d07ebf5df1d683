#include "gausshand/gestures/osc.h"

#include <cstdlib>

#include <lo/lo.h>

namespace gausshand {

struct OscSender::Impl {
  lo_address address = nullptr;
  ~Impl() {
    if (address) lo_address_free(address);
  }
  Status Check(int result, const char* path) const {
    if (result < 0)
      return Status::Error(std::string("OSC send ") + path + ": " +
                           (lo_address_errstr(address) ? lo_address_errstr(address) : "failed"));
    return Status::Ok();
  }
};

Status ParseHostPort(const std::string& text, std::string* host, int* port) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size())
    return Status::Error("OSC target '" + text + "': expected host:port");
  char* end = nullptr;
  const long p = std::strtol(text.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || p < 1 || p > 65535)
    return Status::Error("OSC target '" + text + "': port must be 1..65535");
  *host = text.substr(0, colon);
  *port = static_cast<int>(p);
  return Status::Ok();
}

OscSender::OscSender() : impl_(std::make_unique<Impl>()) {}
OscSender::~OscSender() = default;

bool OscSender::is_open() const { return impl_->address != nullptr; }

Status OscSender::Open(const std::string& host, int port) {
  if (port < 1 || port > 65535) return Status::Error("OSC: port must be 1..65535");
  if (impl_->address) lo_address_free(impl_->address);
  impl_->address = lo_address_new_with_proto(LO_UDP, host.c_str(), std::to_string(port).c_str());
  if (!impl_->address) return Status::Error("OSC: cannot create address " + host + ":" +
                                            std::to_string(port));
  return Status::Ok();
}

Status OscSender::SendEvent(const GestureEngineEvent& e) {
  if (!is_open()) return Status::Error("OSC: sender is not open");
  const char* path = "/gausshand/gesture/start";
  switch (e.type) {
    case GestureEventType::kStart: path = "/gausshand/gesture/start"; break;
    case GestureEventType::kEnd: path = "/gausshand/gesture/end"; break;
    case GestureEventType::kTrajectory: path = "/gausshand/trajectory"; break;
    case GestureEventType::kDynamic: path = "/gausshand/dynamic"; break;
  }
  const bool timed = e.type == GestureEventType::kStart || e.type == GestureEventType::kEnd;
  const float last = static_cast<float>(timed ? e.time_s : e.score);
  return impl_->Check(lo_send(impl_->address, path, "sif", e.name.c_str(), e.hand, last), path);
}

Status OscSender::Send(const std::string& address, const std::vector<OscValue>& arguments) {
  if (!is_open()) return Status::Error("OSC: sender is not open");
  lo_message m = lo_message_new();
  for (const OscValue& v : arguments) {
    if (const int* i = std::get_if<int>(&v)) lo_message_add_int32(m, *i);
    else if (const float* f = std::get_if<float>(&v)) lo_message_add_float(m, *f);
    else lo_message_add_string(m, std::get<std::string>(v).c_str());
  }
  const int r = lo_send_message(impl_->address, address.c_str(), m);
  lo_message_free(m);
  return impl_->Check(r, address.c_str());
}

Status OscSender::SendFingertips(int hand, const HandJoints& joints) {
  if (!is_open()) return Status::Error("OSC: sender is not open");
  lo_message m = lo_message_new();
  lo_message_add_int32(m, hand);
  for (int tip : FingertipJoints())
    for (int a = 0; a < 3; ++a) lo_message_add_float(m, static_cast<float>(joints.positions[tip][a]));
  const int r = lo_send_message(impl_->address, "/gausshand/fingertips", m);
  lo_message_free(m);
  return impl_->Check(r, "/gausshand/fingertips");
}

Status OscSender::SendPalm(int hand, const PalmFrame& palm) {
  if (!is_open()) return Status::Error("OSC: sender is not open");
  const Eigen::Vector3d n = palm.camera_from_palm.col(2);
  const int r = lo_send(impl_->address, "/gausshand/palm", "iffffff", hand,
                        static_cast<float>(palm.position_m.x()), static_cast<float>(palm.position_m.y()),
                        static_cast<float>(palm.position_m.z()), static_cast<float>(n.x()),
                        static_cast<float>(n.y()), static_cast<float>(n.z()));
  return impl_->Check(r, "/gausshand/palm");
}

Status OscSender::SendFrame(const GestureFrameOutput& output,
                            const std::vector<HandFrameInput>& inputs) {
  if (!is_open()) return Status::Error("OSC: sender is not open");
  GH_RETURN_IF_ERROR(impl_->Check(lo_send(impl_->address, "/gausshand/frame", "if", output.frame,
                                          static_cast<float>(output.time_s)),
                                  "/gausshand/frame"));
  for (const auto& e : output.events) GH_RETURN_IF_ERROR(SendEvent(e));
  for (const auto& h : output.hands) {
    if (!h.tracked) continue;
    for (const auto& in : inputs) {
      if (in.id != h.id) continue;
      GH_RETURN_IF_ERROR(SendFingertips(h.id, in.joints));
      GH_RETURN_IF_ERROR(SendPalm(h.id, h.features.palm));
      break;
    }
  }
  return Status::Ok();
}

}  // namespace gausshand

// Open Sound Control output of the gesture layer over UDP (liblo, kept out of this header).
// Address space (all positions metres in the camera frame, times seconds; see docs/osc.md):
//   /gausshand/frame            i frame, f time_s                  (first, every frame)
//   /gausshand/gesture/start    s name, i hand, f time_s           (static gesture spotted)
//   /gausshand/gesture/end      s name, i hand, f time_s
//   /gausshand/trajectory       s name, i hand, f score            ($1 stroke recognized)
//   /gausshand/dynamic          s name, i hand, f score            (HMM gesture recognized)
//   /gausshand/fingertips       i hand, f x 15 (thumb, index, middle, ring, little: x y z)
//   /gausshand/palm             i hand, f x 6 (position x y z, palm normal x y z)
// Messages are sent one by one (no bundles), in that order within a frame: frame, events,
// then fingertips and palm of every tracked hand.
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/gestures/engine.h"

namespace gausshand {

// One argument of an OSC message: type tag i, f or s.
using OscValue = std::variant<int, float, std::string>;

// Splits "host:port" (port 1..65535); errors name the text.
Status ParseHostPort(const std::string& text, std::string* host, int* port);

class OscSender {
 public:
  OscSender();
  ~OscSender();
  OscSender(const OscSender&) = delete;
  OscSender& operator=(const OscSender&) = delete;

  // Targets host:port over UDP.
  Status Open(const std::string& host, int port);
  bool is_open() const;

  // Any message: `address` ("/gausshand/command") with `arguments` in order (the bridge
  // module's commands, docs/live.md).
  Status Send(const std::string& address, const std::vector<OscValue>& arguments);
  Status SendEvent(const GestureEngineEvent& event);
  Status SendFingertips(int hand, const HandJoints& joints);
  Status SendPalm(int hand, const PalmFrame& palm);
  // Everything of one frame: /frame, the events, fingertips and palm of each tracked hand
  // (joints from `inputs`, matched by id).
  Status SendFrame(const GestureFrameOutput& output, const std::vector<HandFrameInput>& inputs);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gausshand

// The bridge's mapping file: which gesture events become which robot commands, and where
// the commands go (docs/live.md, "The bridge"). A mapping is a versioned JSON file like the
// gesture files ({"format": "gausshand.bridge_mapping", "version": 1, ...}):
//
//   "target":   {"protocol": "tcp" | "osc", "host": ..., "port": ..., timeouts}
//   "commands": [{"event": "dynamic_gesture", "gesture": "closed_open_forward",
//                 "command": "move", "arguments": {"direction": "forward"}}, ...]
//
// An event (GestureEngineEvent: its type, gesture name, hand and score) is matched against
// the rules in file order; the first rule that matches gives the command (its name and its
// JSON arguments, passed through unchanged). Events no rule matches give none. The five
// robot commands of the source system are the HMM gestures closed_open_forward, ..._right,
// ..._left, open_closed_right, open_closed_left (models/gestures/robot_hmms.json);
// models/bridge/robot_commands.json maps them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/gestures/engine.h"

namespace gausshand {

enum class BridgeProtocol { kTcp, kOsc };
// "tcp", "osc".
const char* BridgeProtocolName(BridgeProtocol protocol);

// Where commands go and how long the sender waits.
struct BridgeTarget {
  BridgeProtocol protocol = BridgeProtocol::kTcp;
  std::string host = "127.0.0.1";
  int port = 5555;  // 1..65535
  // TCP: wait for the robot's ack line after each command (docs/live.md, "TCP protocol");
  // the robot is busy until it acks. false: a command is done once written.
  bool ack = true;
  double ack_timeout_s = 10.0;     // no ack by then: the connection is dropped
  double connect_timeout_s = 1.0;  // one connection attempt
  // Reconnection backoff after a failed attempt: doubles from min to max.
  double reconnect_min_s = 0.1;
  double reconnect_max_s = 5.0;
  std::string osc_address = "/gausshand/command";  // OSC: the message's address
  bool IsValid(std::string* error) const;
};

// One rule: an event pattern and the command it gives.
struct BridgeRule {
  GestureEventType event = GestureEventType::kDynamic;
  std::string gesture;     // the event's gesture name; "*" matches any
  int hand = -1;           // the event's hand id; -1 matches any
  double min_score = 0.0;  // the event's score must be >= this
  std::string command;     // non-empty
  // A JSON object, compact text ("{}" when the file has none); sent as it is.
  std::string arguments_json = "{}";
};

struct BridgeMapping {
  BridgeTarget target;
  std::vector<BridgeRule> rules;
};

// A command on its way to the robot: what the rule named, the event that caused it and
// the sequence number the queue gave it (1, 2, ... in push order).
struct BridgeCommand {
  std::string name;
  std::string arguments_json = "{}";
  GestureEngineEvent event;
  uint64_t sequence = 0;
};

// Parses mapping text; errors name `source` and the field
// ("robot.json: commands[2].event: must be one of gesture_start, ...").
Status ParseBridgeMapping(const std::string& text, const std::string& source,
                          BridgeMapping* mapping);
Status LoadBridgeMapping(const std::string& path, BridgeMapping* mapping);
// The file text of `mapping` (ParseBridgeMapping(SerializeBridgeMapping(m)) == m).
std::string SerializeBridgeMapping(const BridgeMapping& mapping);

// The first rule of `mapping` that matches `event`, or nullptr.
const BridgeRule* MatchBridgeRule(const BridgeMapping& mapping, const GestureEngineEvent& event);
// The command of the first matching rule for `event` (sequence 0: the queue numbers it);
// false when no rule matches.
bool CommandForEvent(const BridgeMapping& mapping, const GestureEngineEvent& event,
                     BridgeCommand* command);

// The TCP protocol, one JSON object per line (docs/live.md, "TCP protocol"):
//   command  {"seq": 7, "command": "move", "arguments": {...}, "event": {"type":
//            "dynamic_gesture", "name": "closed_open_forward", "hand": 0, "frame": 41,
//            "time_s": 1.37, "score": 0.83}}
//   ack      {"ack": 7} or {"ack": 7, "ok": false, "error": "why"}
// FormatCommandLine gives the command's line without the newline; ParseCommandLine is
// its inverse (for robots written in C++ and the tests).
std::string FormatCommandLine(const BridgeCommand& command);
Status ParseCommandLine(const std::string& line, BridgeCommand* command);
std::string FormatAckLine(uint64_t sequence, bool ok, const std::string& error);
// An ack line; *ok false with *error when the robot refused the command.
Status ParseAckLine(const std::string& line, uint64_t* sequence, bool* ok, std::string* error);

}  // namespace gausshand

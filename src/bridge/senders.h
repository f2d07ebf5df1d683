// The bridge's senders behind CommandSender (bridge/command_queue.h): TCP with line-based
// JSON and acks (tcp_sender.cc), OSC over UDP through the gestures module's OscSender
// (osc_command_sender.cc). Internal to the bridge module.
#pragma once

#include <memory>

#include "gausshand/bridge/command_queue.h"

namespace gausshand::bridge_internal {

std::unique_ptr<CommandSender> MakeTcpSender(const BridgeTarget& target);
std::unique_ptr<CommandSender> MakeOscSender(const BridgeTarget& target);

}  // namespace gausshand::bridge_internal

// OSC commands: one message per command, `/gausshand/command` (BridgeTarget::osc_address)
// with `s` command name, `i` sequence number, `s` arguments as JSON text (docs/live.md).
// UDP has no acks: a command is done once handed to the socket.
#include <atomic>
#include <limits>

#include "bridge/senders.h"
#include "gausshand/gestures/osc.h"

namespace gausshand::bridge_internal {
namespace {

class OscCommandSender final : public CommandSender {
 public:
  explicit OscCommandSender(const BridgeTarget& target) : target_(target) {}
  std::string description() const override {
    return "osc " + target_.host + ":" + std::to_string(target_.port) + target_.osc_address;
  }
  bool connected() const override { return osc_.is_open(); }
  Status Connect() override {
    if (interrupted_) return Status::Error(description() + ": closed");
    return osc_.Open(target_.host, target_.port).WithContext(description());
  }
  Status Send(const BridgeCommand& command, std::string* rejection) override {
    rejection->clear();
    if (interrupted_) return Status::Error(description() + ": closed");
    // OSC integers are 32-bit: the sequence wraps there (a receiver compares modulo 2^31).
    const int sequence = static_cast<int>(command.sequence % std::numeric_limits<int>::max());
    return osc_.Send(target_.osc_address, {command.name, sequence, command.arguments_json})
        .WithContext(description());
  }
  void Disconnect() override {}
  void Interrupt() override { interrupted_ = true; }

 private:
  BridgeTarget target_;
  OscSender osc_;
  std::atomic<bool> interrupted_{false};
};

}  // namespace

std::unique_ptr<CommandSender> MakeOscSender(const BridgeTarget& target) {
  return std::make_unique<OscCommandSender>(target);
}

}  // namespace gausshand::bridge_internal

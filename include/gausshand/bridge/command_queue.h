// The bridge's command queue: commands from the tracking thread to a robot that may be
// slower than the tracker. Push() never waits for the robot: it stores the command in a
// one-slot mailbox and returns; a sender thread takes the newest command whenever the
// robot is free (its previous command acknowledged). While the robot is busy, a newer
// command replaces the waiting one: the replaced command is dropped and counted
// (`superseded`), so the robot only ever gets the latest intent and never a stale command
// after a newer one (sequence numbers sent are strictly increasing).
//
// Delivery is at most once: a command whose send fails after it may have reached the robot
// (the connection dropped while writing or waiting for the ack) is counted as `failed` and
// not repeated. A command that could not be sent because there is no connection waits in
// the slot (a newer one may replace it) while the sender reconnects with exponential
// backoff (BridgeTarget::reconnect_min_s .. reconnect_max_s). docs/live.md, "The bridge".
//
// Thread safety: Push(), stats() and Close() may be called from any thread.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "gausshand/bridge/mapping.h"
#include "gausshand/core/status.h"

namespace gausshand {

// A connection to the robot, used by one thread (the queue's) except Interrupt().
class CommandSender {
 public:
  virtual ~CommandSender() = default;
  // "tcp 127.0.0.1:5555", for messages.
  virtual std::string description() const = 0;
  virtual bool connected() const = 0;
  // One connection attempt, bounded by the target's connect timeout.
  virtual Status Connect() = 0;
  // Sends one command and, when the protocol acknowledges, waits (bounded) for its ack.
  // An error means the connection is no longer usable. A robot that answers but refuses the
  // command is not an error: *rejection gets its reason.
  virtual Status Send(const BridgeCommand& command, std::string* rejection) = 0;
  virtual void Disconnect() = 0;
  // From any thread: makes a Connect() or Send() in progress, and every later one, return
  // at once with an error (used by CommandQueue::Close).
  virtual void Interrupt() = 0;
};

// The sender for `target`: TCP (line-based JSON) or OSC over UDP (liblo). Not connected yet.
Status MakeCommandSender(const BridgeTarget& target, std::unique_ptr<CommandSender>* sender);

struct CommandQueueStats {
  int64_t pushed = 0;      // Push() calls
  int64_t sent = 0;        // delivered (acknowledged, for TCP with acks)
  int64_t rejected = 0;    // acknowledged with "ok": false
  int64_t superseded = 0;  // replaced by a newer command before they were sent (dropped)
  int64_t failed = 0;      // the send failed (connection lost); not repeated
  int64_t unsent_at_close = 0;  // still waiting when Close() gave up
  int64_t connects = 0;         // successful connections
  int64_t connect_failures = 0;
  uint64_t last_sent_sequence = 0;  // of the last command delivered or rejected
  std::string last_error;           // the last send or connection error, "" when none
};

class CommandQueue {
 public:
  // Starts the sender thread; it connects when the first command arrives. `target` gives
  // the reconnection backoff.
  CommandQueue(std::unique_ptr<CommandSender> sender, const BridgeTarget& target);
  // Close(0).
  ~CommandQueue();
  CommandQueue(const CommandQueue&) = delete;
  CommandQueue& operator=(const CommandQueue&) = delete;

  // Numbers the command (BridgeCommand::sequence) and hands it to the sender thread; a
  // command still waiting is dropped (superseded). Never waits for I/O. Returns the
  // sequence number. After Close() the command is counted as unsent.
  uint64_t Push(BridgeCommand command);

  // Lets the sender finish the command in flight and the waiting one for up to
  // `drain_timeout_s` seconds, then interrupts it and joins the thread. Idempotent.
  void Close(double drain_timeout_s);

  CommandQueueStats stats() const;
  const std::string& description() const { return description_; }

 private:
  void Run();

  std::unique_ptr<CommandSender> sender_;
  BridgeTarget target_;
  std::string description_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;  // a command arrived, or closing
  std::condition_variable idle_;  // the sender finished something, or stopped
  std::optional<BridgeCommand> pending_;
  bool busy_ = false;
  bool closing_ = false;  // drain what is there, accept nothing new
  bool stop_ = false;     // stop now
  bool stopped_ = false;  // the thread has left its loop
  bool close_called_ = false;
  uint64_t next_sequence_ = 1;
  CommandQueueStats stats_;
  std::thread thread_;
};

// A mapping and its queue: gesture events in, commands out. OnEvent() never blocks.
class CommandBridge {
 public:
  // Makes the target's sender and starts the queue. Error for an invalid target.
  static Status Create(const BridgeMapping& mapping, std::unique_ptr<CommandBridge>* bridge);

  // Pushes the command of the first matching rule; false when no rule matches.
  bool OnEvent(const GestureEngineEvent& event);
  void Close(double drain_timeout_s) { queue_->Close(drain_timeout_s); }
  CommandQueueStats stats() const { return queue_->stats(); }
  const std::string& description() const { return queue_->description(); }
  const BridgeMapping& mapping() const { return mapping_; }

 private:
  CommandBridge(const BridgeMapping& mapping, std::unique_ptr<CommandQueue> queue)
      : mapping_(mapping), queue_(std::move(queue)) {}
  BridgeMapping mapping_;
  std::unique_ptr<CommandQueue> queue_;
};

}  // namespace gausshand

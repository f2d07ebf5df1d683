#include "gausshand/bridge/command_queue.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "bridge/senders.h"

namespace gausshand {

Status MakeCommandSender(const BridgeTarget& target, std::unique_ptr<CommandSender>* sender) {
  std::string error;
  if (!target.IsValid(&error)) return Status::Error("bridge target: " + error);
  if (target.protocol == BridgeProtocol::kTcp) *sender = bridge_internal::MakeTcpSender(target);
  else *sender = bridge_internal::MakeOscSender(target);
  return Status::Ok();
}

CommandQueue::CommandQueue(std::unique_ptr<CommandSender> sender, const BridgeTarget& target)
    : sender_(std::move(sender)), target_(target) {
  GH_CHECK(sender_ != nullptr, "CommandQueue needs a sender");
  description_ = sender_->description();
  thread_ = std::thread([this] { Run(); });
}

CommandQueue::~CommandQueue() { Close(0.0); }

uint64_t CommandQueue::Push(BridgeCommand command) {
  std::lock_guard<std::mutex> lock(mutex_);
  command.sequence = next_sequence_++;
  ++stats_.pushed;
  if (closing_) {
    ++stats_.unsent_at_close;
    return command.sequence;
  }
  if (pending_) ++stats_.superseded;
  pending_ = std::move(command);
  wake_.notify_one();
  return pending_->sequence;
}

void CommandQueue::Close(double drain_timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (close_called_) return;
  close_called_ = true;
  closing_ = true;
  wake_.notify_one();
  const auto drain = std::chrono::duration<double>(std::max(0.0, std::min(drain_timeout_s, 3600.0)));
  idle_.wait_for(lock, drain, [this] { return stopped_ || (!pending_ && !busy_); });
  stop_ = true;
  wake_.notify_one();
  lock.unlock();
  sender_->Interrupt();  // a connect or an ack wait in progress returns now
  thread_.join();
  lock.lock();
  if (pending_) {
    ++stats_.unsent_at_close;
    pending_.reset();
  }
}

CommandQueueStats CommandQueue::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void CommandQueue::Run() {
  const auto min_backoff = std::chrono::duration<double>(target_.reconnect_min_s);
  const auto max_backoff = std::chrono::duration<double>(target_.reconnect_max_s);
  auto backoff = min_backoff;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || closing_ || pending_; });
    if (stop_ || !pending_) break;  // stopping, or closing with nothing left to send
    if (!sender_->connected()) {
      lock.unlock();
      const Status connected = sender_->Connect();
      lock.lock();
      if (!connected.ok()) {
        ++stats_.connect_failures;
        stats_.last_error = connected.message();
        if (closing_) break;  // no connection to drain into
        // The waiting command stays in the slot (a newer one may replace it) until the
        // next attempt; only Close() cuts the wait short.
        wake_.wait_for(lock, backoff, [this] { return stop_ || closing_; });
        backoff = std::min(backoff * 2, max_backoff);
        continue;
      }
      ++stats_.connects;
      backoff = min_backoff;
    }
    BridgeCommand command = std::move(*pending_);
    pending_.reset();
    busy_ = true;
    lock.unlock();
    std::string rejection;
    const Status sent = sender_->Send(command, &rejection);
    if (!sent.ok()) sender_->Disconnect();
    lock.lock();
    busy_ = false;
    if (!sent.ok()) {
      ++stats_.failed;
      stats_.last_error = sent.message();
    } else {
      ++(rejection.empty() ? stats_.sent : stats_.rejected);
      stats_.last_sent_sequence = command.sequence;
      if (!rejection.empty()) stats_.last_error = "command " + std::to_string(command.sequence) +
                                                  " refused: " + rejection;
    }
    idle_.notify_all();
  }
  stopped_ = true;
  idle_.notify_all();
  lock.unlock();
  sender_->Disconnect();
}

Status CommandBridge::Create(const BridgeMapping& mapping, std::unique_ptr<CommandBridge>* bridge) {
  std::unique_ptr<CommandSender> sender;
  GH_RETURN_IF_ERROR(MakeCommandSender(mapping.target, &sender));
  auto queue = std::make_unique<CommandQueue>(std::move(sender), mapping.target);
  bridge->reset(new CommandBridge(mapping, std::move(queue)));
  return Status::Ok();
}

bool CommandBridge::OnEvent(const GestureEngineEvent& event) {
  BridgeCommand command;
  if (!CommandForEvent(mapping_, event, &command)) return false;
  queue_->Push(std::move(command));
  return true;
}

}  // namespace gausshand

// A mock robot for the bridge tests: a TCP server on a free loopback port that speaks the
// bridge protocol (docs/live.md, "TCP protocol") and is as slow or as unreliable as a test
// wants. It accepts one connection at a time, reads command lines, records them and acks
// each one after `ack_delay`; it can hold the first ack until Release() (so that a test
// knows the robot is busy without measuring time), refuse commands, or drop the
// connection after a command without acking it. Used by tests/bridge/ and by the
// `gausshand live --bridge` test in tests/tools/.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gausshand/bridge/mapping.h"

namespace gausshand::testing_support {

class MockRobot {
 public:
  struct Options {
    std::chrono::milliseconds ack_delay{0};
    bool hold_first = false;  // the first command's ack waits for Release()
    int drop_after = 0;       // close the connection after the k-th command (1-based), unacked
    bool refuse = false;      // ack with "ok": false
  };

  explicit MockRobot(const Options& options) : options_(options) {}
  ~MockRobot() { Stop(); }

  // Binds 127.0.0.1 on a free port and starts serving. False when the socket fails.
  bool Start() {
    listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0) return false;
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = 0;
    socklen_t length = sizeof(address);
    if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
        listen(listen_fd_, 4) != 0 ||
        getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0)
      return false;
    port_ = ntohs(address.sin_port);
    thread_ = std::thread([this] { Serve(); });
    return true;
  }
  int port() const { return port_; }

  void Release() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      changed_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
    if (listen_fd_ >= 0) close(listen_fd_);
    listen_fd_ = -1;
  }

  // Waits until `n` commands have arrived; false after `timeout` (a hang guard, not a
  // measurement).
  bool WaitForCommands(size_t n, std::chrono::seconds timeout = std::chrono::seconds(20)) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return received_.size() >= n; });
  }
  std::vector<BridgeCommand> received() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }
  std::vector<std::string> bad_lines() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bad_lines_;
  }
  int connections() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return connections_;
  }
  // Whether the first command's ack is still held (hold_first and no Release() yet).
  bool holding() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return holding_;
  }

 private:
  bool Stopping() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stop_;
  }

  // Polls `fd` for input in short steps so that Stop() is seen; false when stopping.
  bool WaitReadable(int fd) {
    while (!Stopping()) {
      pollfd p = {fd, POLLIN, 0};
      if (poll(&p, 1, 20) > 0) return true;
    }
    return false;
  }

  void Serve() {
    while (WaitReadable(listen_fd_)) {
      const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (fd < 0) continue;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++connections_;
      }
      ServeConnection(fd);
      close(fd);
    }
  }

  void ServeConnection(int fd) {
    std::string buffer;
    while (WaitReadable(fd)) {
      char chunk[4096];
      const ssize_t n = recv(fd, chunk, sizeof(chunk), 0);
      if (n <= 0) return;  // the client went away
      buffer.append(chunk, static_cast<size_t>(n));
      size_t newline;
      while ((newline = buffer.find('\n')) != std::string::npos) {
        const std::string line = buffer.substr(0, newline);
        buffer.erase(0, newline + 1);
        BridgeCommand command;
        size_t count = 0;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!ParseCommandLine(line, &command).ok()) {
            bad_lines_.push_back(line);
            changed_.notify_all();
            continue;
          }
          received_.push_back(command);
          count = received_.size();
          // Held from the moment the command is seen (WaitForCommands then holding()).
          if (options_.hold_first && count == 1) holding_ = true;
          changed_.notify_all();
        }
        if (options_.drop_after > 0 && static_cast<int>(count) == options_.drop_after) return;
        {
          std::unique_lock<std::mutex> lock(mutex_);
          if (options_.hold_first && count == 1) {
            changed_.wait(lock, [&] { return released_ || stop_; });
            holding_ = false;
          }
          changed_.wait_for(lock, options_.ack_delay, [&] { return stop_; });
          if (stop_) return;
        }
        const std::string ack =
            FormatAckLine(command.sequence, !options_.refuse, options_.refuse ? "busy" : "") + "\n";
        if (send(fd, ack.data(), ack.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(ack.size()))
          return;
      }
    }
  }

  Options options_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<BridgeCommand> received_;
  std::vector<std::string> bad_lines_;
  int connections_ = 0;
  bool released_ = false;
  bool holding_ = false;
  bool stop_ = false;
};

}  // namespace gausshand::testing_support

// TCP commands (docs/live.md, "TCP protocol"): one JSON line per command, then, with acks,
// one JSON line back per command. Every wait (connect, write, ack) is a poll() on the
// socket and on a wake pipe with a deadline, so that Interrupt() from another thread ends
// it at once and a dead robot never holds the sender longer than its timeout.
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "bridge/senders.h"

namespace gausshand::bridge_internal {
namespace {

using Clock = std::chrono::steady_clock;

// An ack line longer than this is not an ack: the connection is dropped.
constexpr size_t kMaxLineBytes = 64 * 1024;

std::string ErrnoText(int error) { return std::strerror(error); }

class TcpSender final : public CommandSender {
 public:
  explicit TcpSender(const BridgeTarget& target) : target_(target) {
    if (pipe2(wake_pipe_, O_NONBLOCK | O_CLOEXEC) != 0) wake_pipe_[0] = wake_pipe_[1] = -1;
  }
  ~TcpSender() override {
    Disconnect();
    for (int fd : wake_pipe_)
      if (fd >= 0) close(fd);
  }

  std::string description() const override {
    return "tcp " + target_.host + ":" + std::to_string(target_.port);
  }
  bool connected() const override { return fd_ >= 0; }

  Status Connect() override {
    Disconnect();
    if (interrupted_) return Error("closed");
    if (wake_pipe_[0] < 0) return Error("cannot create a pipe: " + ErrnoText(errno));
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* addresses = nullptr;
    const std::string port = std::to_string(target_.port);
    const int gai = getaddrinfo(target_.host.c_str(), port.c_str(), &hints, &addresses);
    if (gai != 0) return Error(std::string("cannot resolve host: ") + gai_strerror(gai));
    const Clock::time_point deadline = Deadline(target_.connect_timeout_s);
    Status last = Error("no address");
    for (addrinfo* a = addresses; a != nullptr; a = a->ai_next) {
      last = ConnectTo(a, deadline);
      if (last.ok()) break;
    }
    freeaddrinfo(addresses);
    buffer_.clear();
    return last;
  }

  Status Send(const BridgeCommand& command, std::string* rejection) override {
    rejection->clear();
    if (fd_ < 0) return Error("not connected");
    const std::string line = FormatCommandLine(command) + "\n";
    GH_RETURN_IF_ERROR(WriteAll(line, Deadline(target_.ack_timeout_s)));
    if (!target_.ack) return Status::Ok();
    // The robot is busy until it acks this command; acks of earlier commands (answered
    // after their timeout) are skipped.
    const Clock::time_point deadline = Deadline(target_.ack_timeout_s);
    while (true) {
      std::string reply;
      GH_RETURN_IF_ERROR(ReadLine(deadline, &reply));
      uint64_t sequence = 0;
      bool ok = true;
      std::string error;
      const Status parsed = ParseAckLine(reply, &sequence, &ok, &error);
      if (!parsed.ok()) return Error(parsed.message());
      if (sequence < command.sequence) continue;
      if (sequence > command.sequence)
        return Error("ack " + std::to_string(sequence) + " for a command not sent yet (waiting for " +
                     std::to_string(command.sequence) + ")");
      if (!ok) *rejection = error;
      return Status::Ok();
    }
  }

  void Disconnect() override {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
    buffer_.clear();
  }

  void Interrupt() override {
    interrupted_ = true;
    if (wake_pipe_[1] >= 0) {
      const char byte = 1;
      [[maybe_unused]] const ssize_t n = write(wake_pipe_[1], &byte, 1);
    }
  }

 private:
  Status Error(const std::string& what) const { return Status::Error(description() + ": " + what); }

  static Clock::time_point Deadline(double seconds) {
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  }

  // Waits until the socket has `events`; error on timeout, on Interrupt() and on a poll
  // failure.
  Status Wait(short events, Clock::time_point deadline, const char* what) {
    while (true) {
      if (interrupted_) return Error("closed");
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return Error(std::string("timed out ") + what);
      pollfd fds[2] = {{fd_, events, 0}, {wake_pipe_[0], POLLIN, 0}};
      const int n = poll(fds, 2, static_cast<int>(std::min<int64_t>(left.count() + 1, 60000)));
      if (n < 0) {
        if (errno == EINTR) continue;
        return Error(std::string("poll: ") + ErrnoText(errno));
      }
      if (fds[1].revents != 0) return Error("closed");
      if (fds[0].revents != 0) return Status::Ok();
    }
  }

  Status ConnectTo(const addrinfo* a, Clock::time_point deadline) {
    fd_ = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd_ < 0) return Error("socket: " + ErrnoText(errno));
    if (connect(fd_, a->ai_addr, a->ai_addrlen) != 0) {
      if (errno != EINPROGRESS) {
        const int e = errno;
        Disconnect();
        return Error("cannot connect: " + ErrnoText(e));
      }
      const Status waited = Wait(POLLOUT, deadline, "connecting");
      if (!waited.ok()) {
        Disconnect();
        return waited;
      }
      int error = 0;
      socklen_t length = sizeof(error);
      if (getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &length) != 0 || error != 0) {
        Disconnect();
        return Error("cannot connect: " + ErrnoText(error));
      }
    }
    // Commands are small and must go out at once, not wait for Nagle's algorithm.
    const int one = 1;
    setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    return Status::Ok();
  }

  Status WriteAll(const std::string& bytes, Clock::time_point deadline) {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n > 0) {
        done += static_cast<size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        GH_RETURN_IF_ERROR(Wait(POLLOUT, deadline, "writing"));
        continue;
      }
      return Error("connection lost while writing: " + ErrnoText(errno));
    }
    return Status::Ok();
  }

  Status ReadLine(Clock::time_point deadline, std::string* line) {
    while (true) {
      const size_t newline = buffer_.find('\n');
      if (newline != std::string::npos) {
        *line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        if (!line->empty() && line->back() == '\r') line->pop_back();
        if (line->empty()) continue;  // blank lines are keep-alives
        return Status::Ok();
      }
      if (buffer_.size() > kMaxLineBytes) return Error("ack line longer than 64 KiB");
      char chunk[4096];
      const ssize_t n = recv(fd_, chunk, sizeof(chunk), 0);
      if (n > 0) {
        buffer_.append(chunk, static_cast<size_t>(n));
        continue;
      }
      if (n == 0) return Error("the robot closed the connection before the ack");
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        GH_RETURN_IF_ERROR(Wait(POLLIN, deadline, "waiting for the ack"));
        continue;
      }
      return Error("connection lost while waiting for the ack: " + ErrnoText(errno));
    }
  }

  BridgeTarget target_;
  int fd_ = -1;
  int wake_pipe_[2] = {-1, -1};
  std::atomic<bool> interrupted_{false};
  std::string buffer_;  // received bytes not yet consumed as lines
};

}  // namespace

std::unique_ptr<CommandSender> MakeTcpSender(const BridgeTarget& target) {
  return std::make_unique<TcpSender>(target);
}

}  // namespace gausshand::bridge_internal

// Status: the result of an operation that can fail for reasons outside the program's
// control (a missing or malformed file, bad input data). Expected failures are returned as
// a Status with a message naming the file and the problem; they never throw across the
// API and never crash. Programming errors (violated preconditions) hit GH_CHECK instead.
#pragma once

#include <string>
#include <utility>

namespace gausshand {

class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(false, std::move(message)); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  // Empty when ok(); otherwise a one-line description naming the file and the problem.
  const std::string& message() const { return message_; }

  // Returns a copy with `context` prepended ("context: message"); ok stays ok.
  Status WithContext(const std::string& context) const {
    return ok_ ? *this : Error(context + ": " + message_);
  }

 private:
  Status(bool ok, std::string message) : ok_(ok), message_(std::move(message)) {}
  bool ok_ = true;
  std::string message_;
};

// The failure of an `IsValid(std::string* error)` check: stores `message` in `*error` (when
// `error` is not null) and returns false, so that each check is one line,
// `if (iterations < 1) return Invalid(error, "iterations must be >= 1");`.
inline bool Invalid(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

// Aborts with file:line and the message when `condition` is false. For programming errors
// only (violated preconditions), never for bad user input.
[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& message);

}  // namespace gausshand

#define GH_CHECK(condition, message)                                                  \
  do {                                                                                \
    if (!(condition)) ::gausshand::CheckFailed(__FILE__, __LINE__, #condition, message); \
  } while (false)

#define GH_RETURN_IF_ERROR(expr)          \
  do {                                    \
    ::gausshand::Status _gh_status = (expr); \
    if (!_gh_status.ok()) return _gh_status; \
  } while (false)

// DropQueue: the bounded queue between the threads of `gausshand live` (docs/live.md,
// "Threads and dropping"). A tools/ header (tests/tools/drop_queue_test.cc tests it).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>

namespace gausshand::cli {

// A bounded queue between two threads. Lossless: Push() waits while the queue is full.
// Otherwise Push() never waits: when the queue is full its oldest entry is dropped and
// counted, so a slow consumer loses old entries, never new ones.
template <typename T>
class DropQueue {
 public:
  DropQueue(size_t capacity, bool lossless) : capacity_(capacity), lossless_(lossless) {}

  // False when the queue is closed (the item is discarded).
  bool Push(T item) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (lossless_) not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    if (items_.size() >= capacity_) {
      items_.pop_front();
      ++dropped_;
    }
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }
  // Waits up to `timeout` for an item; false when none came (or the queue is closed and empty).
  bool PopFor(std::chrono::milliseconds timeout, T* item) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!not_empty_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); })) return false;
    return TakeLocked(item);
  }
  // Waits for an item; false when the queue is closed and empty.
  bool Pop(T* item) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    return TakeLocked(item);
  }
  // No more items: Pop() drains what is there, then returns false; a waiting Push() returns.
  void Close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }
  bool closed_and_empty() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_ && items_.empty();
  }
  int64_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  bool TakeLocked(T* item) {
    if (items_.empty()) return false;
    *item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return true;
  }

  const size_t capacity_;
  const bool lossless_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  bool closed_ = false;
  int64_t dropped_ = 0;
};

}  // namespace gausshand::cli

// A bounded multi-producer, multi-consumer queue between the daemon's threads.
// A full queue either drops its oldest item (live sources: the freshest frame
// matters, and memory stays bounded) or makes the producer wait (reproducible
// replays). close() lets consumers drain what is left and then stop.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace probeless::publish {

template <class T>
class BoundedQueue {
 public:
  enum class Push { Ok, DroppedOldest, Closed };

  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  // Never blocks: when full, the oldest item is discarded to make room.
  Push push_or_drop_oldest(T item) {
    std::lock_guard lock(mutex_);
    if (closed_) return Push::Closed;
    Push result = Push::Ok;
    if (items_.size() >= capacity_) {
      items_.pop_front();
      ++dropped_;
      result = Push::DroppedOldest;
    }
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return result;
  }

  // Waits for room; returns Closed (without queueing) once the queue is closed.
  Push push_wait(T item) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return Push::Closed;
    items_.push_back(std::move(item));
    not_empty_.notify_one();
    return Push::Ok;
  }

  // Waits up to `timeout` for an item. nullopt on timeout, or when closed and drained.
  std::optional<T> pop_for(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!not_empty_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); })) return std::nullopt;
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return item;
  }

  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  bool closed_and_empty() const {
    std::lock_guard lock(mutex_);
    return closed_ && items_.empty();
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  std::size_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }
  std::size_t capacity() const { return capacity_; }

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  std::size_t dropped_ = 0;
  bool closed_ = false;
};

}  // namespace probeless::publish

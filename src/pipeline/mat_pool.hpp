// Internal: per-frame image buffers handed out again once no one holds them,
// so a frame's large maps are not fresh allocations (and page faults) every
// frame. The pool keeps one reference to each buffer it made; a buffer whose
// only reference is the pool's (refcount 1) is free to be written again.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <mutex>
#include <vector>

namespace probeless {

class MatPool {
 public:
  // capacity: at most this many buffers are kept; past it take() allocates
  // buffers the pool forgets (freed when their last holder lets go).
  explicit MatPool(std::size_t capacity) : capacity_(capacity) {}

  // A buffer of this size and type that nothing else refers to; its content
  // is whatever it held before (the caller writes every element). Safe from
  // several threads.
  cv::Mat take(cv::Size size, int type);

  // Buffers kept (free or in use).
  std::size_t size() const;

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::vector<cv::Mat> buffers_;
};

}  // namespace probeless

// Image buffers handed out again once no one holds them, so a frame's large
// maps are not fresh allocations (and page faults) every frame. The pool keeps
// one reference to each buffer it made; a buffer whose only reference is the
// pool's (refcount 1) is free to be written again. The pipeline's frames and
// the shadow detector's maps take from one pool.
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
  // is whatever it held before (the caller writes every element). Continuous,
  // and its header spans the whole buffer. Safe from several threads.
  cv::Mat take(cv::Size size, int type) {
    std::lock_guard lock(mutex_);
    cv::Mat* spare = nullptr;  // a free buffer of another shape, replaced when the pool is full
    for (cv::Mat& m : buffers_) {
      if (!is_free(m)) continue;
      if (m.size() == size && m.type() == type) return m;
      spare = &m;
    }
    cv::Mat fresh(size, type);
    if (buffers_.size() < capacity_)
      buffers_.push_back(fresh);
    else if (spare != nullptr)
      *spare = fresh;  // a shape no longer asked for lets go of its memory
    return fresh;
  }

  // Buffers kept (free or in use).
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return buffers_.size();
  }

 private:
  // Only the pool's own reference is left. The count cannot rise under us: no
  // one else holds the buffer to copy it.
  static bool is_free(const cv::Mat& m) { return m.u != nullptr && m.u->refcount == 1; }

  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::vector<cv::Mat> buffers_;
};

}  // namespace probeless

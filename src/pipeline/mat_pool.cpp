#include "pipeline/mat_pool.hpp"

namespace probeless {

namespace {

// Only the pool's own reference is left. The count cannot rise under us: no
// one else holds the buffer to copy it.
bool is_free(const cv::Mat& m) { return m.u != nullptr && m.u->refcount == 1; }

}  // namespace

cv::Mat MatPool::take(cv::Size size, int type) {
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

std::size_t MatPool::size() const {
  std::lock_guard lock(mutex_);
  return buffers_.size();
}

}  // namespace probeless

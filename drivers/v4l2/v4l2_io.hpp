// The system calls a V4L2 device is driven with, behind an interface so that
// tests can stand in for the kernel (no /dev/video* is needed to test).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <memory>

namespace probeless::drivers {

class V4l2Io {
 public:
  virtual ~V4l2Io() = default;
  // As the libc functions: -1 and errno on failure.
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(std::size_t length, int fd, off_t offset) = 0;  // MAP_FAILED on failure
  virtual int munmap(void* address, std::size_t length) = 0;
  // > 0 when a buffer can be dequeued, 0 on timeout.
  virtual int poll(int fd, int timeout_ms) = 0;
};

std::shared_ptr<V4l2Io> system_v4l2_io();

}  // namespace probeless::drivers

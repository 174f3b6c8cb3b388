// A V4L2 capture device in memory, at the system-call boundary (V4l2Io): the
// formats it offers, mmap buffers, and frames the test hands it as raw
// buffers (YUYV bytes, MJPEG files), with the driver's sequence numbers. It
// can be unplugged and plugged back in.
#pragma once

#include "v4l2/v4l2_io.hpp"

#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace probeless::test {

class FakeV4l2 : public drivers::V4l2Io {
 public:
  FakeV4l2(std::string path, std::vector<std::uint32_t> formats, int width, int height)
      : path_(std::move(path)), formats_(std::move(formats)), width_(width), height_(height) {}

  // stamp_ns: the buffer's CLOCK_MONOTONIC time; none = when it is dequeued.
  void push_frame(std::vector<std::uint8_t> bytes, std::uint32_t sequence,
                  std::optional<std::int64_t> stamp_ns = std::nullopt) {
    std::lock_guard lock(mutex_);
    frames_.push_back({std::move(bytes), sequence, stamp_ns});
  }
  void unplug() {
    std::lock_guard lock(mutex_);
    plugged_ = false;
  }
  void replug() {
    std::lock_guard lock(mutex_);
    plugged_ = true;
  }
  int opens() const {
    std::lock_guard lock(mutex_);
    return opens_;
  }

  int open(const char* path, int) override {
    std::lock_guard lock(mutex_);
    if (path != path_ || !plugged_) return fail(ENOENT);
    ++opens_;
    buffers_.clear();
    return kFd;
  }
  int close(int) override { return 0; }
  int munmap(void*, std::size_t) override { return 0; }
  void* mmap(std::size_t length, int, off_t offset) override {
    std::lock_guard lock(mutex_);
    const auto i = static_cast<std::size_t>(offset / kOffsetStep);
    if (i >= buffers_.size() || length != buffers_[i].memory.size()) return MAP_FAILED;
    return buffers_[i].memory.data();
  }
  int poll(int, int timeout_ms) override {
    {
      std::lock_guard lock(mutex_);
      if (!plugged_) return fail(ENODEV);
      if (!frames_.empty() && queued() >= 0) return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 5)));
    return 0;
  }

  int ioctl(int, unsigned long request, void* arg) override {
    std::lock_guard lock(mutex_);
    if (!plugged_) return fail(ENODEV);
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* cap = static_cast<v4l2_capability*>(arg);
        *cap = {};
        cap->capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
        return 0;
      }
      case VIDIOC_ENUM_FMT: {
        auto* d = static_cast<v4l2_fmtdesc*>(arg);
        if (d->index >= formats_.size()) return fail(EINVAL);
        d->pixelformat = formats_[d->index];
        return 0;
      }
      case VIDIOC_S_FMT: {
        auto& pix = static_cast<v4l2_format*>(arg)->fmt.pix;
        bool offered = false;
        for (auto f : formats_) offered = offered || f == pix.pixelformat;
        if (!offered) pix.pixelformat = formats_.front();
        pix.width = static_cast<std::uint32_t>(width_);  // the sensor has one size
        pix.height = static_cast<std::uint32_t>(height_);
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* req = static_cast<v4l2_requestbuffers*>(arg);
        req->count = std::min<std::uint32_t>(req->count, 4);
        // Room for a YUYV frame or a compressed one (drivers size MJPEG buffers generously).
        const std::size_t size =
            std::max<std::size_t>(static_cast<std::size_t>(width_ * height_ * 2), 1 << 16);
        buffers_.assign(req->count, Buffer{std::vector<std::uint8_t>(size), false});
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->index >= buffers_.size()) return fail(EINVAL);
        b->length = static_cast<std::uint32_t>(buffers_[b->index].memory.size());
        b->m.offset = b->index * kOffsetStep;
        return 0;
      }
      case VIDIOC_QBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->index >= buffers_.size()) return fail(EINVAL);
        buffers_[b->index].queued = true;
        return 0;
      }
      case VIDIOC_DQBUF:
        return dequeue(static_cast<v4l2_buffer*>(arg));
      case VIDIOC_STREAMON:
      case VIDIOC_STREAMOFF:
        return 0;
      default:
        return fail(ENOTTY);
    }
  }

 private:
  static constexpr int kFd = 42;
  static constexpr off_t kOffsetStep = 1 << 20;
  struct Buffer {
    std::vector<std::uint8_t> memory;
    bool queued;
  };
  struct Pending {
    std::vector<std::uint8_t> bytes;
    std::uint32_t sequence;
    std::optional<std::int64_t> stamp_ns;
  };
  static int fail(int e) {
    errno = e;
    return -1;
  }
  int queued() const {
    for (std::size_t i = 0; i < buffers_.size(); ++i)
      if (buffers_[i].queued) return static_cast<int>(i);
    return -1;
  }
  int dequeue(v4l2_buffer* b) {
    const int i = queued();
    if (frames_.empty() || i < 0) return fail(EAGAIN);
    Pending p = std::move(frames_.front());
    frames_.pop_front();
    Buffer& buf = buffers_[static_cast<std::size_t>(i)];
    std::memcpy(buf.memory.data(), p.bytes.data(), std::min(p.bytes.size(), buf.memory.size()));
    buf.queued = false;
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (p.stamp_ns) now = {static_cast<time_t>(*p.stamp_ns / 1'000'000'000), *p.stamp_ns % 1'000'000'000};
    b->index = static_cast<std::uint32_t>(i);
    b->bytesused = static_cast<std::uint32_t>(p.bytes.size());
    b->sequence = p.sequence;
    b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    b->timestamp.tv_sec = now.tv_sec;
    b->timestamp.tv_usec = now.tv_nsec / 1000;
    return 0;
  }

  std::string path_;
  std::vector<std::uint32_t> formats_;
  int width_, height_;
  mutable std::mutex mutex_;
  std::vector<Buffer> buffers_;
  std::deque<Pending> frames_;
  bool plugged_ = true;
  int opens_ = 0;
};

// Two fake devices behind one V4l2Io, told apart by path and descriptor.
class FakeV4l2Pair : public drivers::V4l2Io {
 public:
  FakeV4l2Pair(std::shared_ptr<FakeV4l2> left, std::shared_ptr<FakeV4l2> right) : devices_{left, right} {}

  int open(const char* path, int flags) override {
    for (int i = 0; i < 2; ++i)
      if (devices_[i]->open(path, flags) >= 0) return kFirstFd + i;
    errno = ENOENT;
    return -1;
  }
  int close(int fd) override { return of(fd).close(fd); }
  int ioctl(int fd, unsigned long request, void* arg) override { return of(fd).ioctl(fd, request, arg); }
  void* mmap(std::size_t length, int fd, off_t offset) override { return of(fd).mmap(length, fd, offset); }
  int munmap(void*, std::size_t) override { return 0; }
  int poll(int fd, int timeout_ms) override { return of(fd).poll(fd, timeout_ms); }

 private:
  static constexpr int kFirstFd = 100;
  FakeV4l2& of(int fd) { return *devices_[fd == kFirstFd ? 0 : 1]; }
  std::shared_ptr<FakeV4l2> devices_[2];
};

}  // namespace probeless::test

// One V4L2 capture device (/dev/videoN): format negotiation, mmap buffers,
// dequeue and decode to RGB. V4l2Source drives one (side by side views) or
// two (a view each).
#pragma once

#include "probeless/time.hpp"
#include "v4l2/v4l2_io.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace probeless::drivers {

struct V4l2Capture {
  cv::Mat rgb;                 // the whole image, RGB
  std::int64_t device_ns = 0;  // buffer time (CLOCK_MONOTONIC), or dequeue time when the driver gives none
  TimePoint host;              // when it was dequeued, UTC
  std::uint32_t sequence = 0;
};

// What one read found: a buffer or not, the frames the driver's sequence
// numbers say were lost before it, and the decoded image or why not.
struct V4l2Read {
  bool buffer = false;
  std::uint64_t drops = 0;
  std::optional<V4l2Capture> capture;
  std::string error;  // the buffer arrived but did not decode
};

class V4l2Device {
 public:
  // pixel_format: "YUYV" or "MJPEG"; width/height: the image the driver must give.
  V4l2Device(std::string path, const std::string& pixel_format, int width, int height, int buffers,
             std::shared_ptr<V4l2Io> io);
  ~V4l2Device() { close(); }
  V4l2Device(const V4l2Device&) = delete;
  V4l2Device& operator=(const V4l2Device&) = delete;

  // DeviceLost when the device is not there; std::runtime_error when it
  // refuses the configuration (naming what it offers).
  void open();
  void close() noexcept;
  // Waits at most `timeout` for a buffer. DeviceLost when the device went away.
  V4l2Read read(std::chrono::milliseconds timeout);
  const std::string& path() const { return path_; }

 private:
  struct Mapped {
    void* data = nullptr;
    std::size_t length = 0;
  };
  void negotiate_format();
  void map_buffers();
  int xioctl(unsigned long request, void* arg, const char* what);
  cv::Mat decode(const Mapped& buffer, std::size_t bytes) const;

  std::string path_, pixel_format_;
  std::uint32_t fourcc_;
  int width_, height_, buffer_count_;
  std::shared_ptr<V4l2Io> io_;
  int fd_ = -1;
  std::vector<Mapped> buffers_;
  std::optional<std::uint32_t> last_sequence_;
};

}  // namespace probeless::drivers

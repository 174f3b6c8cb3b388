// UVC and other V4L2 cameras whose frames hold both views side by side:
// mmap streaming, YUYV or MJPEG (decoded with OpenCV), buffer timestamps
// (CLOCK_MONOTONIC) mapped to UTC by DeviceClock, drops counted from the
// driver's frame sequence numbers.
#pragma once

#include "base/device_clock.hpp"
#include "probeless/frame_source.hpp"
#include "v4l2/v4l2_io.hpp"

#include <toml++/toml.h>

#include <string>
#include <vector>

namespace probeless::drivers {

struct V4l2Settings {
  std::string rig_file;  // recording.json (recording-v1) describing the rig
  std::string device = "/dev/video0";
  std::string pixel_format = "YUYV";  // YUYV | MJPEG
  int width = 0, height = 0;          // the whole image (both views); 0 = twice the rig's width, its height
  int buffers = 4;
  ReconnectPolicy reconnect;
};

// [source.v4l2]; InputError naming file, line and key.
V4l2Settings parse_v4l2_settings(const toml::table& table, const std::string& file);

class V4l2Source : public DeviceSource {
 public:
  V4l2Source(V4l2Settings settings, Rig rig, SourceLogFn log, std::shared_ptr<V4l2Io> io = system_v4l2_io());
  ~V4l2Source() override;
  std::string describe() const override { return "v4l2 " + settings_.device; }

 protected:
  void open_device() override;
  std::optional<Frame> read_device(std::chrono::milliseconds timeout) override;
  void close_device() noexcept override;

 private:
  struct Mapped {
    void* data = nullptr;
    std::size_t length = 0;
  };
  void negotiate_format();
  void map_buffers();
  int xioctl(unsigned long request, void* arg, const char* what);
  Frame decode(const Mapped& buffer, std::size_t bytes) const;

  V4l2Settings settings_;
  std::shared_ptr<V4l2Io> io_;
  int fd_ = -1;
  std::uint32_t fourcc_ = 0;
  int width_ = 0, height_ = 0;
  std::vector<Mapped> buffers_;
  std::optional<std::uint32_t> last_sequence_;
  DeviceClock clock_;
};

}  // namespace probeless::drivers

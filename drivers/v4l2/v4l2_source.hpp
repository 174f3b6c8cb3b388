// UVC and other V4L2 cameras: one device whose frames hold both views side by
// side, or two devices (left, right) whose frames are paired by buffer
// timestamp. mmap streaming, YUYV or MJPEG (decoded with OpenCV), buffer
// timestamps (CLOCK_MONOTONIC) mapped to UTC by DeviceClock, drops counted
// from the drivers' frame sequence numbers (and unpaired frames of a pair).
#pragma once

#include "base/device_clock.hpp"
#include "base/frame_pairer.hpp"
#include "probeless/frame_source.hpp"
#include "v4l2/v4l2_device.hpp"
#include "v4l2/v4l2_io.hpp"

#include <toml++/toml.h>

#include <memory>
#include <string>
#include <vector>

namespace probeless::drivers {

struct V4l2Settings {
  std::string rig_file;  // recording.json (recording-v1) describing the rig
  // One device (side by side views) or two (left, right).
  std::vector<std::string> devices{"/dev/video0"};
  std::string pixel_format = "YUYV";  // YUYV | MJPEG
  // Each device's image; 0 = the rig's size (twice its width for one device).
  int width = 0, height = 0;
  int buffers = 4;
  std::int64_t pair_tolerance_ns = 5'000'000;  // two devices: frames further apart never pair
  ReconnectPolicy reconnect;
};

// [source.v4l2]; InputError naming file, line and key.
V4l2Settings parse_v4l2_settings(const toml::table& table, const std::string& file);

class V4l2Source : public DeviceSource {
 public:
  V4l2Source(V4l2Settings settings, Rig rig, SourceLogFn log, std::shared_ptr<V4l2Io> io = system_v4l2_io());
  ~V4l2Source() override;
  std::string describe() const override;

 protected:
  void open_device() override;
  std::optional<Frame> read_device(std::chrono::milliseconds timeout) override;
  void close_device() noexcept override;

 private:
  std::optional<V4l2Capture> take(V4l2Device& device, std::chrono::milliseconds timeout);
  std::optional<Frame> read_pair(std::chrono::milliseconds timeout);
  Frame side_by_side(const V4l2Capture& capture);
  Frame paired(const V4l2Capture& left, const V4l2Capture& right);
  void stamp(Frame& frame, const V4l2Capture& capture);
  std::optional<Frame> unusable(const std::string& why);

  V4l2Settings settings_;
  std::vector<std::unique_ptr<V4l2Device>> devices_;
  FramePairer<V4l2Capture> pairer_;
  std::uint64_t unpaired_counted_ = 0;
  DeviceClock clock_;
};

}  // namespace probeless::drivers

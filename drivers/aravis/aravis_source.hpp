// Stereo frames from Aravis cameras (GigE Vision, USB3 Vision): one camera
// delivering both views (side by side, or a multi-part payload with the
// camera's disparity), or two synchronised cameras paired by timestamp.
//
// Time: t is the device timestamp mapped to UTC by DeviceClock (the smallest
// observed receive delay defines the offset; t strictly increases). For two
// cameras the left one's timestamp is used, and pairing needs their clocks
// synchronised (PTP, or a common trigger with timestamp reset).
//
// Lost frames: a buffer with missing packets, a gap in the block ids, a frame
// of one camera without its mate, and a frame the stream discarded for want
// of a buffer (which leaves a gap in the ids) are each one drop in stats().
#pragma once

#include "aravis/aravis_device.hpp"
#include "aravis/aravis_settings.hpp"
#include "base/device_clock.hpp"
#include "base/frame_pairer.hpp"
#include "probeless/frame_source.hpp"

#include <memory>
#include <vector>

namespace probeless::drivers {

class AravisSource : public DeviceSource {
 public:
  AravisSource(AravisSettings settings, Rig rig, SourceLogFn log);
  ~AravisSource() override;
  std::string describe() const override;
  // The GigE Vision stream packet size the first camera negotiated (bytes);
  // 0 while no camera is open or for other transports.
  std::size_t packet_size() const { return devices_.empty() ? 0 : devices_.front()->packet_size(); }

 protected:
  void open_device() override;
  std::optional<Frame> read_device(std::chrono::milliseconds timeout) override;
  void close_device() noexcept override;

 private:
  struct View {
    cv::Mat rgb;
    std::uint64_t frame_id = 0;
    std::int64_t device_ns = 0;
    TimePoint host;
  };
  std::optional<Frame> read_single(std::chrono::milliseconds timeout);
  std::optional<Frame> read_pair(std::chrono::milliseconds timeout);
  // A complete buffer, or nullopt (incomplete ones and id gaps are counted as drops).
  std::optional<AravisDevice::Buffer> pop_complete(AravisDevice& device, std::chrono::milliseconds timeout);
  Frame split(const AravisDevice::Buffer& buffer) const;
  void stamp(Frame& frame, std::uint64_t frame_id, std::int64_t device_ns, TimePoint host);
  void poll_exposure();

  AravisSettings settings_;
  std::vector<std::unique_ptr<AravisDevice>> devices_;
  FramePairer<View> pairer_;
  std::uint64_t unpaired_counted_ = 0;
  DeviceClock clock_;
  ExposureInfo exposure_;
  std::chrono::steady_clock::time_point exposure_read_at_{};
};

}  // namespace probeless::drivers

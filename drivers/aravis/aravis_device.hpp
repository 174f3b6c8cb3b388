// One open Aravis camera (GigE Vision or USB3 Vision) and its stream: opened,
// configured and acquiring from construction to destruction.
#pragma once

#include "aravis/pixel_format.hpp"
#include "probeless/frame.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

// Aravis' C types, kept out of this header (arv.h pulls in GLib).
struct _ArvCamera;
struct _ArvStream;
struct _ArvBuffer;

namespace probeless::drivers {

struct AravisDeviceConfig {
  std::string id;                     // Aravis device id, serial number or IP address
  std::string pixel_format;           // GenICam name ("RGB8"); "" keeps the camera's
  int width = 0, height = 0;          // region of interest from (0, 0); 0 keeps the camera's
  std::optional<double> exposure_us;  // fixed exposure (auto exposure off)
  std::optional<double> gain_db;      // fixed gain (auto gain off)
  std::optional<double> frame_rate;   // Hz
  int packet_size = 0;                // GigE Vision only; 0 = negotiate the largest that passes
  int buffers = 8;                    // stream buffers
  // Called with the camera (ArvCamera*) after it is configured, before acquisition starts.
  std::function<void(_ArvCamera*)> on_open;
};

class AravisDevice {
 public:
  // One acquired buffer, returned to the stream when destroyed.
  class Buffer {
   public:
    Buffer(_ArvStream* stream, _ArvBuffer* buffer, std::size_t capacity)
        : stream_(stream), buffer_(buffer), capacity_(capacity) {}
    Buffer(Buffer&& o) noexcept : stream_(o.stream_), buffer_(o.buffer_), capacity_(o.capacity_) {
      o.buffer_ = nullptr;
    }
    Buffer& operator=(Buffer&&) = delete;
    ~Buffer();
    bool complete() const;       // every packet arrived
    std::string status() const;  // why it is not complete
    std::uint64_t frame_id() const;
    std::int64_t device_ns() const;  // the camera's timestamp
    TimePoint host_time() const;     // when Aravis received it (system clock, UTC)
    int parts() const;               // 1 for a plain image, n for a GenICam multi-part payload
    RawImage part(int index) const;

   private:
    _ArvStream* stream_;
    _ArvBuffer* buffer_;
    std::size_t capacity_;  // bytes allocated for the payload
  };

  // Throws DeviceLost when the camera cannot be opened or stops answering,
  // std::runtime_error naming the feature when the camera rejects a setting.
  explicit AravisDevice(const AravisDeviceConfig& config);
  ~AravisDevice();
  AravisDevice(const AravisDevice&) = delete;
  AravisDevice& operator=(const AravisDevice&) = delete;

  // The next buffer, nullopt on timeout; DeviceLost once the control channel is lost.
  std::optional<Buffer> pop(std::chrono::milliseconds timeout);
  // Where a complete buffer's frame id stands relative to the newest one:
  // how many frames were skipped before it, or that it is a late or repeated
  // buffer of a frame already counted (GigE Vision's 16-bit block ids count
  // 1..65535 and start over at 1).
  struct Arrival {
    std::uint64_t skipped = 0;
    bool stale = false;
  };
  Arrival arrive(std::uint64_t frame_id);
  // Exposure and gain as the camera reports them now.
  ExposureInfo exposure();
  const std::string& id() const { return id_; }
  std::size_t packet_size() const { return packet_size_; }

 private:
  void configure(const AravisDeviceConfig& config);
  std::string id_;
  _ArvCamera* camera_ = nullptr;
  _ArvStream* stream_ = nullptr;
  std::size_t payload_ = 0;
  std::size_t packet_size_ = 0;  // GigE Vision stream packets, bytes
  // The last buffer's arrival: a camera silent for long is not asked to stop.
  std::chrono::steady_clock::time_point last_buffer_at_ = std::chrono::steady_clock::now();
  std::unique_ptr<std::atomic<bool>> control_lost_ = std::make_unique<std::atomic<bool>>(false);
  std::optional<std::uint64_t> last_frame_id_;
};

}  // namespace probeless::drivers

// Frame sources: what the pipeline pulls frames from on the capture thread.
//
// FrameSource is what the service sees: replay of a recording and every live
// back end under drivers/. Live back ends derive from DeviceSource, which owns
// the lifecycle a camera goes through,
//
//   open + configure  ->  start  ->  read, read, ...  ->  stop + close
//
// and the recovery from a lost device: Streaming -> Disconnected (the device
// is closed) -> Reconnecting (reopen attempts with exponential backoff) ->
// Streaming. A back end implements only its device (the protected hooks); the
// counting, the state, the backoff and the gap flag are the base's.
#pragma once

#include "probeless/frame.hpp"
#include "probeless/rig.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

namespace probeless {

enum class SourceState { Streaming, Replay, Finished, Disconnected, Reconnecting };

const char* to_string(SourceState state);

// How a source reports what happens to its device (the daemon logs it).
enum class SourceLogLevel { Info, Warning, Error };
using SourceLogFn = std::function<void(SourceLogLevel, const std::string&)>;

struct SourceStats {
  std::uint64_t frames = 0;      // delivered by next()
  std::uint64_t drops = 0;       // frames the device produced that never arrived complete
  std::uint64_t errors = 0;      // frames that arrived but could not be decoded
  std::uint64_t reconnects = 0;  // device lost and reopened
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The rig the frames come from (intrinsics, pose at pan = tilt = 0, site).
  virtual const Rig& rig() const = 0;
  // Blocks until the next frame is available. nullopt when the source has
  // ended (replay finished) or is not delivering (see state()).
  virtual std::optional<Frame> next() = 0;
  virtual SourceState state() const = 0;
  // A short human-readable description ("replay /path", "aravis Fake_1").
  virtual std::string describe() const = 0;
  virtual SourceStats stats() const = 0;
  // Makes a waiting or later next() return nullopt at once (thread-safe).
  virtual void stop() = 0;
};

// Pan and tilt of the camera head, from encoders.
struct AngleSample {
  TimePoint t;                    // when the angles were read, UTC
  std::optional<double> pan_deg;  // absent when the axis has no encoder
  std::optional<double> tilt_deg;
};

class AngleSource {
 public:
  virtual ~AngleSource() = default;
  // The most recent reading, nullopt before the first one.
  virtual std::optional<AngleSample> latest() const = 0;
  // The angles at time t (UTC), interpolated between readings (see
  // angle_history.hpp); nullopt when t is outside what the source has read.
  virtual std::optional<AngleSample> at(TimePoint t) const = 0;
  virtual std::string describe() const = 0;
};

// Thrown by a back end's hooks when the device is gone or not (yet) there:
// the base closes it and reconnects. Any other exception is a configuration
// error and ends the source.
class DeviceLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReconnectPolicy {
  std::chrono::milliseconds first_retry{50};  // after a loss, the first reopen attempt
  std::chrono::milliseconds max_retry{500};   // backoff doubles up to this
  // Nothing from the device for this long while streaming counts as a lost
  // device (a GigE camera unplugged mid-stream often just stops sending).
  std::chrono::milliseconds frame_timeout{1000};
};

class DeviceSource : public FrameSource {
 public:
  DeviceSource(Rig rig, ReconnectPolicy policy, SourceLogFn log);

  const Rig& rig() const final { return rig_; }
  std::optional<Frame> next() final;
  SourceState state() const final { return state_; }
  SourceStats stats() const final;
  void stop() final { stopped_ = true; }
  // Frames then carry the pan/tilt `angles` gives at their time t (an axis it
  // cannot give is absent). Call before the first next().
  void attach_angles(std::shared_ptr<const AngleSource> angles) { angles_ = std::move(angles); }

 protected:
  // Opens, configures and starts the device. DeviceLost when it is absent.
  virtual void open_device() = 0;
  // Waits at most `timeout` for one frame: the frame (left/right, optional
  // disparity, device timestamp, t, exposure), or nullopt on timeout.
  // DeviceLost when the device went away.
  virtual std::optional<Frame> read_device(std::chrono::milliseconds timeout) = 0;
  // Stops acquisition and releases the device; must not throw.
  virtual void close_device() noexcept = 0;

  // For back ends: frames the device lost (missing packets, unpaired halves)
  // and frames that arrived but could not be decoded.
  void count_drops(std::uint64_t n = 1);
  void count_errors(std::uint64_t n = 1);
  // The device was heard from without delivering a frame (an incomplete
  // one): it is not lost, however long it delivers nothing usable.
  void device_alive() { last_frame_at_ = Clock::now(); }
  void log(SourceLogLevel level, const std::string& message) const {
    if (log_) log_(level, message);
  }
  // Derived destructors call this so close_device() runs while they still exist.
  void close_if_open() noexcept;

 private:
  using Clock = std::chrono::steady_clock;
  bool try_open();
  void lose(const std::string& why);
  std::optional<Frame> deliver(Frame frame);

  Rig rig_;
  ReconnectPolicy policy_;
  SourceLogFn log_;
  std::shared_ptr<const AngleSource> angles_;
  std::string last_open_error_;
  std::atomic<SourceState> state_{SourceState::Reconnecting};
  std::atomic<bool> stopped_{false};
  bool open_ = false;
  bool ever_streamed_ = false;
  bool gap_ = false;
  std::chrono::milliseconds backoff_{0};
  Clock::time_point retry_at_{};
  Clock::time_point last_frame_at_{};
  std::int64_t next_index_ = 0;
  std::atomic<std::uint64_t> frames_{0}, drops_{0}, errors_{0}, reconnects_{0};
};

}  // namespace probeless

// Maps a device's clock (a camera's tick counter or PTP time, a V4L2 buffer's
// CLOCK_MONOTONIC stamp) to UTC.
//
//   t_utc = t_device + offset,   offset ~ host_utc_at_receipt - t_device
//
// Each frame gives one sample of the offset, too large by the transport delay
// (exposure readout, network, scheduling). The smallest sample is the best
// estimate, so the offset follows a smaller sample at once and a larger one
// only by 1/256 of the excess per frame: a late frame barely moves it, while a
// device clock running slower than the host's is still followed. Jumps in the
// host clock (NTP steps) therefore reach t slowly, and t is forced strictly
// increasing: a frame never carries a time at or before its predecessor's,
// also across reset() (a reopened device whose counter restarted).
#pragma once

#include "probeless/time.hpp"

#include <cstdint>
#include <optional>

namespace probeless::drivers {

// The host's CLOCK_MONOTONIC now, in ns: the clock V4L2 buffers and GPIO edge
// events are stamped with.
std::int64_t monotonic_ns();
// The host's UTC now (the system clock), as the frames' and events' TimePoint.
TimePoint utc_now();

class DeviceClock {
 public:
  TimePoint to_utc(std::int64_t device_ns, TimePoint host_received);
  // Forgets the offset (the device's clock may have restarted); t stays monotonic.
  void reset() { offset_ns_.reset(); }

 private:
  std::optional<std::int64_t> offset_ns_;
  std::optional<TimePoint> last_;
};

}  // namespace probeless::drivers

#include "base/device_clock.hpp"

namespace probeless::drivers {

TimePoint DeviceClock::to_utc(std::int64_t device_ns, TimePoint host_received) {
  const std::int64_t sample = host_received.time_since_epoch().count() - device_ns;
  if (!offset_ns_ || sample < *offset_ns_)
    offset_ns_ = sample;
  else
    *offset_ns_ += (sample - *offset_ns_) / 256;
  TimePoint t{std::chrono::nanoseconds(device_ns + *offset_ns_)};
  if (last_ && t <= *last_) t = *last_ + std::chrono::nanoseconds(1);
  last_ = t;
  return t;
}

}  // namespace probeless::drivers

#include "base/device_clock.hpp"

#include <ctime>

namespace probeless::drivers {

TimePoint utc_now() {
  return std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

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

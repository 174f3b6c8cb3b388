// Time stamps: UTC instants with nanosecond resolution, and their ISO 8601 text.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace probeless {

// A UTC instant. std::chrono::system_clock counts Unix time, which ignores
// leap seconds: 23:59:60 is therefore not representable and is rejected by the
// parser (the solar-position code converts UTC to TT through ERFA, which knows
// the leap-second table).
using TimePoint = std::chrono::sys_time<std::chrono::nanoseconds>;

// Parses "YYYY-MM-DDThh:mm:ss[.fraction]Z" (the recording format's `t`). The Z
// suffix is required; the fraction may have 0 to 9 digits. Returns nullopt on
// anything else, including out-of-range fields (month 13, Feb 30, hour 24).
std::optional<TimePoint> parse_iso8601_utc(std::string_view text);

// Formats as "YYYY-MM-DDThh:mm:ss.fffZ" with `fraction_digits` (0..9) digits.
std::string format_iso8601_utc(TimePoint t, int fraction_digits = 3);

// Seconds from a to b, as a double.
inline double seconds_between(TimePoint a, TimePoint b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace probeless

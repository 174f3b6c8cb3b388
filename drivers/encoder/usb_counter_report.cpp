#include "encoder/usb_counter_report.hpp"

#include <stdexcept>
#include <string>

namespace probeless::drivers {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("USB counter report: " + what); }

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

}  // namespace

CounterReport parse_counter_report(const std::uint8_t* data, std::size_t size) {
  if (size < kCounterReportHeader)
    bad(std::to_string(size) + " bytes, shorter than its " + std::to_string(kCounterReportHeader) +
        "-byte header");
  if (data[0] != kCounterReportType) bad("type " + std::to_string(data[0]) + ", expected 80 (0x50)");
  if (data[1] != kCounterReportVersion)
    bad("protocol version " + std::to_string(data[1]) + ", this program speaks version 1");
  const std::size_t n = data[2];
  if (n < 1 || n > 8) bad(std::to_string(n) + " counters, expected 1 to 8");
  const int bits = data[3];
  if (bits < 8 || bits > 32) bad("counters of " + std::to_string(bits) + " bits, expected 8 to 32");
  const std::size_t expected = kCounterReportHeader + 4 * n;
  if (size != expected)
    bad(std::to_string(size) + " bytes for " + std::to_string(n) + " counters, expected " +
        std::to_string(expected));
  CounterReport r;
  r.bits = bits;
  r.sequence = static_cast<std::uint16_t>(data[4] | data[5] << 8);
  const std::uint32_t mask = bits == 32 ? 0xffffffffu : (std::uint32_t{1} << bits) - 1;
  for (std::size_t k = 0; k < n; ++k) {
    r.counters.push_back(le32(data + kCounterReportHeader + 4 * k) & mask);
    r.referenced.push_back(((data[6] >> k) & 1) != 0);
  }
  return r;
}

std::vector<std::uint8_t> encode_counter_report(const CounterReport& r) {
  std::vector<std::uint8_t> out(kCounterReportHeader + 4 * r.counters.size(), 0);
  out[0] = kCounterReportType;
  out[1] = kCounterReportVersion;
  out[2] = static_cast<std::uint8_t>(r.counters.size());
  out[3] = static_cast<std::uint8_t>(r.bits);
  out[4] = static_cast<std::uint8_t>(r.sequence & 0xff);
  out[5] = static_cast<std::uint8_t>(r.sequence >> 8);
  for (std::size_t k = 0; k < r.counters.size(); ++k) {
    if (k < r.referenced.size() && r.referenced[k]) out[6] |= static_cast<std::uint8_t>(1u << k);
    for (int b = 0; b < 4; ++b)
      out[kCounterReportHeader + 4 * k + b] = static_cast<std::uint8_t>(r.counters[k] >> (8 * b));
  }
  return out;
}

}  // namespace probeless::drivers

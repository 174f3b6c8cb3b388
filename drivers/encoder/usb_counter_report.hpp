// The report a USB counter device sends: the protocol probeless speaks to a
// USB encoder interface (a microcontroller counting the encoders' quadrature
// edges in hardware).
//
// The device has vendor and product ids of its maker's choosing (given in
// [source.encoders.<axis>] usb) and sends reports on the first interrupt (or
// bulk) IN endpoint of interface 0, at least every 20 ms and whenever a
// counter changes. A report is 8 + 4 N bytes, little-endian:
//
//   offset  size  field
//   0       1     0x50 ('P'): a counter report
//   1       1     protocol version: 1
//   2       1     N, the number of counters: 1 to 8
//   3       1     B, the counters' width in bits: 8 to 32
//   4       2     sequence number, +1 per report (wraps at 65536)
//   6       1     flags: bit k set = counter k is referenced (its index pulse
//                 was seen since power-up and nothing was lost since; a
//                 device without index lines sets it at power-up)
//   7       1     0 (reserved)
//   8 + 4k  4     counter k; its low B bits count, wrapping at 2^B
//
// The host stamps each report when its transfer completes (UTC); the counts
// are unwrapped on the host (CounterUnwrapper: a counter must move less than
// 2^(B-1) between two reports). A counter that is not referenced gives no
// angle; a missing sequence number is a lost report (counted, harmless: the
// counters are absolute).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace probeless::drivers {

constexpr std::uint8_t kCounterReportType = 0x50;
constexpr std::uint8_t kCounterReportVersion = 1;
constexpr std::size_t kCounterReportHeader = 8;

struct CounterReport {
  int bits = 32;
  std::uint16_t sequence = 0;
  std::vector<std::uint32_t> counters;  // masked to `bits`
  std::vector<bool> referenced;         // per counter
};

// std::invalid_argument naming what is wrong ("USB counter report: 10 bytes
// for 2 counters, expected 16").
CounterReport parse_counter_report(const std::uint8_t* data, std::size_t size);

// The bytes of a report (devices' firmware and tests).
std::vector<std::uint8_t> encode_counter_report(const CounterReport& report);

}  // namespace probeless::drivers

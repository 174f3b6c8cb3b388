// The boundary between a USB counter device and the code that reads it: what
// happens on the bus, as events. LibusbTransport (libusb_transport.hpp) is the
// real one; tests script their own.
#pragma once

#include "probeless/time.hpp"

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace probeless::drivers {

struct UsbEvent {
  enum class Kind {
    Arrived,   // the device is there and open, reports follow (detail: which device)
    Left,      // the device went away (detail: why)
    Report,    // one transfer's bytes (data), received at t
    Unusable,  // a matching device is there but cannot be used (detail: why; e.g. permissions)
  };
  Kind kind = Kind::Report;
  std::vector<std::uint8_t> data;
  TimePoint t;  // when the host received it, UTC
  std::string detail;
};

class UsbTransport {
 public:
  virtual ~UsbTransport() = default;
  // What happened, in order; empty after `timeout` without anything.
  virtual std::vector<UsbEvent> wait(std::chrono::milliseconds timeout) = 0;
  virtual std::string describe() const = 0;
  // The devices on the bus with the transport's ids now, one line each
  // ("bus B device D"), whether open or not: what --list-sources shows.
  virtual std::vector<std::string> matching_devices() const = 0;
};

}  // namespace probeless::drivers

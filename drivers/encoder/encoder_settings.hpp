// [source.encoders]: the pan and tilt encoders whose angles every frame of a
// live source carries (DeviceSource::attach_angles). Each axis is either a
// quadrature encoder on GPIO lines or one counter of a USB counter device
// (usb_encoder.hpp); axes on the same chip or USB device share one reader.
//
//   [source.encoders]
//   hold_ms = 250                # a frame later than the last reading by more: no angles
//   [source.encoders.pan]
//   chip = "gpiochip0"           # GPIO: chip, lines A and B, optional index line
//   line_a = 17
//   line_b = 18
//   line_index = 27
//   index_count = 0              # the count at the index pulse
//   debounce_us = 5
//   counts_per_rev = 4096        # 4 x the encoder's lines per revolution
//   offset_deg = 0               # the calibrated angle at count 0
//   direction = 1                # or -1
//   [source.encoders.tilt]
//   usb = "1209:7050"            # USB: vendor:product (hex), optionally :serial
//   usb_counter = 1              # which of the device's counters
//   counts_per_rev = 4096
#pragma once

#include "encoder/quadrature_decoder.hpp"
#include "probeless/frame_source.hpp"

#include <toml++/toml.h>

#include <memory>
#include <optional>
#include <string>

namespace probeless::drivers {

struct UsbDeviceId {
  std::uint16_t vendor = 0, product = 0;
  std::string serial;  // empty: any device with these ids
  std::string text() const;
  bool operator==(const UsbDeviceId&) const = default;
};

struct EncoderAxisSettings {
  // GPIO quadrature encoder (chip not empty) ...
  std::string chip;
  unsigned line_a = 0, line_b = 0;
  std::optional<unsigned> line_index;
  // ... or a USB counter device's counter (usb set).
  std::optional<UsbDeviceId> usb;
  unsigned usb_counter = 0;
  QuadratureConfig decoder;  // counts per revolution, offset, direction (debounce and index: GPIO)
  // Axes with the same key share one reader.
  std::string device_key() const;
};

struct EncoderSettings {
  std::optional<EncoderAxisSettings> pan, tilt;
  std::chrono::nanoseconds hold = std::chrono::milliseconds(250);
  bool any() const { return pan || tilt; }
};

// [source.encoders] (the table as parsed, for its lines); InputError naming
// file, line and key.
EncoderSettings parse_encoder_settings(const toml::table& table, const std::string& file);

// Opens the readers of both axes; std::runtime_error naming the chip, line or
// device when one cannot be had (a USB device that is absent is not an error:
// its axis reads as absent until it is plugged in). `log` reports what
// happens to USB devices.
std::shared_ptr<AngleSource> open_encoders(const EncoderSettings& settings, SourceLogFn log);

}  // namespace probeless::drivers

// What probelessd --list-sources says of the encoder back ends: the GPIO chips
// there are, and for each USB counter device the config names (its
// vendor:product ids, which the device's maker chooses), where it is on the bus.
#pragma once

#include "encoder/encoder_settings.hpp"
#include "encoder/usb_transport.hpp"

#include <toml++/toml.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace probeless::drivers {

using UsbTransportFactory = std::function<std::unique_ptr<UsbTransport>(const UsbDeviceId& id)>;

// One line per USB device the settings name, with the axes that read it and
// where the transport finds it: "1209:7050 (pan, tilt): bus 1 device 4", or
// "... : not found". Empty when no axis is on a USB device.
std::vector<std::string> list_usb_encoders(const EncoderSettings& settings, const UsbTransportFactory& open);

// The encoder part of --list-sources, for [source.encoders] `encoders` (empty
// when no config names any); InputError when the table is invalid.
std::string list_encoders(const toml::table& encoders, const std::string& file);

}  // namespace probeless::drivers

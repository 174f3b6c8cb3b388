#include "encoder/encoder_listing.hpp"

#ifdef PROBELESS_WITH_LIBUSB
#include "encoder/libusb_transport.hpp"
#endif

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace probeless::drivers {
namespace {

// The USB devices the settings name, in axis order, each with its axes' names.
std::vector<std::pair<UsbDeviceId, std::string>> usb_devices(const EncoderSettings& s) {
  std::vector<std::pair<UsbDeviceId, std::string>> devices;
  for (const auto& [name, axis] : {std::pair{"pan", &s.pan}, std::pair{"tilt", &s.tilt}}) {
    if (!*axis || !(*axis)->usb) continue;
    const UsbDeviceId& id = *(*axis)->usb;
    auto same = std::find_if(devices.begin(), devices.end(), [&](const auto& d) { return d.first == id; });
    if (same == devices.end())
      devices.emplace_back(id, name);
    else
      same->second += std::string(", ") + name;
  }
  return devices;
}

[[maybe_unused]] std::vector<std::string> gpio_chips() {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec))
    if (entry.path().filename().string().rfind("gpiochip", 0) == 0) found.push_back(entry.path().string());
  std::sort(found.begin(), found.end());
  return found;
}

void list_gpio(std::ostream& out) {
#ifdef PROBELESS_WITH_GPIOD
  out << "encoders gpio: quadrature encoders on GPIO lines (libgpiod; [source.encoders.<axis>] chip, line_a, "
         "line_b)\n";
  const std::vector<std::string> chips = gpio_chips();
  if (chips.empty()) out << "  (no GPIO chips found)\n";
  for (const std::string& c : chips) out << "  " << c << "\n";
#else
  out << "encoders gpio: not built in (libgpiod was missing at build time)\n";
#endif
}

void list_usb(std::ostream& out, const EncoderSettings& settings) {
#ifdef PROBELESS_WITH_LIBUSB
  out << "encoders usb: USB counter devices (libusb; any vendor:product ids given as "
         "[source.encoders.<axis>] "
         "usb = \"vendor:product[:serial]\")\n";
  const std::vector<std::string> lines = list_usb_encoders(
      settings, [](const UsbDeviceId& id) { return std::make_unique<LibusbTransport>(id); });
  if (lines.empty()) out << "  (no USB encoder configured: --list-sources --config FILE looks for its ids)\n";
  for (const std::string& l : lines) out << "  " << l << "\n";
#else
  (void)settings;
  out << "encoders usb: not built in (libusb-1.0 was missing at build time)\n";
#endif
}

}  // namespace

std::vector<std::string> list_usb_encoders(const EncoderSettings& settings, const UsbTransportFactory& open) {
  std::vector<std::string> lines;
  for (const auto& [id, axes] : usb_devices(settings)) {
    std::string where;
    try {
      const std::vector<std::string> found = open(id)->matching_devices();
      for (const std::string& f : found) where += (where.empty() ? "" : "; ") + f;
      if (where.empty()) where = "not found";
    } catch (const std::exception& e) {  // libusb could not start: say why, list the rest
      where = std::string("cannot look: ") + e.what();
    }
    lines.push_back(id.text() + " (" + axes + "): " + where);
  }
  return lines;
}

std::string list_encoders(const toml::table& encoders, const std::string& file) {
  const EncoderSettings settings =
      encoders.empty() ? EncoderSettings{} : parse_encoder_settings(encoders, file);
  std::ostringstream out;
  list_gpio(out);
  list_usb(out, settings);
  return out.str();
}

}  // namespace probeless::drivers

#include "encoder/encoder_settings.hpp"

#include "encoder/encoder_angles.hpp"
#include "probeless/config_table.hpp"
#ifdef PROBELESS_WITH_GPIOD
#include "encoder/gpiod_edge_reader.hpp"
#endif
#ifdef PROBELESS_WITH_LIBUSB
#include "encoder/libusb_transport.hpp"
#include "encoder/usb_encoder.hpp"
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace probeless::drivers {
namespace {

// "1209:7050" or "1209:7050:SERIAL"; nullopt when it is not that.
std::optional<UsbDeviceId> parse_usb_id(const std::string& text) {
  unsigned vendor = 0, product = 0;
  int used = 0;
  if (std::sscanf(text.c_str(), "%4x:%4x%n", &vendor, &product, &used) != 2) return std::nullopt;
  UsbDeviceId id{static_cast<std::uint16_t>(vendor), static_cast<std::uint16_t>(product), ""};
  const std::string rest = text.substr(static_cast<std::size_t>(used));
  if (rest.empty()) return id;
  if (rest[0] != ':' || rest.size() < 2) return std::nullopt;
  id.serial = rest.substr(1);
  return id;
}

unsigned read_line(ConfigTable& t, const std::string& key) {
  std::int64_t v = -1;
  t.read(key, v, 0, 1023);
  if (v < 0) t.fail(key, "required: the line's offset on the GPIO chip");
  return static_cast<unsigned>(v);
}

// The count's geometry, shared by both kinds of encoder.
void read_scale(ConfigTable& t, QuadratureConfig& d) {
  t.read("counts_per_rev", d.counts_per_rev, 4, std::int64_t{1} << 40);
  t.read("offset_deg", d.offset_deg, -360, 360);
  std::int64_t direction = d.direction;
  t.read("direction", direction, -1, 1);
  if (direction == 0) t.fail("direction", "must be 1 or -1");
  d.direction = static_cast<int>(direction);
}

void read_gpio(ConfigTable& t, EncoderAxisSettings& a) {
  a.line_a = read_line(t, "line_a");
  a.line_b = read_line(t, "line_b");
  if (a.line_a == a.line_b) t.fail("line_b", "must differ from line_a");
  if (const auto index = t.read_optional("line_index", 0, 1023)) {
    if (*index != std::floor(*index)) t.fail("line_index", "expected an integer");
    a.line_index = static_cast<unsigned>(*index);
  }
  if (const auto count = t.read_optional("index_count", -1e15, 1e15)) {
    if (!a.line_index) t.fail("index_count", "needs line_index");
    a.decoder.index_count = static_cast<std::int64_t>(*count);
  }
  std::int64_t debounce_us = 0;
  t.read("debounce_us", debounce_us, 0, 1'000'000);
  a.decoder.debounce_ns = debounce_us * 1000;
}

void read_usb(ConfigTable& t, EncoderAxisSettings& a, const std::string& text) {
  a.usb = parse_usb_id(text);
  if (!a.usb)
    t.fail("usb", "expected \"vendor:product\" or \"vendor:product:serial\" in hex, got \"" + text + "\"");
  std::int64_t counter = 0;
  t.read("usb_counter", counter, 0, 15);
  a.usb_counter = static_cast<unsigned>(counter);
}

std::optional<EncoderAxisSettings> read_axis(ConfigTable& parent, const std::string& name,
                                             const std::string& file) {
  const toml::table* table = parent.read_table(name);
  if (!table) return std::nullopt;
  ConfigTable t(table, "source.encoders." + name, file);
  EncoderAxisSettings a;
  std::string usb;
  t.read("chip", a.chip);
  t.read("usb", usb);
  if (a.chip.empty() == usb.empty())
    t.fail("chip", "give either chip (a GPIO quadrature encoder) or usb (a USB counter device)");
  if (!a.chip.empty())
    read_gpio(t, a);
  else
    read_usb(t, a, usb);
  read_scale(t, a.decoder);
  t.unknown_keys_are_errors();
  return a;
}

// Pan from one reader, tilt from another (axes on different devices).
class PanTiltAngles : public AngleSource {
 public:
  PanTiltAngles(std::shared_ptr<AngleSource> pan, std::shared_ptr<AngleSource> tilt)
      : pan_(std::move(pan)), tilt_(std::move(tilt)) {}
  std::optional<AngleSample> latest() const override { return merge(pan_->latest(), tilt_->latest()); }
  std::optional<AngleSample> at(TimePoint t) const override { return merge(pan_->at(t), tilt_->at(t)); }
  std::string describe() const override { return "pan " + pan_->describe() + ", tilt " + tilt_->describe(); }

 private:
  static std::optional<AngleSample> merge(const std::optional<AngleSample>& p,
                                          const std::optional<AngleSample>& t) {
    if (!p && !t) return std::nullopt;
    AngleSample s;
    s.t = p && t ? std::max(p->t, t->t) : (p ? p->t : t->t);
    if (p) s.pan_deg = p->pan_deg;
    if (t) s.tilt_deg = t->tilt_deg;
    return s;
  }
  std::shared_ptr<AngleSource> pan_, tilt_;
};

std::optional<EncoderAxis> gpio_axis(const std::optional<EncoderAxisSettings>& a) {
  if (!a) return std::nullopt;
  return EncoderAxis{a->line_a, a->line_b, a->line_index, a->decoder};
}

// One reader for the axes given (both on the same device, or one of them).
std::shared_ptr<AngleSource> open_device(const std::optional<EncoderAxisSettings>& pan,
                                         const std::optional<EncoderAxisSettings>& tilt,
                                         std::chrono::nanoseconds hold, SourceLogFn log) {
  const EncoderAxisSettings& any = pan ? *pan : *tilt;
  if (!any.chip.empty()) {
#ifdef PROBELESS_WITH_GPIOD
    std::vector<unsigned> lines;
    for (const auto* a : {&pan, &tilt}) {
      if (!*a) continue;
      lines.push_back((*a)->line_a);
      lines.push_back((*a)->line_b);
      if ((*a)->line_index) lines.push_back(*(*a)->line_index);
    }
    return std::make_shared<EncoderAngles>(std::make_unique<GpiodEdgeReader>(any.chip, lines), gpio_axis(pan),
                                           gpio_axis(tilt), hold);
#else
    throw std::runtime_error(
        "[source.encoders]: GPIO encoders need libgpiod, which this program is built without");
#endif
  }
#ifdef PROBELESS_WITH_LIBUSB
  auto counter = [](const std::optional<EncoderAxisSettings>& a) -> std::optional<UsbCounterAxis> {
    if (!a) return std::nullopt;
    return UsbCounterAxis{a->usb_counter, a->decoder};
  };
  return std::make_shared<UsbEncoderAngles>(std::make_unique<LibusbTransport>(*any.usb), counter(pan),
                                            counter(tilt), hold, std::move(log));
#else
  (void)log;
  throw std::runtime_error(
      "[source.encoders]: USB encoders need libusb-1.0, which this program is built without");
#endif
}

}  // namespace

std::string UsbDeviceId::text() const {
  char ids[16];
  std::snprintf(ids, sizeof ids, "%04x:%04x", vendor, product);
  return serial.empty() ? std::string(ids) : std::string(ids) + ":" + serial;
}

std::string EncoderAxisSettings::device_key() const {
  return chip.empty() ? "usb " + usb->text() : "gpio " + chip;
}

EncoderSettings parse_encoder_settings(const toml::table& table, const std::string& file) {
  ConfigTable t(&table, "source.encoders", file);
  EncoderSettings s;
  std::int64_t hold_ms = std::chrono::duration_cast<std::chrono::milliseconds>(s.hold).count();
  t.read("hold_ms", hold_ms, 0, 60000);
  s.hold = std::chrono::milliseconds(hold_ms);
  s.pan = read_axis(t, "pan", file);
  s.tilt = read_axis(t, "tilt", file);
  if (!s.any()) t.fail("pan", "[source.encoders] needs [source.encoders.pan] or [source.encoders.tilt]");
  if (s.pan && s.tilt && s.pan->device_key() == s.tilt->device_key()) {
    if (s.pan->usb && s.pan->usb_counter == s.tilt->usb_counter)
      t.fail("tilt", "pan and tilt read the same usb_counter");
    if (!s.pan->chip.empty()) {
      const std::vector<unsigned> p{s.pan->line_a, s.pan->line_b}, q{s.tilt->line_a, s.tilt->line_b};
      for (unsigned l : q)
        if (std::find(p.begin(), p.end(), l) != p.end())
          t.fail("tilt", "uses line " + std::to_string(l) + ", which pan uses too");
    }
  }
  t.unknown_keys_are_errors();
  return s;
}

std::shared_ptr<AngleSource> open_encoders(const EncoderSettings& s, SourceLogFn log) {
  if (!s.any()) return nullptr;
  if (!s.pan || !s.tilt || s.pan->device_key() == s.tilt->device_key())
    return open_device(s.pan, s.tilt, s.hold, std::move(log));
  return std::make_shared<PanTiltAngles>(open_device(s.pan, std::nullopt, s.hold, log),
                                         open_device(std::nullopt, s.tilt, s.hold, log));
}

}  // namespace probeless::drivers

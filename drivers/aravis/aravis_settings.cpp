#include "aravis/aravis_settings.hpp"

#include "probeless/config_table.hpp"

namespace probeless::drivers {
namespace {

std::optional<double> positive(ConfigTable& t, const std::string& key, double max) {
  return t.read_optional(key, 1e-9, max);
}

int read_int(ConfigTable& t, const std::string& key, int value, int min, int max) {
  std::int64_t v = value;
  t.read(key, v, min, max);
  return static_cast<int>(v);
}

std::chrono::milliseconds read_ms(ConfigTable& t, const std::string& key, std::chrono::milliseconds value) {
  return std::chrono::milliseconds(read_int(t, key, static_cast<int>(value.count()), 1, 600000));
}

}  // namespace

AravisSettings parse_aravis_settings(const toml::table& table, const std::string& file) {
  ConfigTable t(&table, "source.aravis", file);
  AravisSettings s;
  t.read("rig", s.rig_file);
  if (s.rig_file.empty()) t.fail("rig", "required: the rig's recording.json (intrinsics, response, pose)");
  std::vector<std::string> ids;
  t.read("devices", ids);
  if (ids.empty() || ids.size() > 2) t.fail("devices", "expected one camera id, or two (left, right)");
  std::string layout = ids.size() == 2 ? "pair" : "side_by_side";
  t.read("layout", layout);
  if (layout == "side_by_side")
    s.layout = StereoLayout::SideBySide;
  else if (layout == "multipart")
    s.layout = StereoLayout::MultiPart;
  else if (layout == "pair")
    s.layout = StereoLayout::Pair;
  else
    t.fail("layout", "expected \"side_by_side\", \"multipart\" or \"pair\", got \"" + layout + "\"");
  if ((s.layout == StereoLayout::Pair) != (ids.size() == 2))
    t.fail("layout", "\"pair\" takes two devices, \"side_by_side\" and \"multipart\" one");

  AravisDeviceConfig common;
  t.read("pixel_format", common.pixel_format);
  common.width = read_int(t, "width", 0, 0, 65535);
  common.height = read_int(t, "height", 0, 0, 65535);
  common.exposure_us = positive(t, "exposure_us", 1e8);
  common.gain_db = t.read_optional("gain_db", -100, 100);
  common.frame_rate = positive(t, "frame_rate", 10000);
  common.packet_size = read_int(t, "packet_size", 0, 0, 65535);
  if (common.packet_size != 0 && common.packet_size < 576)
    t.fail("packet_size", "must be 0 (negotiate) or >= 576");
  common.buffers = read_int(t, "buffers", common.buffers, 2, 256);
  for (const std::string& id : ids) {
    AravisDeviceConfig d = common;
    d.id = id;
    s.devices.push_back(d);
  }
  double tolerance_us = 1000;
  t.read("pair_tolerance_us", tolerance_us, 0, 1e6);
  s.pair_tolerance_ns = static_cast<std::int64_t>(tolerance_us * 1000);
  t.read("fake", s.fake_interface);
  s.reconnect.frame_timeout = read_ms(t, "frame_timeout_ms", s.reconnect.frame_timeout);
  s.reconnect.max_retry = read_ms(t, "reconnect_max_ms", s.reconnect.max_retry);
  t.unknown_keys_are_errors();
  return s;
}

}  // namespace probeless::drivers

#include "v4l2/v4l2_source.hpp"

#include "probeless/config_table.hpp"

#include <opencv2/core.hpp>

#include <stdexcept>

namespace probeless::drivers {
V4l2Settings parse_v4l2_settings(const toml::table& table, const std::string& file) {
  ConfigTable t(&table, "source.v4l2", file);
  V4l2Settings s;
  t.read("rig", s.rig_file);
  if (s.rig_file.empty()) t.fail("rig", "required: the rig's recording.json (intrinsics, response, pose)");
  std::string device;
  t.read("device", device);
  std::vector<std::string> devices;
  t.read("devices", devices);
  if (!device.empty() && !devices.empty()) t.fail("devices", "give device (one) or devices (two), not both");
  if (!device.empty()) s.devices = {device};
  if (!devices.empty()) s.devices = devices;
  if (s.devices.size() > 2 || (s.devices.size() == 2 && s.devices[0] == s.devices[1]))
    t.fail("devices", "one device (side by side views) or two different ones (left, right)");
  if (const auto tol = t.read_optional("pair_tolerance_us", 1, 1e6)) {
    if (s.devices.size() != 2) t.fail("pair_tolerance_us", "only for two devices");
    s.pair_tolerance_ns = static_cast<std::int64_t>(*tol * 1000);
  }
  t.read("pixel_format", s.pixel_format);
  if (s.pixel_format != "YUYV" && s.pixel_format != "MJPEG")
    t.fail("pixel_format", "expected \"YUYV\" or \"MJPEG\", got \"" + s.pixel_format + "\"");
  std::int64_t v = 0;
  t.read("width", v, 0, 16384);
  s.width = static_cast<int>(v);
  v = 0;
  t.read("height", v, 0, 16384);
  s.height = static_cast<int>(v);
  v = s.buffers;
  t.read("buffers", v, 2, 32);
  s.buffers = static_cast<int>(v);
  v = s.reconnect.frame_timeout.count();
  t.read("frame_timeout_ms", v, 1, 600000);
  s.reconnect.frame_timeout = std::chrono::milliseconds(v);
  v = s.reconnect.max_retry.count();
  t.read("reconnect_max_ms", v, 1, 600000);
  s.reconnect.max_retry = std::chrono::milliseconds(v);
  t.unknown_keys_are_errors();
  return s;
}

V4l2Source::V4l2Source(V4l2Settings settings, Rig rig, SourceLogFn log, std::shared_ptr<V4l2Io> io)
    : DeviceSource(std::move(rig), settings.reconnect, std::move(log)),
      settings_(std::move(settings)),
      pairer_(settings_.pair_tolerance_ns, kMaxWaitingForMate) {
  const bool pair = settings_.devices.size() == 2;
  const int width = settings_.width > 0 ? settings_.width : (pair ? 1 : 2) * this->rig().camera.width;
  const int height = settings_.height > 0 ? settings_.height : this->rig().camera.height;
  for (const std::string& path : settings_.devices)
    devices_.push_back(
        std::make_unique<V4l2Device>(path, settings_.pixel_format, width, height, settings_.buffers, io));
}

V4l2Source::~V4l2Source() { close_if_open(); }

std::string V4l2Source::describe() const {
  return "v4l2 " + settings_.devices.front() + (devices_.size() == 2 ? " + " + settings_.devices[1] : "");
}

void V4l2Source::open_device() {
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    try {
      devices_[i]->open();
    } catch (...) {
      for (std::size_t j = 0; j < i; ++j) devices_[j]->close();
      throw;
    }
  }
  pairer_.clear();
  clock_.reset();
}

void V4l2Source::close_device() noexcept {
  for (auto& d : devices_) d->close();
}

// One read of one device, its drops and errors counted.
std::optional<V4l2Capture> V4l2Source::take(V4l2Device& device, std::chrono::milliseconds timeout) {
  V4l2Read r = device.read(timeout);
  if (!r.buffer) return std::nullopt;
  device_alive();
  if (r.drops) count_drops(r.drops);
  if (!r.error.empty()) {
    count_errors();
    log(SourceLogLevel::Error, r.error);
  }
  return std::move(r.capture);
}

std::optional<Frame> V4l2Source::read_device(std::chrono::milliseconds timeout) {
  if (devices_.size() == 2) return read_pair(timeout);
  const std::optional<V4l2Capture> c = take(*devices_.front(), timeout);
  if (!c) return std::nullopt;
  try {
    return side_by_side(*c);
  } catch (const std::invalid_argument& e) {
    return unusable(e.what());
  }
}

// A frame of the wrong size for the rig: an error, counted and logged.
std::optional<Frame> V4l2Source::unusable(const std::string& why) {
  count_errors();
  log(SourceLogLevel::Error, describe() + ": " + why);
  return std::nullopt;
}

// Both devices in turn until a pair completes or the time is up.
std::optional<Frame> V4l2Source::read_pair(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    for (int side = 0; side < 2; ++side) {
      std::optional<V4l2Capture> c = take(*devices_[static_cast<std::size_t>(side)], kPairPoll);
      if (!c) continue;
      const std::int64_t t = c->device_ns;
      auto pair = pairer_.push(static_cast<Side>(side), t, std::move(*c));
      if (pairer_.unpaired() > unpaired_counted_) {
        count_drops(pairer_.unpaired() - unpaired_counted_);
        unpaired_counted_ = pairer_.unpaired();
      }
      if (pair) {
        try {
          return paired(pair->first, pair->second);
        } catch (const std::invalid_argument& e) {
          return unusable(e.what());
        }
      }
    }
  } while (std::chrono::steady_clock::now() < deadline);
  return std::nullopt;
}

void V4l2Source::stamp(Frame& frame, const V4l2Capture& c) {
  frame.device_timestamp_ns = c.device_ns;
  frame.device_frame_id = c.sequence;
  frame.host_time = c.host;
  frame.t = clock_.to_utc(c.device_ns, c.host);
}

Frame V4l2Source::side_by_side(const V4l2Capture& c) {
  const int w = rig().camera.width, h = rig().camera.height;
  if (c.rgb.cols != 2 * w || c.rgb.rows != h)
    throw std::invalid_argument(std::to_string(c.rgb.cols) + "x" + std::to_string(c.rgb.rows) +
                                " frames, side by side views of the rig need " + std::to_string(2 * w) + "x" +
                                std::to_string(h));
  Frame f;
  f.left = c.rgb(cv::Rect(0, 0, w, h)).clone();
  f.right = c.rgb(cv::Rect(w, 0, w, h)).clone();
  stamp(f, c);
  return f;
}

// The left device's time stamps the frame (the two are within the tolerance).
Frame V4l2Source::paired(const V4l2Capture& left, const V4l2Capture& right) {
  const cv::Size rig_size(rig().camera.width, rig().camera.height);
  for (const V4l2Capture* c : {&left, &right})
    if (c->rgb.size() != rig_size)
      throw std::invalid_argument(std::to_string(c->rgb.cols) + "x" + std::to_string(c->rgb.rows) +
                                  " frames, the rig's views are " + std::to_string(rig_size.width) + "x" +
                                  std::to_string(rig_size.height));
  Frame f;
  f.left = left.rgb;
  f.right = right.rgb;
  stamp(f, left);
  return f;
}

}  // namespace probeless::drivers

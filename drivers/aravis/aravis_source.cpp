#include "aravis/aravis_source.hpp"

#include <arv.h>

#include <stdexcept>

namespace probeless::drivers {
namespace {

// Exposure and gain are read back from the camera this often (auto exposure
// changes them; reading costs a control-channel round trip).
constexpr std::chrono::seconds kExposurePoll{1};

}  // namespace

AravisSource::AravisSource(AravisSettings settings, Rig rig, SourceLogFn log)
    : DeviceSource(std::move(rig), settings.reconnect, std::move(log)),
      settings_(std::move(settings)),
      pairer_(settings_.pair_tolerance_ns, kMaxWaitingForMate) {
  if (settings_.fake_interface) arv_enable_interface("Fake");
}

AravisSource::~AravisSource() { close_if_open(); }

std::string AravisSource::describe() const {
  std::string d = "aravis";
  for (const auto& c : settings_.devices) d += " " + c.id;
  return d;
}

void AravisSource::open_device() {
  devices_.clear();
  for (const AravisDeviceConfig& c : settings_.devices) devices_.push_back(std::make_unique<AravisDevice>(c));
  pairer_.clear();
  clock_.reset();
  exposure_read_at_ = {};
}

void AravisSource::close_device() noexcept { devices_.clear(); }

std::optional<Frame> AravisSource::read_device(std::chrono::milliseconds timeout) {
  return settings_.layout == StereoLayout::Pair ? read_pair(timeout) : read_single(timeout);
}

// Only right after a frame arrived: a camera that went away would block each
// register read for its whole retry time.
void AravisSource::poll_exposure() {
  if (std::chrono::steady_clock::now() - exposure_read_at_ < kExposurePoll) return;
  exposure_ = devices_.front()->exposure();
  exposure_read_at_ = std::chrono::steady_clock::now();
}

// Drops are counted by frame id: the ids between two delivered frames are
// frames the camera sent that did not arrive complete (missing packets, or
// not at all). Incomplete buffers carry unreliable ids, so only complete
// ones are counted against.
std::optional<AravisDevice::Buffer> AravisSource::pop_complete(AravisDevice& device,
                                                               std::chrono::milliseconds timeout) {
  std::optional<AravisDevice::Buffer> b = device.pop(timeout);
  if (!b) return std::nullopt;
  device_alive();  // an incomplete buffer still shows the camera is there
  if (!b->complete()) return std::nullopt;
  const AravisDevice::Arrival arrival = device.arrive(b->frame_id());
  if (arrival.stale) return std::nullopt;  // a late frame, counted as dropped already
  if (arrival.skipped) count_drops(arrival.skipped);
  return b;
}

void AravisSource::stamp(Frame& frame, std::uint64_t frame_id, std::int64_t device_ns, TimePoint host) {
  poll_exposure();
  frame.device_frame_id = frame_id;
  frame.device_timestamp_ns = device_ns;
  frame.host_time = host;
  frame.t = clock_.to_utc(device_ns, host);
  // The readings are up to a second old: only a value the config fixed (auto
  // exposure or auto gain off) is known to be this frame's, and only such a
  // value is passed on (the shadow stage takes exposure ratios from it).
  frame.exposure.white_balance = exposure_.white_balance;
  const AravisDeviceConfig& config = settings_.devices.front();
  if (config.exposure_us) frame.exposure.exposure_us = exposure_.exposure_us;
  if (config.gain_db) frame.exposure.gain_db = exposure_.gain_db;
}

std::optional<Frame> AravisSource::read_single(std::chrono::milliseconds timeout) {
  std::optional<AravisDevice::Buffer> b = pop_complete(*devices_.front(), timeout);
  if (!b) return std::nullopt;
  Frame frame;
  try {
    frame = split(*b);
  } catch (const std::invalid_argument& e) {
    count_errors();
    log(SourceLogLevel::Error, describe() + ": frame " + std::to_string(b->frame_id()) + ": " + e.what());
    return std::nullopt;
  }
  stamp(frame, b->frame_id(), b->device_ns(), b->host_time());
  return frame;
}

Frame AravisSource::split(const AravisDevice::Buffer& buffer) const {
  const int w = rig().camera.width, h = rig().camera.height;
  Frame f;
  if (settings_.layout == StereoLayout::MultiPart) {
    if (buffer.parts() < 2)
      throw std::runtime_error(describe() + ": layout = \"multipart\" but the camera sends " +
                               std::to_string(buffer.parts()) + " part(s)");
    f.left = to_rgb(buffer.part(0));
    f.right = to_rgb(buffer.part(1));
    if (buffer.parts() >= 3) {
      const DisparityEncoding enc = rig().disparity.value_or(DisparityEncoding{});
      f.disparity = to_disparity(buffer.part(2), enc.scale, enc.invalid);
    }
    return f;
  }
  // The halves are copied out of the buffer: an RGB8 image needs no copy of its own first.
  const cv::Mat both = rgb_view(buffer.part(0));
  if (both.cols != 2 * w || both.rows != h)
    throw std::runtime_error(describe() + ": the camera sends " + std::to_string(both.cols) + "x" +
                             std::to_string(both.rows) + " images; side by side views of the rig's " +
                             std::to_string(w) + "x" + std::to_string(h) + " need " + std::to_string(2 * w) +
                             "x" + std::to_string(h) + " (set width/height in [source.aravis])");
  f.left = both(cv::Rect(0, 0, w, h)).clone();
  f.right = both(cv::Rect(w, 0, w, h)).clone();
  return f;
}

std::optional<Frame> AravisSource::read_pair(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    for (Side side : {Side::Left, Side::Right}) {
      std::optional<AravisDevice::Buffer> b = pop_complete(*devices_[static_cast<int>(side)], kPairPoll);
      if (!b) continue;
      View view;
      try {
        view = View{to_rgb(b->part(0)), b->frame_id(), b->device_ns(), b->host_time()};
      } catch (const std::invalid_argument& e) {
        count_errors();
        log(SourceLogLevel::Error, describe() + ": " + e.what());
        continue;
      }
      auto pair = pairer_.push(side, view.device_ns, std::move(view));
      if (pairer_.unpaired() > unpaired_counted_) count_drops(pairer_.unpaired() - unpaired_counted_);
      unpaired_counted_ = pairer_.unpaired();
      if (!pair) continue;
      Frame frame;
      frame.left = std::move(pair->first.rgb);
      frame.right = std::move(pair->second.rgb);
      stamp(frame, pair->first.frame_id, pair->first.device_ns, pair->first.host);
      return frame;
    }
  } while (std::chrono::steady_clock::now() < deadline);
  return std::nullopt;
}

}  // namespace probeless::drivers

#include "aravis/aravis_device.hpp"

#include "probeless/frame_source.hpp"

#include <arv.h>

#include <stdexcept>

namespace probeless::drivers {
namespace {

static_assert(pfnc::kMono8 == ARV_PIXEL_FORMAT_MONO_8 && pfnc::kRGB8 == ARV_PIXEL_FORMAT_RGB_8_PACKED &&
              pfnc::kBayerRG8 == ARV_PIXEL_FORMAT_BAYER_RG_8 &&
              pfnc::kCoord3D_C16 == ARV_PIXEL_FORMAT_COORD3D_C_16 &&
              pfnc::kYUV422_YUYV == ARV_PIXEL_FORMAT_YUV_422_YUYV_PACKED);

// A GLib error as an exception: the device's absence or a transport failure is
// DeviceLost (reconnect), a rejected feature or value is a configuration error.
[[noreturn]] void throw_error(GError* error, const std::string& what) {
  const std::string message = what + ": " + (error ? error->message : "failed");
  const bool transport =
      error && error->domain == ARV_DEVICE_ERROR &&
      (error->code == ARV_DEVICE_ERROR_NOT_CONNECTED || error->code == ARV_DEVICE_ERROR_TRANSFER_ERROR ||
       error->code == ARV_DEVICE_ERROR_TIMEOUT || error->code == ARV_DEVICE_ERROR_NOT_FOUND ||
       error->code == ARV_DEVICE_ERROR_PROTOCOL_ERROR);
  if (error) g_error_free(error);
  if (transport) throw DeviceLost(message);
  throw std::runtime_error(message);
}

void check(GError* error, const std::string& what) {
  if (error) throw_error(error, what);
}

void on_control_lost(ArvDevice*, gpointer flag) { static_cast<std::atomic<bool>*>(flag)->store(true); }

}  // namespace

AravisDevice::AravisDevice(const AravisDeviceConfig& config) : id_(config.id) {
  GError* error = nullptr;
  camera_ = arv_camera_new(config.id.c_str(), &error);
  if (!camera_) {
    const std::string message = "camera " + config.id + ": " + (error ? error->message : "not found");
    if (error) g_error_free(error);
    throw DeviceLost(message);
  }
  try {
    configure(config);
    g_signal_connect(arv_camera_get_device(camera_), "control-lost", G_CALLBACK(on_control_lost),
                     control_lost_.get());
    if (config.on_open) config.on_open(camera_);
    stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, &error);
    if (!stream_) throw_error(error, "camera " + id_ + ": creating the stream");
    payload_ = arv_camera_get_payload(camera_, &error);
    check(error, "camera " + id_ + ": payload size");
    for (int i = 0; i < config.buffers; ++i)
      arv_stream_push_buffer(stream_, arv_buffer_new_allocate(payload_));
    arv_camera_start_acquisition(camera_, &error);
    check(error, "camera " + id_ + ": starting acquisition");
  } catch (...) {
    if (stream_) g_object_unref(stream_);
    g_object_unref(camera_);
    throw;
  }
}

void AravisDevice::configure(const AravisDeviceConfig& c) {
  GError* error = nullptr;
  const std::string at = "camera " + id_ + ": ";
  if (!c.pixel_format.empty()) {
    arv_camera_set_pixel_format_from_string(camera_, c.pixel_format.c_str(), &error);
    check(error, at + "PixelFormat = " + c.pixel_format);
  }
  if (c.width > 0 || c.height > 0) {
    gint x, y, w, h;
    arv_camera_get_region(camera_, &x, &y, &w, &h, &error);
    check(error, at + "reading the region");
    arv_camera_set_region(camera_, 0, 0, c.width > 0 ? c.width : w, c.height > 0 ? c.height : h, &error);
    check(error, at + "Width/Height = " + std::to_string(c.width) + "x" + std::to_string(c.height));
  }
  if (c.exposure_us) {
    if (arv_camera_is_exposure_auto_available(camera_, nullptr))
      arv_camera_set_exposure_time_auto(camera_, ARV_AUTO_OFF, nullptr);
    arv_camera_set_exposure_time(camera_, *c.exposure_us, &error);
    check(error, at + "ExposureTime = " + std::to_string(*c.exposure_us) + " us");
  }
  if (c.gain_db) {
    if (arv_camera_is_gain_auto_available(camera_, nullptr))
      arv_camera_set_gain_auto(camera_, ARV_AUTO_OFF, nullptr);
    arv_camera_set_gain(camera_, *c.gain_db, &error);
    check(error, at + "Gain = " + std::to_string(*c.gain_db) + " dB");
  }
  if (c.frame_rate) {
    arv_camera_set_frame_rate(camera_, *c.frame_rate, &error);
    check(error, at + "AcquisitionFrameRate = " + std::to_string(*c.frame_rate));
  }
  if (arv_camera_is_gv_device(camera_)) {
    if (c.packet_size > 0)
      arv_camera_gv_set_packet_size(camera_, c.packet_size, &error);
    else
      arv_camera_gv_auto_packet_size(camera_, &error);
    check(error, at + "GevSCPSPacketSize");
    packet_size_ = arv_camera_gv_get_packet_size(camera_, nullptr);
  }
}

AravisDevice::~AravisDevice() {
  // A lost camera answers nothing: do not wait for it to acknowledge the stop.
  const bool silent = std::chrono::steady_clock::now() - last_buffer_at_ > std::chrono::milliseconds(300);
  if (!*control_lost_ && !silent) arv_camera_stop_acquisition(camera_, nullptr);
  g_object_unref(stream_);
  g_object_unref(camera_);
}

std::optional<AravisDevice::Buffer> AravisDevice::pop(std::chrono::milliseconds timeout) {
  if (*control_lost_) throw DeviceLost("camera " + id_ + ": control channel lost");
  ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(timeout.count()) * 1000);
  if (!buffer) return std::nullopt;
  last_buffer_at_ = std::chrono::steady_clock::now();
  return Buffer(stream_, buffer, payload_);
}

AravisDevice::Arrival AravisDevice::arrive(std::uint64_t frame_id) {
  if (!last_frame_id_) {
    last_frame_id_ = frame_id;
    return {};
  }
  const std::uint64_t last = *last_frame_id_;
  std::int64_t ahead;  // frames from the newest one to this one
  if (last <= 0xFFFF && frame_id <= 0xFFFF) {
    constexpr std::int64_t kCycle = 0xFFFF;  // ids 1..65535
    ahead =
        ((static_cast<std::int64_t>(frame_id) - static_cast<std::int64_t>(last)) % kCycle + kCycle) % kCycle;
    if (ahead > kCycle / 2) ahead -= kCycle;
  } else {
    ahead = static_cast<std::int64_t>(frame_id - last);
  }
  if (ahead <= 0) return {0, true};
  last_frame_id_ = frame_id;
  return {static_cast<std::uint64_t>(ahead - 1), false};
}

ExposureInfo AravisDevice::exposure() {
  ExposureInfo e;
  GError* error = nullptr;
  if (arv_camera_is_exposure_time_available(camera_, nullptr)) {
    const double us = arv_camera_get_exposure_time(camera_, &error);
    if (!error) e.exposure_us = us;
    g_clear_error(&error);
  }
  if (arv_camera_is_gain_available(camera_, nullptr)) {
    const double gain = arv_camera_get_gain(camera_, &error);
    if (!error) e.gain_db = gain;
    g_clear_error(&error);
  }
  return e;
}

AravisDevice::Buffer::~Buffer() {
  if (buffer_) arv_stream_push_buffer(stream_, buffer_);
}

bool AravisDevice::Buffer::complete() const {
  return arv_buffer_get_status(buffer_) == ARV_BUFFER_STATUS_SUCCESS;
}

std::string AravisDevice::Buffer::status() const {
  switch (arv_buffer_get_status(buffer_)) {
    case ARV_BUFFER_STATUS_SUCCESS:
      return "complete";
    case ARV_BUFFER_STATUS_MISSING_PACKETS:
      return "missing packets";
    case ARV_BUFFER_STATUS_TIMEOUT:
      return "timed out before every packet arrived";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH:
      return "larger than the buffer";
    case ARV_BUFFER_STATUS_ABORTED:
      return "aborted";
    default:
      return "incomplete (status " + std::to_string(arv_buffer_get_status(buffer_)) + ")";
  }
}

std::uint64_t AravisDevice::Buffer::frame_id() const { return arv_buffer_get_frame_id(buffer_); }
std::int64_t AravisDevice::Buffer::device_ns() const {
  return static_cast<std::int64_t>(arv_buffer_get_timestamp(buffer_));
}
TimePoint AravisDevice::Buffer::host_time() const {
  return TimePoint(std::chrono::nanoseconds(arv_buffer_get_system_timestamp(buffer_)));
}

int AravisDevice::Buffer::parts() const {
  if (arv_buffer_get_payload_type(buffer_) != ARV_BUFFER_PAYLOAD_TYPE_MULTIPART) return 1;
  return static_cast<int>(arv_buffer_get_n_parts(buffer_));
}

RawImage AravisDevice::Buffer::part(int index) const {
  RawImage r;
  if (arv_buffer_get_payload_type(buffer_) != ARV_BUFFER_PAYLOAD_TYPE_MULTIPART) {
    if (index != 0) throw std::invalid_argument("an image buffer has no part " + std::to_string(index));
    r.data = arv_buffer_get_data(buffer_, &r.size);  // the whole payload is the image
    // A fake camera filled by a custom pattern reports no size: its buffer is the whole allocation.
    if (r.size == 0 && complete()) r.size = capacity_;
    r.width = arv_buffer_get_image_width(buffer_);
    r.height = arv_buffer_get_image_height(buffer_);
    r.pixel_format = arv_buffer_get_image_pixel_format(buffer_);
    return r;
  }
  const auto i = static_cast<guint>(index);
  r.data = arv_buffer_get_part_data(buffer_, i, &r.size);
  r.width = arv_buffer_get_part_width(buffer_, i);
  r.height = arv_buffer_get_part_height(buffer_, i);
  r.pixel_format = arv_buffer_get_part_pixel_format(buffer_, i);
  return r;
}

}  // namespace probeless::drivers

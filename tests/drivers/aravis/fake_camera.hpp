// Serves chosen images through Aravis' in-process fake camera ("Fake_1"): its
// fill-pattern callback copies image k = frame id mod n into every buffer and,
// when asked, overrides the buffer's device timestamp.
#pragma once

#include "aravis/aravis_device.hpp"

#include <arv.h>
#include <opencv2/core.hpp>

#include <cstring>
#include <functional>
#include <mutex>
#include <vector>

namespace probeless::test {

class FakeCameraFeed {
 public:
  // RGB8 images of one size; all frames come from them in turn.
  explicit FakeCameraFeed(std::vector<cv::Mat> images) : images_(std::move(images)) {}

  // Device timestamp for frame id k; unset = the fake camera's own clock.
  std::function<std::int64_t(std::uint64_t frame_id)> timestamp;

  // For AravisDeviceConfig::on_open: installs the fill pattern on the opened camera.
  std::function<void(_ArvCamera*)> installer() {
    return [this](_ArvCamera* camera) {
      install(arv_fake_device_get_fake_camera(ARV_FAKE_DEVICE(arv_camera_get_device(camera))));
    };
  }
  // Serves the images from `fake`, e.g. the camera behind an in-process
  // ArvGvFakeCamera (arv_gv_fake_camera_get_fake_camera).
  void install(ArvFakeCamera* fake) { arv_fake_camera_set_fill_pattern(fake, &FakeCameraFeed::fill, this); }

  // The image index served in frame `id`.
  std::size_t index_of(std::uint64_t id) const { return static_cast<std::size_t>(id % images_.size()); }
  const std::vector<cv::Mat>& images() const { return images_; }
  int fills() const {
    std::lock_guard lock(mutex_);
    return fills_;
  }

 private:
  static void fill(ArvBuffer* buffer, void* self, guint32, guint32, ArvPixelFormat) {
    auto* feed = static_cast<FakeCameraFeed*>(self);
    // The buffer holds the camera's whole payload (Aravis reports no size to a custom pattern).
    auto* data = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
    const std::uint64_t id = arv_buffer_get_frame_id(buffer);
    const cv::Mat& image = feed->images_[feed->index_of(id)];
    const std::size_t bytes = image.total() * image.elemSize();
    if (arv_buffer_get_image_width(buffer) * arv_buffer_get_image_height(buffer) * 3 ==
        static_cast<int>(bytes))
      std::memcpy(data, image.data, bytes);
    if (feed->timestamp) arv_buffer_set_timestamp(buffer, static_cast<guint64>(feed->timestamp(id)));
    std::lock_guard lock(feed->mutex_);
    ++feed->fills_;
  }

  std::vector<cv::Mat> images_;
  mutable std::mutex mutex_;
  int fills_ = 0;
};

}  // namespace probeless::test

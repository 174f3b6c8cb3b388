// An image file's bytes through the decoding and checks RecordingReader::load
// applies, both as a colour image and as a disparity image, for a 32x24
// camera (the size of the seed corpus). Bad input must end in an InputError.
#include "probeless/error.hpp"
#include "recording/frame_image.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace {

probeless::CameraIntrinsics fuzz_camera() {
  probeless::CameraIntrinsics c;
  c.width = 32;
  c.height = 24;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const probeless::CameraIntrinsics camera = fuzz_camera();
  static const probeless::DisparityEncoding encoding{256.0, 0};
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const probeless::ImageOrigin origin{"left/000000.png", "frames.jsonl:1"};
  try {
    const cv::Mat rgb = probeless::decode_colour_image(bytes, camera, origin);
    if (rgb.cols != camera.width || rgb.rows != camera.height || rgb.channels() != 3) __builtin_trap();
  } catch (const probeless::InputError&) {
  }
  try {
    const cv::Mat disparity = probeless::decode_disparity_image(bytes, camera, encoding, origin);
    if (disparity.type() != CV_32FC1 || disparity.cols != camera.width) __builtin_trap();
  } catch (const probeless::InputError&) {
  }
  return 0;
}

#include "v4l2/v4l2_device.hpp"

#include "base/device_clock.hpp"
#include "probeless/error.hpp"
#include "probeless/frame_source.hpp"
#include "probeless/image_file.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <opencv2/imgproc.hpp>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <span>
#include <stdexcept>

namespace probeless::drivers {
namespace {

std::string fourcc_name(std::uint32_t f) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>((f >> (8 * i)) & 0xff);
  return s;
}

// The device is gone (unplugged, driver reset) rather than refusing a request.
bool device_gone(int error) { return error == ENODEV || error == EIO || error == ENXIO || error == ENOENT; }

}  // namespace

V4l2Device::V4l2Device(std::string path, const std::string& pixel_format, int width, int height, int buffers,
                       std::shared_ptr<V4l2Io> io)
    : path_(std::move(path)),
      pixel_format_(pixel_format),
      fourcc_(pixel_format == "MJPEG" ? V4L2_PIX_FMT_MJPEG : V4L2_PIX_FMT_YUYV),
      width_(width),
      height_(height),
      buffer_count_(buffers),
      io_(std::move(io)) {}

int V4l2Device::xioctl(unsigned long request, void* arg, const char* what) {
  const int r = io_->ioctl(fd_, request, arg);
  if (r == -1) {
    const int e = errno;
    const std::string message = "v4l2 " + path_ + ": " + what + ": " + std::strerror(e);
    if (device_gone(e)) throw DeviceLost(message);
    throw std::runtime_error(message);
  }
  return r;
}

void V4l2Device::open() {
  fd_ = io_->open(path_.c_str(), O_RDWR | O_NONBLOCK);
  if (fd_ < 0) throw DeviceLost(path_ + ": " + std::strerror(errno));
  try {
    v4l2_capability cap{};
    xioctl(VIDIOC_QUERYCAP, &cap, "VIDIOC_QUERYCAP");
    const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING))
      throw std::runtime_error("v4l2 " + path_ + ": not a streaming video capture device");
    negotiate_format();
    map_buffers();
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(VIDIOC_STREAMON, &type, "VIDIOC_STREAMON");
  } catch (...) {
    close();
    throw;
  }
  last_sequence_.reset();
}

// Asks for the configured format and size; the driver answers with what it
// will do, which must be exactly that.
void V4l2Device::negotiate_format() {
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(width_);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(height_);
  fmt.fmt.pix.pixelformat = fourcc_;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  xioctl(VIDIOC_S_FMT, &fmt, "VIDIOC_S_FMT");
  if (fmt.fmt.pix.pixelformat == fourcc_ && fmt.fmt.pix.width == static_cast<std::uint32_t>(width_) &&
      fmt.fmt.pix.height == static_cast<std::uint32_t>(height_))
    return;
  std::string offered;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; io_->ioctl(fd_, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index)
    offered += (offered.empty() ? "" : ", ") + fourcc_name(desc.pixelformat);
  throw std::runtime_error("v4l2 " + path_ + ": asked for " + pixel_format_ + " " + std::to_string(width_) +
                           "x" + std::to_string(height_) + ", the driver offers " +
                           fourcc_name(fmt.fmt.pix.pixelformat) + " " + std::to_string(fmt.fmt.pix.width) +
                           "x" + std::to_string(fmt.fmt.pix.height) + " (formats: " + offered + ")");
}

void V4l2Device::map_buffers() {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(buffer_count_);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  xioctl(VIDIOC_REQBUFS, &req, "VIDIOC_REQBUFS");
  if (req.count < 2) throw std::runtime_error("v4l2 " + path_ + ": the driver gives fewer than 2 buffers");
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    xioctl(VIDIOC_QUERYBUF, &b, "VIDIOC_QUERYBUF");
    void* p = io_->mmap(b.length, fd_, static_cast<off_t>(b.m.offset));
    if (p == MAP_FAILED) throw DeviceLost("v4l2 " + path_ + ": mmap: " + std::strerror(errno));
    buffers_.push_back({p, b.length});
    xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
  }
}

void V4l2Device::close() noexcept {
  if (fd_ < 0) return;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  io_->ioctl(fd_, VIDIOC_STREAMOFF, &type);
  for (const Mapped& m : buffers_) io_->munmap(m.data, m.length);
  buffers_.clear();
  io_->close(fd_);
  fd_ = -1;
}

V4l2Read V4l2Device::read(std::chrono::milliseconds timeout) {
  V4l2Read out;
  const int ready = io_->poll(fd_, static_cast<int>(timeout.count()));
  if (ready < 0) throw DeviceLost("v4l2 " + path_ + ": " + std::strerror(errno));
  if (ready == 0) return out;
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (io_->ioctl(fd_, VIDIOC_DQBUF, &b) == -1) {
    if (errno == EAGAIN) return out;
    xioctl(VIDIOC_DQBUF, &b, "VIDIOC_DQBUF");  // throws with the reason
  }
  out.buffer = true;
  const TimePoint host = utc_now();
  if (last_sequence_ && b.sequence > *last_sequence_ + 1) out.drops = b.sequence - *last_sequence_ - 1;
  last_sequence_ = b.sequence;
  if (b.flags & V4L2_BUF_FLAG_ERROR) {
    ++out.drops;
  } else {
    try {
      out.capture = V4l2Capture{decode(buffers_.at(b.index), b.bytesused), 0, host, b.sequence};
    } catch (const std::exception& e) {
      out.error = "v4l2 " + path_ + ": frame " + std::to_string(b.sequence) + ": " + e.what();
    }
  }
  xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
  if (out.capture) {
    // Buffer times are CLOCK_MONOTONIC: the device time, which the source
    // maps to UTC through the host's receive time (DeviceClock).
    const std::int64_t stamp = static_cast<std::int64_t>(b.timestamp.tv_sec) * 1'000'000'000 +
                               static_cast<std::int64_t>(b.timestamp.tv_usec) * 1000;
    const bool monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    out.capture->device_ns = monotonic && stamp > 0 ? stamp : monotonic_ns();
  }
  return out;
}

cv::Mat V4l2Device::decode(const Mapped& buffer, std::size_t bytes) const {
  cv::Mat rgb;
  if (fourcc_ == V4L2_PIX_FMT_YUYV) {
    const std::size_t needed = static_cast<std::size_t>(width_) * height_ * 2;
    if (bytes < needed || buffer.length < needed)
      throw std::invalid_argument("YUYV frame of " + std::to_string(bytes) + " bytes, " +
                                  std::to_string(needed) + " needed");
    const cv::Mat yuyv(height_, width_, CV_8UC2, buffer.data);
    cv::cvtColor(yuyv, rgb, cv::COLOR_YUV2RGB_YUYV);
  } else {
    const std::span jpeg(static_cast<const std::uint8_t*>(buffer.data), std::min(bytes, buffer.length));
    cv::Mat bgr;
    try {
      bgr = decode_jpeg(jpeg, "MJPEG frame");
    } catch (const InputError& e) {
      throw std::invalid_argument(std::string("MJPEG frame does not decode: ") + e.what());
    }
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  }
  return rgb;
}

}  // namespace probeless::drivers

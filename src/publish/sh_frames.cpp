// Axis changes between the published frames; the derivation of the SH
// coefficient map is in publish.hpp.
#include "probeless/publish.hpp"

#include <cmath>

namespace probeless::publish {

const char* to_string(VectorFrame frame) {
  switch (frame) {
    case VectorFrame::Enu:
      return "enu";
    case VectorFrame::Yup:
      return "yup";
    case VectorFrame::Camera:
      return "camera";
  }
  return "enu";
}

std::optional<VectorFrame> parse_vector_frame(std::string_view name) {
  if (name == "enu") return VectorFrame::Enu;
  if (name == "yup") return VectorFrame::Yup;
  if (name == "camera") return VectorFrame::Camera;
  return std::nullopt;
}

cv::Vec3d enu_to_yup(const cv::Vec3d& enu) { return {enu[0], enu[2], -enu[1]}; }

std::array<float, 27> sh_enu_to_yup(const std::array<float, 27>& c) {
  // Coefficient k of channel ch lives at 3*k + ch.
  const double half_sqrt3 = std::sqrt(3.0) / 2.0;
  std::array<float, 27> out{};
  for (int ch = 0; ch < 3; ++ch) {
    auto in = [&](int k) { return static_cast<double>(c[3 * k + ch]); };
    auto set = [&](int k, double v) { out[3 * k + ch] = static_cast<float>(v); };
    set(0, in(0));
    set(1, in(2));   // (1,-1) ~ y'  <- z = y'
    set(2, -in(1));  // (1, 0) ~ z'  <- y = -z'
    set(3, in(3));   // (1, 1) ~ x'  <- x = x'
    set(4, in(7));   // (2,-2) ~ x'y' <- xz = x'y'
    set(5, -in(5));  // (2,-1) ~ y'z' <- yz = -y'z'
    set(6, -0.5 * in(6) - half_sqrt3 * in(8));
    set(7, -in(4));  // (2, 1) ~ x'z' <- xy = -x'z'
    set(8, -half_sqrt3 * in(6) + 0.5 * in(8));
  }
  return out;
}

}  // namespace probeless::publish

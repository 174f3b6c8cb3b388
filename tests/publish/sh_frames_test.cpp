// The yup SH must describe the same radiance function as the ENU SH: evaluate
// both at the same physical directions (expressed in each frame).
#include "probeless/publish.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace probeless {
namespace {

// The basis as documented in publish.hpp / sh.hpp, written out independently.
std::array<double, 9> basis(const cv::Vec3d& d) {
  const double x = d[0], y = d[1], z = d[2];
  return {0.282095,
          0.488603 * y,
          0.488603 * z,
          0.488603 * x,
          1.092548 * x * y,
          1.092548 * y * z,
          0.315392 * (3 * z * z - 1),
          1.092548 * x * z,
          0.546274 * (x * x - y * y)};
}

double evaluate(const std::array<float, 27>& sh, int channel, const cv::Vec3d& d) {
  const auto y = basis(d);
  double v = 0;
  for (int k = 0; k < 9; ++k) v += sh[3 * k + channel] * y[k];
  return v;
}

TEST(EnuToYup, AxesMapAsDocumented) {
  EXPECT_EQ(publish::enu_to_yup({1, 0, 0}), cv::Vec3d(1, 0, 0));   // East stays x
  EXPECT_EQ(publish::enu_to_yup({0, 0, 1}), cv::Vec3d(0, 1, 0));   // Up becomes y
  EXPECT_EQ(publish::enu_to_yup({0, 1, 0}), cv::Vec3d(0, 0, -1));  // North is -z
}

TEST(ShEnuToYup, SameRadianceAtRotatedDirections) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<float, 27> sh{};
    for (auto& c : sh) c = static_cast<float>(n(rng));
    const auto yup = publish::sh_enu_to_yup(sh);
    for (int k = 0; k < 50; ++k) {
      cv::Vec3d d(n(rng), n(rng), n(rng));
      d /= cv::norm(d);
      for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(evaluate(sh, ch, d), evaluate(yup, ch, publish::enu_to_yup(d)), 1e-4);
    }
  }
}

TEST(ShEnuToYup, EachBandIsRotatedSeparately) {
  // A pure l=1 "up" lobe in ENU (coefficient (1,0)) is the (1,-1) "y" lobe in yup.
  std::array<float, 27> sh{};
  sh[3 * 2 + 1] = 1;  // green, (1,0)
  const auto yup = publish::sh_enu_to_yup(sh);
  for (int i = 0; i < 27; ++i) EXPECT_FLOAT_EQ(yup[i], i == 3 * 1 + 1 ? 1.f : 0.f) << i;
  // Band energy is preserved (a rotation is orthogonal within each band).
  std::array<float, 27> l2{};
  l2[3 * 6] = 2;
  l2[3 * 8] = -1;
  const auto r = publish::sh_enu_to_yup(l2);
  EXPECT_NEAR(r[3 * 6] * r[3 * 6] + r[3 * 8] * r[3 * 8], 5.0, 1e-5);
}

}  // namespace
}  // namespace probeless

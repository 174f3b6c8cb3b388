// L2 spherical harmonics: basis, rotation, analytic projection of sun + sky.
#include "probeless/sh.hpp"

#include <cmath>
#include <numbers>

namespace probeless {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kY00 = 0.282095, kY1 = 0.488603, kY2 = 1.092548, kY20 = 0.315392, kY22 = 0.546274;

// Directions that span both bands (any set whose basis matrix has full column rank).
const std::array<cv::Vec3d, 12>& probe_directions() {
  static const std::array<cv::Vec3d, 12> dirs = [] {
    std::array<cv::Vec3d, 12> d{};
    for (int i = 0; i < 12; ++i) {
      // A spherical Fibonacci set: well spread, deterministic.
      const double z = 1.0 - (2.0 * i + 1.0) / 12.0;
      const double r = std::sqrt(1.0 - z * z);
      const double phi = i * kPi * (3.0 - std::sqrt(5.0));
      d[i] = cv::Vec3d(r * std::cos(phi), r * std::sin(phi), z);
    }
    return d;
  }();
  return dirs;
}

// M with Y_band(R d) = M Y_band(d) for band coefficients [first, first + n).
cv::Mat band_rotation(const cv::Matx33d& R, int first, int n) {
  const auto& dirs = probe_directions();
  cv::Mat A(static_cast<int>(dirs.size()), n, CV_64F), B(static_cast<int>(dirs.size()), n, CV_64F);
  for (int j = 0; j < static_cast<int>(dirs.size()); ++j) {
    const auto ya = sh_basis(dirs[j]);
    const auto yb = sh_basis(R * dirs[j]);
    for (int m = 0; m < n; ++m) {
      A.at<double>(j, m) = ya[first + m];
      B.at<double>(j, m) = yb[first + m];
    }
  }
  cv::Mat Mt;
  cv::solve(A, B, Mt, cv::DECOMP_SVD);  // A M^T = B, exact for a true rotation
  return Mt.t();
}

}  // namespace

std::array<double, 9> sh_basis(const cv::Vec3d& d) {
  const double x = d[0], y = d[1], z = d[2];
  return {kY00,
          kY1 * y,
          kY1 * z,
          kY1 * x,
          kY2 * x * y,
          kY2 * y * z,
          kY20 * (3 * z * z - 1),
          kY2 * x * z,
          kY22 * (x * x - y * y)};
}

cv::Matx33d yup_from_enu() {
  // x' = E, y' = U, z' = -N.
  return cv::Matx33d(1, 0, 0,  //
                     0, 0, 1,  //
                     0, -1, 0);
}

ShCoefficients rotate_sh(const ShCoefficients& sh, const cv::Matx33d& R) {
  ShCoefficients out{};
  for (int c = 0; c < 3; ++c) out[c] = sh[c];  // band 0 is invariant
  for (const auto& [first, n] : {std::pair{1, 3}, std::pair{4, 5}}) {
    const cv::Mat M = band_rotation(R, first, n);
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < n; ++i) {
        double v = 0;
        for (int m = 0; m < n; ++m) v += M.at<double>(i, m) * sh[3 * (first + m) + c];
        out[3 * (first + i) + c] = v;
      }
  }
  return out;
}

Rgb environment_radiance(const ShEnvironment& env, const cv::Vec3d& d) {
  Rgb L{};
  for (int c = 0; c < 3; ++c) {
    if (d[2] > 0) {
      const double L0 = env.sky_irradiance[c] / kPi;
      L[c] = L0 * (1.0 + env.sky_gradient * (d[2] - 2.0 / 3.0));
    } else {
      L[c] = env.ground_radiance[c];
    }
  }
  return L;
}

ShCoefficients project_environment_enu(const ShEnvironment& env) {
  // Upper-hemisphere integrals of Y_i and of z * Y_i (all others vanish by the
  // azimuthal symmetry of the sky): int Y00 = 2 pi Y00, int Y10 = pi Y1,
  // int Y20 = 0; int z Y00 = pi Y00, int z Y10 = (2 pi / 3) Y1, int z Y20 = (pi / 2) Y20.
  // The lower hemisphere (ground) mirrors them with int Y10 = -pi Y1.
  ShCoefficients sh{};
  for (int c = 0; c < 3; ++c) {
    const double L0 = env.sky_irradiance[c] / kPi;
    const double g = env.sky_gradient;
    const double a = L0 * (1.0 - 2.0 * g / 3.0);  // L = a + b z above the horizon
    const double b = L0 * g;
    const double Lg = env.ground_radiance[c];
    sh[0 + c] += a * 2 * kPi * kY00 + b * kPi * kY00 + Lg * 2 * kPi * kY00;
    sh[3 * 2 + c] += a * kPi * kY1 + b * (2 * kPi / 3) * kY1 - Lg * kPi * kY1;
    sh[3 * 6 + c] += b * (kPi / 2) * kY20;
  }
  cv::Vec3d s = env.sun_enu;
  const double norm = cv::norm(s);
  if (norm > 0 && std::isfinite(norm) && s[2] / norm > 0) {
    s /= norm;
    const auto y = sh_basis(s);
    for (int i = 0; i < 9; ++i)
      for (int c = 0; c < 3; ++c) sh[3 * i + c] += env.sun_irradiance[c] * y[i];
  }
  return sh;
}

std::array<float, 27> to_float(const ShCoefficients& sh) {
  std::array<float, 27> out{};
  for (int i = 0; i < 27; ++i) out[i] = std::isfinite(sh[i]) ? static_cast<float>(sh[i]) : 0.0f;
  return out;
}

}  // namespace probeless

#include "synth/sky_sampling.hpp"

#include <cmath>
#include <random>

namespace probeless::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::uint64_t hash3(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t x = a * 0x9e3779b97f4a7c15ULL ^ (b + 0x632be59bd9b4e019ULL) * 0xbf58476d1ce4e5b9ULL ^ c;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

HemispherePatterns::HemispherePatterns(int samples, int patterns, std::uint64_t seed)
    : patterns_(std::max(1, patterns)), seed_(seed) {
  const int m =
      std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(std::max(1, samples))))));
  samples_ = m * m;
  dirs_.resize(static_cast<std::size_t>(samples_) * patterns_);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int p = 0; p < patterns_; ++p)
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        // Malley: uniform on the disc (r^2 = u1) lifted to the hemisphere gives
        // density cos(theta)/pi.
        const double u1 = (i + u01(rng)) / m, u2 = (j + u01(rng)) / m;
        const double r = std::sqrt(u1), phi = 2 * kPi * u2;
        dirs_[static_cast<std::size_t>(p) * samples_ + i * m + j] = {r * std::cos(phi), r * std::sin(phi),
                                                                     std::sqrt(std::max(0.0, 1 - u1))};
      }
}

const cv::Vec3d* HemispherePatterns::pattern_for(int x, int y, int view) const {
  const auto h = hash3(static_cast<std::uint64_t>(x), static_cast<std::uint64_t>(y) * 2 + view, seed_);
  return &dirs_[static_cast<std::size_t>(h % static_cast<std::uint64_t>(patterns_)) * samples_];
}

void tangent_frame(const cv::Vec3d& n, cv::Vec3d& t, cv::Vec3d& b) {
  const double sign = std::copysign(1.0, n[2]);
  const double a = -1.0 / (sign + n[2]);
  const double c = n[0] * n[1] * a;
  t = {1.0 + sign * n[0] * n[0] * a, sign * c, -sign * n[0]};
  b = {c, sign + n[1] * n[1] * a, -n[1]};
}

}  // namespace probeless::synth

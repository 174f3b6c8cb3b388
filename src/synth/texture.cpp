#include "synth/texture.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::synth {

namespace {

std::uint64_t mix(std::uint64_t x) {
  // splitmix64 finaliser: a cheap, well-distributed integer hash.
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double lattice(std::int64_t i, std::int64_t j, std::int64_t k, std::uint64_t seed) {
  std::uint64_t h = mix(seed ^ mix(static_cast<std::uint64_t>(i) ^
                                   mix(static_cast<std::uint64_t>(j) ^ mix(static_cast<std::uint64_t>(k)))));
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

double smooth(double t) { return t * t * (3 - 2 * t); }

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

cv::Vec3d scaled(const cv::Vec3d& tint, double v) { return tint * v; }

}  // namespace

double value_noise(const cv::Vec3d& p, std::uint64_t seed) {
  const double fx = std::floor(p[0]), fy = std::floor(p[1]), fz = std::floor(p[2]);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy),
             k = static_cast<std::int64_t>(fz);
  const double u = smooth(p[0] - fx), v = smooth(p[1] - fy), w = smooth(p[2] - fz);
  double acc = 0;
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const double weight = (di ? u : 1 - u) * (dj ? v : 1 - v) * (dk ? w : 1 - w);
        acc += weight * lattice(i + di, j + dj, k + dk, seed);
      }
  return acc;
}

double band_limited_noise(const cv::Vec3d& p, double finest_m, int octaves, double footprint_m,
                          std::uint64_t seed) {
  double acc = 0, norm = 0, cell = finest_m, amp = 1;
  for (int o = 0; o < octaves; ++o, cell *= 2, amp *= 0.6) {
    // Full weight from 3 footprints per cell, none below 1.5.
    const double fade = clamp01((cell / std::max(footprint_m, 1e-9) - 1.5) / 1.5);
    acc += amp * fade * value_noise(p * (1.0 / cell), seed + static_cast<std::uint64_t>(o) * 7919);
    norm += amp;
  }
  return norm > 0 ? acc / norm * 1.6 : 0.0;  // 1.6: the sum rarely reaches its bound
}

cv::Vec3d surface_albedo(const SurfaceHit& hit, double footprint_m, std::uint64_t seed) {
  const cv::Vec3d& q = hit.local;
  switch (hit.material) {
    case Material::Asphalt: {
      const double n = band_limited_noise(q, 0.012, 6, footprint_m, seed ^ 0xa5);
      const double v = std::clamp(0.15 + 0.07 * n, 0.06, 0.30);
      return scaled({1.0, 0.98, 0.95}, v);
    }
    case Material::Brick: {
      // Running bond in the wall's local x (along the wall) and z (up); the
      // faces across the wall use local y so the pattern wraps round.
      const double along = q[0] + q[1];
      const double bw = 0.225, bh = 0.075, mortar = 0.012;
      const double row = std::floor(q[2] / bh);
      const double shift = std::fmod(row, 2.0) * 0.5 * bw;
      const double col = std::floor((along + shift) / bw);
      const double du = along + shift - col * bw, dv = q[2] - row * bh;
      const double fine = band_limited_noise(q, 0.01, 4, footprint_m, seed ^ 0xb1);
      const bool is_mortar = (du < mortar || dv < mortar) && footprint_m < 2 * mortar;
      if (is_mortar) return scaled({0.52, 0.50, 0.46}, 1.0 + 0.15 * fine);
      const double brick = lattice(static_cast<std::int64_t>(col), static_cast<std::int64_t>(row), 3, seed);
      const cv::Vec3d tint{0.46 + 0.08 * brick, 0.20 + 0.04 * brick, 0.13 + 0.02 * brick};
      return tint * (1.0 + 0.25 * fine);
    }
    case Material::Wood: {
      const double grain = band_limited_noise(cv::Vec3d(q[0] * 0.15, q[1] * 0.15, q[2] * 4), 0.01, 4,
                                              footprint_m, seed ^ 0xc3);
      const double fine = band_limited_noise(q, 0.01, 4, footprint_m, seed ^ 0xc4);
      return scaled({0.50, 0.36, 0.22}, 1.0 + 0.2 * grain + 0.15 * fine);
    }
    case Material::Cloth: {
      const double n = band_limited_noise(q, 0.015, 4, footprint_m, seed ^ 0xd5);
      return scaled({0.12, 0.15, 0.32}, 1.0 + 0.3 * n);
    }
    case Material::Skin: {
      const double n = band_limited_noise(q, 0.01, 3, footprint_m, seed ^ 0xe6);
      return scaled({0.55, 0.38, 0.30}, 1.0 + 0.1 * n);
    }
  }
  return {0.2, 0.2, 0.2};
}

}  // namespace probeless::synth

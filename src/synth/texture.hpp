// Procedural Lambertian albedo: fine, coloured texture so that stereo matching
// has something to lock on, band-limited to the pixel footprint so distant
// surfaces do not alias into view-dependent noise. Albedos stay in 0.05..0.65.
#pragma once

#include "synth/scene.hpp"

#include <cstdint>

namespace probeless::synth {

// Smooth value noise in [-1, 1] on a lattice of cell size 1 (3-D), seeded.
double value_noise(const cv::Vec3d& p, std::uint64_t seed);

// Sum of noise octaves with cell sizes from `finest_m` doubling `octaves`
// times, weights halving; octaves finer than ~2 footprints fade out. In [-1, 1].
double band_limited_noise(const cv::Vec3d& p, double finest_m, int octaves, double footprint_m,
                          std::uint64_t seed);

// Albedo (RGB, linear) at a surface hit; footprint_m = size of one pixel on
// the surface. Wet patches are applied by the caller.
cv::Vec3d surface_albedo(const SurfaceHit& hit, double footprint_m, std::uint64_t seed);

}  // namespace probeless::synth

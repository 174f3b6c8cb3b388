// Order-2 (L2, 9 coefficients) real spherical harmonics of an environment's
// radiance, as WebXR's XRLightProbe and three.js's SphericalHarmonics3 use them.
//
// Layout: 27 floats, RGB interleaved, coefficient order
//   [C00, C1-1, C10, C11, C2-2, C2-1, C20, C21, C22]
// i.e. sh[3 * i + c] is coefficient i of channel c. Basis (no Condon-Shortley
// phase), for a unit direction (x, y, z) in the named frame:
//   Y00 = 0.282095, Y1-1 = 0.488603 y, Y10 = 0.488603 z, Y11 = 0.488603 x,
//   Y2-2 = 1.092548 xy, Y2-1 = 1.092548 yz, Y20 = 0.315392 (3z^2 - 1),
//   Y21 = 1.092548 xz, Y22 = 0.546274 (x^2 - y^2).
// Coefficients are C_i = integral over the sphere of L(d) Y_i(d) d(omega), so a
// renderer evaluating irradiance applies the cosine-lobe factors itself.
//
// Frames: ENU (x = East, y = North, z = Up), and y-up as WebXR, three.js and
// glTF expect: x = East, y = Up, z = South (= -North).
#pragma once

#include "probeless/illumination.hpp"

#include <opencv2/core.hpp>

#include <array>

namespace probeless {

using ShCoefficients = std::array<double, 27>;

// The 9 basis functions at a unit direction (in the frame the direction is in).
std::array<double, 9> sh_basis(const cv::Vec3d& d);

// Rotation taking ENU directions to the y-up frame: (E, N, U) -> (E, U, -N).
cv::Matx33d yup_from_enu();

// Coefficients of the same environment seen in a rotated frame: if f'(R d) =
// f(d), returns the coefficients of f' (R = new_frame_from_old, a rotation).
ShCoefficients rotate_sh(const ShCoefficients& sh, const cv::Matx33d& R);

// The estimated environment, in ENU:
// - the sun, a delta of irradiance sun_irradiance (E_sun_perp) towards sun_enu,
//   coefficient E_sun_perp * Y_i(s) (only when sun_enu is above the horizon);
// - the sky above the horizon, L(d) = L0 (1 + g (d_z - 2/3)), L0 = sky_irradiance / pi
//   (g = 0: uniform), projected analytically over the upper hemisphere;
// - the ground below the horizon, uniform radiance ground_radiance (0 = black).
struct ShEnvironment {
  Rgb sun_irradiance{};
  cv::Vec3d sun_enu{0, 0, 1};
  Rgb sky_irradiance{};
  double sky_gradient = 0;
  Rgb ground_radiance{};
};

// Radiance of the environment's sky and ground (not the sun) in direction d (ENU).
Rgb environment_radiance(const ShEnvironment& env, const cv::Vec3d& d_enu);
// Projection in the ENU frame.
ShCoefficients project_environment_enu(const ShEnvironment& env);
// Conversion to the 27 floats of the published layout.
std::array<float, 27> to_float(const ShCoefficients& sh);

}  // namespace probeless

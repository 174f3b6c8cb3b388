// Internal: the radiance the moving object sends towards its own shadow, for
// the gather of the shadowed frame.
#pragma once

#include "probeless/illumination.hpp"
#include "probeless/rig.hpp"

#include <opencv2/core.hpp>

namespace probeless {

// The light the moving object was last seen under: the previous estimate's
// k = E_sun_perp / E_sky_up per channel, the sun's world direction and the
// ground's albedo (for the bounce the object gets from below). active is false
// without a sun: the object's image radiance then holds as it is.
struct OccluderLight {
  bool active = false;
  cv::Vec3d sun_enu{0, 0, 1};  // unit, towards the sun
  Rgb k{};                     // E_sun_perp / E_sky_up
  Rgb ground_albedo{};
};

// The previous estimate's light, inactive unless it had a sun (a finite,
// positive k in every channel) and a finite ground albedo.
OccluderLight occluder_light_of(const Illumination& last, const cv::Vec3d& sun_enu);

// A shadow lies on the side of its occluder away from the sun, so a gather ray
// from it that meets the occluder meets the occluder's unsunlit side, whereas
// the camera may see its sunlit side. A Lambertian occluder pixel of albedo
// rho_o with world normal n shows
//   P = rho_o / pi * S (V + b + k max(0, n.s)),
// V = (1 + n_z) / 2 its open sky (the object stands in the open), and
// b = rho_g (1 + k max(0, s_z)) (1 - n_z) / 2 the bounce from open ground of
// albedo rho_g under the same light, both in units of S = E_sky_up; its side
// away from the sun sends rho_o / pi * S (V + b). So each channel of the
// object's pixels is scaled by (V + b) / (V + b + k max(0, n.s)), which needs
// neither rho_o nor the level S. A pixel without a normal is taken for a
// vertical surface facing the camera (a seen surface faces the viewer).
// Returns a copy of linear_rgb (CV_32FC3) with that done where object > 0
// (CV_32FC1 of its size, e.g. moving_object_extent); linear_rgb itself (the
// lit frame of later gathers) is left as it is. Inactive: a shallow copy.
// `buffer` (may be null): the copy is made in it, which keeps its memory
// when it already has linear_rgb's size and type; the result shares it.
cv::Mat unsunlit_radiance(const cv::Mat& linear_rgb, const cv::Mat& normals_world, const cv::Mat& object,
                          const CameraIntrinsics& camera, const Pose& pose, const OccluderLight& light,
                          cv::Mat* buffer = nullptr);

// The factor (V + b) / (V + b + k max(0, n.s)) of one channel (above), n a
// unit world normal.
double unsunlit_fraction(const cv::Vec3d& n, const cv::Vec3d& sun_enu, double k, double ground_albedo);

}  // namespace probeless

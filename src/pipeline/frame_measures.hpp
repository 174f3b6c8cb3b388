// Internal: what the pipeline measures on a frame before the stages use it.
#pragma once

#include "probeless/estimate.hpp"
#include "probeless/frame.hpp"
#include "probeless/response.hpp"
#include "probeless/rig.hpp"

#include <string>

namespace probeless {

// Checks what the stages downstream rely on; returns "" when the frame is usable.
std::string check_frame(const Frame& f, const Rig& rig);

// Median luminance of usable linear pixels (subsampled): the exposure level the
// published irradiance follows, and the frame's median colour.
ExposureInput exposure_of(const LinearImage& img);

// Mean linear colour of the usable pixels whose world normal is within 30 deg
// of up (subsampled): the visible ground, whose upwelling light the SH carry
// below the horizon. NaN when no such pixel is in view.
cv::Vec3d ground_mean_of(const LinearImage& img, const cv::Mat& normals_world);

}  // namespace probeless

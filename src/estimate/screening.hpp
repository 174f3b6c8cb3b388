// Step 1 of the estimator's frame: which of the frame's shadow samples are
// usable evidence, and why the others are not.
#pragma once

#include "sample_model.hpp"

#include <vector>

namespace probeless::estimate_detail {

// Screens a stride of at most config.max_votes of `in` into `usable` (cleared
// first), in input order; every input sample is counted in `total`, each
// screened one by its reason, and `used` is usable's size.
ScreenCounts screen_samples(const std::vector<ShadowSample>& in, const cv::Vec3d& sun_enu,
                            double exposure_level, const EstimatorConfig& config,
                            std::vector<Sample>& usable);

}  // namespace probeless::estimate_detail

// Step 7b of a frame's estimate: the frame's log k through the temporal
// filter (ratio_filter.hpp), and the published sigma of log k: the filter's
// plus the systematic terms that no number of frames averages away (the sky
// model's choice, G's correction, V_sky's shared error).
#pragma once

#include "frame_context.hpp"
#include "ratio_filter.hpp"

#include <array>
#include <string>

namespace probeless::estimate_detail {

// Replaces best.params.log_k by the filtered one (when cfg.filter_ratio) and
// returns the published 1-sigma of log k per channel; notes a followed change in `why`.
std::array<double, 3> filter_ratio(const FrameContext& ctx, RatioFilter& filter, FitResult& best,
                                   const std::array<double, 3>& systematic_var, std::string& why);

}  // namespace probeless::estimate_detail

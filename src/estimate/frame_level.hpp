// Step 8 of a frame's estimate: the level S per channel of the chosen fit --
// the lines' (free level) or the albedo prior's over the inliers. Its inputs
// are the frame's context (ctx.exposure carries the frame's exposure, for a
// level that would use camera metadata) and the chosen attempt and sky fit.
#pragma once

#include "attempt.hpp"
#include "sky_fit.hpp"

#include <array>
#include <string>

namespace probeless::estimate_detail {

// S per channel, relative to the exposure level; false when it is not
// positive and finite. Appends where the level came from to `why`.
bool level_of(const FrameContext& ctx, const Attempt& chosen, const SkyFit& sky, std::array<double, 3>& S,
              std::string& why);

}  // namespace probeless::estimate_detail

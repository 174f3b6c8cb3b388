#include "screening.hpp"

namespace probeless::estimate_detail {

ScreenCounts screen_samples(const std::vector<ShadowSample>& in, const cv::Vec3d& sun_enu,
                            double exposure_level, const EstimatorConfig& config,
                            std::vector<Sample>& usable) {
  ScreenCounts counts;
  usable.clear();
  const std::size_t n_in = in.size();
  // A fractional step keeps the stride even over the whole frame (not only
  // its first max_votes samples).
  const double step =
      n_in > static_cast<std::size_t>(config.max_votes) ? static_cast<double>(n_in) / config.max_votes : 1.0;
  double next = 0;
  for (std::size_t i = 0; i < n_in; ++i) {
    ++counts.total;
    if (static_cast<double>(i) < next) continue;
    next += step;
    // Prepared in place; a rejected sample is taken off again.
    const Reject r = prepare_sample(in[i], sun_enu, exposure_level, config, usable.emplace_back());
    if (r != Reject::None) usable.pop_back();
    counts.count(r);
  }
  counts.used = static_cast<std::int64_t>(usable.size());
  return counts;
}

}  // namespace probeless::estimate_detail

#include "pipeline/sample_builder.hpp"

#include <cmath>

namespace probeless {

namespace {

std::vector<HemisphereSample> gather(const std::vector<cv::Point>& pixels, const GatherMaps& maps,
                                     const VskyConfig& config) {
  // The fill colour of unseen ground belongs to the frame: computed once per gather.
  const cv::Vec3f fill = mean_upward_rgb(maps.normals_world, maps.linear_rgb);
  return gather_hemisphere(pixels, maps.depth, maps.normals_world, maps.linear_rgb, maps.camera, maps.pose,
                           config, fill);
}

}  // namespace

std::vector<ShadowSample> build_samples(const ShadowFrameResult& shadows, const cv::Mat& normals_world,
                                        const GatherMaps& now, const GatherMaps* lit,
                                        const SampleBuilderConfig& config) {
  std::vector<ShadowSample> samples;
  const auto& obs = shadows.observations;
  if (obs.empty() || normals_world.empty()) return samples;
  const std::size_t limit = static_cast<std::size_t>(std::max(1, config.max_samples));
  const double stride =
      obs.size() > limit ? static_cast<double>(obs.size()) / static_cast<double>(limit) : 1.0;

  std::vector<const ShadowObservation*> chosen;
  for (double i = 0; i < static_cast<double>(obs.size()) && chosen.size() < limit; i += stride) {
    const ShadowObservation& o = obs[static_cast<std::size_t>(i)];
    if (o.x < 0 || o.y < 0 || o.x >= normals_world.cols || o.y >= normals_world.rows) continue;
    const cv::Vec3f n = normals_world.at<cv::Vec3f>(o.y, o.x);
    if (!std::isfinite(n[0]) || !std::isfinite(n[1]) || !std::isfinite(n[2])) continue;
    chosen.push_back(&o);
  }
  if (chosen.empty()) return samples;

  std::vector<cv::Point> px_now, px_lit;
  px_now.reserve(chosen.size());
  for (const auto* o : chosen) px_now.push_back(now.to_map(o->x, o->y));
  const auto g_now = gather(px_now, now, config.gather);
  std::vector<HemisphereSample> g_lit;
  if (lit) {
    for (const auto* o : chosen) px_lit.push_back(lit->to_map(o->x, o->y));
    g_lit = gather(px_lit, *lit, config.gather);
  }

  samples.reserve(chosen.size());
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const ShadowObservation& o = *chosen[i];
    const HemisphereSample& hs = g_now[i];
    const HemisphereSample& hl = lit ? g_lit[i] : g_now[i];
    ShadowSample s;
    s.x = o.x;
    s.y = o.y;
    s.lit = o.lit;
    s.shadow = o.shadow;
    s.normal_world = normals_world.at<cv::Vec3f>(o.y, o.x);
    s.vsky_shadowed = hs.vsky;
    s.vsky_lit = hl.vsky;
    s.sky_moment_shadowed = hs.sky_moment;
    s.sky_moment_lit = hl.sky_moment;
    if (config.indirect) {
      s.indirect_shadowed = hs.indirect;
      s.indirect_lit = hl.indirect;
    }
    samples.push_back(s);
  }
  return samples;
}

}  // namespace probeless

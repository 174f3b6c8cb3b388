#include "pipeline/sample_builder.hpp"

#include <algorithm>
#include <cmath>

namespace probeless {

namespace {

// The map pixels, each once, and for each of `pixels` its place among them:
// the maps are coarser than the image (gather_scale 0.5: four image pixels a
// map pixel) and a shadow's observations lie side by side, so most samples
// share their map pixel with another, whose gather gives the same values.
std::vector<cv::Point> distinct(const std::vector<cv::Point>& pixels, std::vector<std::size_t>& place) {
  std::vector<std::size_t> order(pixels.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto before = [&](std::size_t a, std::size_t b) {
    const cv::Point &p = pixels[a], &q = pixels[b];
    return p.y != q.y ? p.y < q.y : p.x < q.x;
  };
  std::sort(order.begin(), order.end(), before);
  std::vector<cv::Point> unique;
  place.assign(pixels.size(), 0);
  for (const std::size_t i : order) {
    if (unique.empty() || unique.back() != pixels[i]) unique.push_back(pixels[i]);
    place[i] = unique.size() - 1;
  }
  return unique;
}

std::vector<HemisphereSample> gather(const std::vector<cv::Point>& pixels, const GatherMaps& maps,
                                     const VskyConfig& config) {
  std::vector<std::size_t> place;
  const std::vector<cv::Point> unique = distinct(pixels, place);
  // The fill colour of unseen ground belongs to the frame: computed once per maps.
  const std::vector<HemisphereSample> once =
      gather_hemisphere(unique, maps.depth, maps.normals_world, maps.linear_rgb, maps.camera, maps.pose,
                        config, maps.fill_rgb());
  std::vector<HemisphereSample> out;
  out.reserve(pixels.size());
  for (const std::size_t k : place) out.push_back(once[k]);
  return out;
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

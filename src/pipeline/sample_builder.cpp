#include "pipeline/sample_builder.hpp"

#include "pipeline/occluder_radiance.hpp"

#include "probeless/error.hpp"

#include <opencv2/imgproc.hpp>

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
                                     const VskyConfig& config, const cv::Mat& occluder = cv::Mat(),
                                     const cv::Mat& rgb = cv::Mat()) {
  std::vector<std::size_t> place;
  const std::vector<cv::Point> unique = distinct(pixels, place);
  // The fill colour of unseen ground belongs to the frame: computed once per maps.
  const std::vector<HemisphereSample> once =
      gather_hemisphere(unique, maps.depth, maps.normals_world, rgb.empty() ? maps.linear_rgb : rgb,
                        maps.camera, maps.pose, config, maps.fill_rgb(), occluder);
  std::vector<HemisphereSample> out;
  out.reserve(pixels.size());
  for (const std::size_t k : place) out.push_back(once[k]);
  return out;
}

// One row's run [a, b) of object pixels: the section of a round body. `z`
// is scratch space for the run's depths, kept by the caller across runs.
void round_section(const cv::Mat& depth, int y, int a, int b, double fx, float* out, std::vector<float>& z) {
  z.clear();
  for (int x = a; x < b; ++x)
    if (const float d = depth.ptr<float>(y)[x]; std::isfinite(d) && d > 0) z.push_back(d);
  if (z.empty()) return;
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  const double px_m = z[z.size() / 2] / fx;  // one pixel's width at the run's depth
  const double r = 0.5 * (b - a) * px_m;
  for (int x = a; x < b; ++x) {
    const double off = (x + 0.5 - 0.5 * (a + b)) * px_m;
    out[x] = static_cast<float>(2.0 * std::sqrt(std::max(0.0, r * r - off * off)));
  }
}

}  // namespace

cv::Mat moving_object_extent(const cv::Mat& moving, const GatherMaps& now, const GatherMaps* lit,
                             float spill_px, float nearer_rel) {
  cv::Mat out, mask;
  moving_object_extent(moving, now, lit, spill_px, nearer_rel, out, mask);
  return out;
}

const cv::Mat& moving_object_extent(const cv::Mat& moving, const GatherMaps& now, const GatherMaps* lit,
                                    float spill_px, float nearer_rel, cv::Mat& out, cv::Mat& mask) {
  out.create(now.depth.size(), CV_32F);
  out.setTo(0);
  if (moving.empty() || now.depth.empty()) return out;
  if (moving.type() != CV_8UC1)
    throw InputError("moving_object_extent", 0, "the moving mask must be CV_8UC1");
  const float nearer = 1.0f - nearer_rel;
  const int shrink = std::max(0, static_cast<int>(std::lround(spill_px * now.scale)));  // map pixels
  cv::resize(moving, mask, now.depth.size(), 0, 0, cv::INTER_NEAREST);
  const double fx = now.camera.fx;
  std::vector<float> run_depths;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const float* dn = now.depth.ptr<float>(y);
    const float* dl = lit && lit->depth.size() == now.depth.size() ? lit->depth.ptr<float>(y) : nullptr;
    // The object where it is now: nearer than the lit frame saw the same pixel
    // (or no lit depth to tell), by the static depth model's tolerance.
    auto on_object = [&](int x) {
      if (!m[x] || !(dn[x] > 0)) return false;
      return !dl || !std::isfinite(dl[x]) || dn[x] < nearer * dl[x];
    };
    for (int x = 0; x < mask.cols;) {
      if (!on_object(x)) {
        ++x;
        continue;
      }
      int b = x;
      while (b < mask.cols && on_object(b)) ++b;
      if (b - x > 2 * shrink)
        round_section(now.depth, y, x + shrink, b - shrink, fx, out.ptr<float>(y), run_depths);
      x = b;
    }
  }
  return out;
}

std::vector<ShadowSample> build_samples(const ShadowFrameResult& shadows, const cv::Mat& normals_world,
                                        const GatherMaps& now, const GatherMaps* lit,
                                        const SampleBuilderConfig& config, const OccluderLight& light,
                                        SampleScratch* scratch) {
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
  SampleScratch own;
  SampleScratch& buf = scratch != nullptr ? *scratch : own;
  const cv::Mat extent = shadows.moving.empty()
                             ? cv::Mat()
                             : moving_object_extent(shadows.moving, now, lit, config.moving_spill_px,
                                                    config.object_nearer_rel, buf.extent, buf.mask);
  // What the moving object sends towards its shadow: its unsunlit side. On
  // all of the object's pixels, its stereo spill included: a ray stopped
  // there is stopped by the object as the march sees it, and the spill's own
  // colour is the sunlit background's.
  const bool unsunlit = config.indirect && config.occluder_unsunlit && !extent.empty();
  const cv::Mat object = unsunlit ? moving_object_extent(shadows.moving, now, lit, 0,
                                                         config.object_nearer_rel, buf.object, buf.mask)
                                  : cv::Mat();
  const cv::Mat rgb_now = unsunlit ? unsunlit_radiance(now.linear_rgb, now.normals_world, object, now.camera,
                                                       now.pose, light, &buf.unsunlit)
                                   : cv::Mat();
  const auto g_now = gather(px_now, now, config.gather, extent, rgb_now);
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
    s.hidden_sky = hs.occluder_sky;
    if (config.indirect) {
      s.indirect_shadowed = hs.indirect;
      s.indirect_lit = hl.indirect;
    }
    samples.push_back(s);
  }
  return samples;
}

}  // namespace probeless

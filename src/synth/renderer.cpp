#include "synth/renderer.hpp"

#include "synth/texture.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace probeless::synth {

namespace {

constexpr double kOffset = 1e-6;  // along the normal, so secondary rays leave the surface
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Vec3f albedo_at(const SurfaceHit& hit, const Ray& ray, double fx, const RenderOptions& options) {
  if (options.white_surfaces) return {1, 1, 1};
  const double cos_i = std::max(std::abs(ray.d.dot(hit.normal)), 0.05);
  const double footprint = hit.t / fx / std::sqrt(cos_i);
  return cv::Vec3f(surface_albedo(hit, footprint, options.seed));
}

int wet_patch_at(const Scene& scene, const SurfaceHit& hit) {
  if (hit.id != kIdGround) return -1;
  for (std::size_t j = 0; j < scene.wet.size(); ++j) {
    const cv::Vec3d d = hit.point - scene.wet[j].centre;
    if (d[0] * d[0] + d[1] * d[1] <= scene.wet[j].radius_m * scene.wet[j].radius_m)
      return static_cast<int>(j);
  }
  return -1;
}

bool sun_free(const Scene& scene, const PlacedWalker* walker, const cv::Vec3d& p, const cv::Vec3d& n,
              const Lighting& light) {
  if (!light.sun_present || n.dot(light.sun_direction) <= 0) return false;
  const Ray r{p + n * kOffset, light.sun_direction};
  if (static_blocks(scene, r)) return false;
  return !(walker && walker_blocks(*walker, r));
}

// The walker's share of the sky at p: directions above the horizon that hit
// the walker and no static object, plain and weighted by the sky's shape.
// Culled by the walker's bounding cone.
struct HiddenSky {
  double plain = 0, weighted = 0;
};

HiddenSky sky_hidden_by_walker(const Scene& scene, const PlacedWalker& walker, const cv::Vec3d& p,
                               const cv::Vec3d& n, const cv::Vec3d* dirs, int count, const SkyShape& shape) {
  const cv::Vec3d o = p + n * kOffset;
  const cv::Vec3d to_c = walker.bounds.centre - o;
  const double dist2 = to_c.dot(to_c), r2 = walker.bounds.radius * walker.bounds.radius;
  const bool inside = dist2 <= r2;
  double cos_cone = -1;
  cv::Vec3d axis;
  if (!inside) {
    const double dist = std::sqrt(dist2);
    axis = to_c * (1.0 / dist);
    const double sin_a = walker.bounds.radius / dist;
    if (n.dot(axis) < -sin_a) return {};  // the whole walker is behind the surface
    if (axis[2] < -sin_a) return {};      // ... or below the horizon
    cos_cone = std::sqrt(1.0 - sin_a * sin_a);
  }
  cv::Vec3d t, b;
  tangent_frame(n, t, b);
  HiddenSky hidden;
  for (int k = 0; k < count; ++k) {
    const cv::Vec3d& l = dirs[k];
    const cv::Vec3d d = t * l[0] + b * l[1] + n * l[2];
    if (d[2] <= 0) continue;
    if (!inside && d.dot(axis) < cos_cone) continue;
    const Ray r{o, d};
    if (walker_blocks(walker, r) && !static_blocks(scene, r)) {
      hidden.plain += 1;
      hidden.weighted += shape.factor(d);
    }
  }
  hidden.plain /= count;
  hidden.weighted /= count;
  return hidden;
}

// sky_factor: the sky view factor weighted by the sky's shape (sky_visibility).
cv::Vec3f shade(const cv::Vec3f& albedo, const Lighting& light, const cv::Vec3d& n, bool lit,
                double sky_factor, const cv::Vec3f& indirect = {0, 0, 0}) {
  const double cos_s = std::max(0.0, n.dot(light.sun_direction));
  cv::Vec3f L;
  for (int c = 0; c < 3; ++c) {
    const double E = light.E_sun_perp[c] * cos_s * (lit ? 1.0 : 0.0) +
                     std::numbers::pi * light.L_sky[c] * sky_factor + indirect[c];
    L[c] = static_cast<float>(albedo[c] * E / std::numbers::pi);
  }
  return L;
}

}  // namespace

PlacedWalker place_walker(const Scene& scene, int frame, int frame_count) {
  const cv::Vec3d at = scene.walker.position(frame, frame_count);
  return {scene.walker.body(at), scene.walker.head(at), scene.walker.bounds(at)};
}

double sky_visibility(const Scene& scene, const PlacedWalker* walker, const cv::Vec3d& p, const cv::Vec3d& n,
                      const cv::Vec3d* dirs, int count, const SkyShape* shape, double* weighted) {
  cv::Vec3d t, b;
  tangent_frame(n, t, b);
  const cv::Vec3d o = p + n * kOffset;
  int free = 0;
  double sum = 0;
  for (int k = 0; k < count; ++k) {
    const cv::Vec3d& l = dirs[k];
    const cv::Vec3d d = t * l[0] + b * l[1] + n * l[2];
    if (d[2] <= 0) continue;  // below the horizon: the sky is black there
    const Ray r{o, d};
    if (static_blocks(scene, r)) continue;
    if (walker && walker_blocks(*walker, r)) continue;
    ++free;
    if (shape) sum += shape->factor(d);
  }
  if (weighted) *weighted = shape ? sum / count : static_cast<double>(free) / count;
  return static_cast<double>(free) / count;
}

// One bounce: E_ind = integral over the hemisphere of L(hit) (n.d) d(omega),
// with the cosine-weighted pattern each of `used` directions carries pi/used.
// L(hit) = albedo_q / pi * (sun on q with a shadow ray + sky on q as if open).
cv::Vec3f indirect_irradiance(const Scene& scene, const cv::Vec3d& p, const cv::Vec3d& n,
                              const cv::Vec3d* dirs, int count, int wanted, const Lighting& light, double fx,
                              const RenderOptions& options) {
  cv::Vec3d t, b;
  tangent_frame(n, t, b);
  const cv::Vec3d o = p + n * kOffset;
  const int stride = std::max(1, count / std::max(1, wanted));
  cv::Vec3d sum(0, 0, 0);
  int used = 0;
  for (int k = 0; k < count; k += stride) {
    ++used;
    const cv::Vec3d& l = dirs[k];
    const Ray r{o, t * l[0] + b * l[1] + n * l[2]};
    const SurfaceHit h = trace_static(scene, r);
    if (h.id == kIdSky) continue;
    const cv::Vec3f a = albedo_at(h, r, fx, options);
    const double cos_s = std::max(0.0, h.normal.dot(light.sun_direction));
    const bool lit = sun_free(scene, nullptr, h.point, h.normal, light);
    // Open sky on the bounce point; a shaped sky at its horizontal mean (an
    // approximation for the tilted surfaces, exact for the ground).
    const double v_open = (1.0 + h.normal[2]) / 2.0 * light.sky_horizontal;
    for (int c = 0; c < 3; ++c) {
      const double E = (lit ? light.E_sun_perp[c] * cos_s : 0.0) + std::numbers::pi * light.L_sky[c] * v_open;
      sum[c] += a[c] * E / std::numbers::pi;
    }
  }
  return used > 0 ? cv::Vec3f(sum * (std::numbers::pi / used)) : cv::Vec3f(0, 0, 0);
}

StaticView render_static(const Scene& scene, const ViewCamera& camera, int view, const Lighting& light,
                         const HemispherePatterns& patterns, const RenderOptions& options) {
  StaticView sv{camera, view,
                std::vector<StaticPixel>(static_cast<std::size_t>(camera.width) * camera.height)};
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y)
      for (int x = 0; x < camera.width; ++x) {
        StaticPixel& px = sv.pixels[static_cast<std::size_t>(y) * camera.width + x];
        const Ray ray = camera.pixel_ray(x, y);
        const SurfaceHit hit = trace_static(scene, ray);
        px.id = hit.id;
        if (hit.id == kIdSky) continue;
        px.point = hit.point;
        px.normal = hit.normal;
        px.t = hit.t;
        px.albedo = albedo_at(hit, ray, camera.fx, options);
        px.wet = wet_patch_at(scene, hit);
        px.lit = sun_free(scene, nullptr, hit.point, hit.normal, light);
        double weighted = 0;
        px.vsky = static_cast<float>(sky_visibility(scene, nullptr, hit.point, hit.normal,
                                                    patterns.pattern_for(x, y, view), patterns.samples(),
                                                    &light.sky, &weighted));
        px.sky_factor = static_cast<float>(weighted);
        if (options.indirect_samples > 0)
          px.indirect =
              indirect_irradiance(scene, hit.point, hit.normal, patterns.pattern_for(x, y, view),
                                  patterns.samples(), options.indirect_samples, light, camera.fx, options);
      }
  });
  return sv;
}

namespace {

// A surface point as a frame shades it: where, facing where, its albedo,
// whether the sun reaches it, and its sky view factor (plain for the truth,
// weighted by the sky's shape for shading).
struct SurfaceState {
  cv::Vec3d point, n;
  cv::Vec3f albedo;
  bool lit = false;
  bool wet = false;
  double v = 0, sky = 0;
};

// The walker's own surface, seen by this pixel.
SurfaceState walker_surface(const Scene& scene, const PlacedWalker& w, const SurfaceHit& hit, const Ray& ray,
                            const Lighting& light, const cv::Vec3d* pattern, int samples, double fx,
                            const RenderOptions& options) {
  SurfaceState st;
  st.point = hit.point;
  st.n = hit.normal;
  st.albedo = albedo_at(hit, ray, fx, options);
  st.lit = sun_free(scene, &w, st.point, st.n, light);
  st.v = sky_visibility(scene, &w, st.point, st.n, pattern, samples, &light.sky, &st.sky);
  return st;
}

// A static surface this frame: wet from its patch's first frame on, shadowed
// by the walker, and with the sky the walker hides taken off its view factor.
SurfaceState static_surface(const Scene& scene, const PlacedWalker* w, const StaticPixel& px, int frame,
                            const Lighting& light, const cv::Vec3d* occluder_pattern, int occluder_samples) {
  SurfaceState st;
  st.point = px.point;
  st.n = px.normal;
  st.albedo = px.albedo;
  if (px.wet >= 0 && frame >= scene.wet[static_cast<std::size_t>(px.wet)].first_frame) {
    st.albedo *= static_cast<float>(scene.wet[static_cast<std::size_t>(px.wet)].albedo_factor);
    st.wet = true;
  }
  st.lit = px.lit;
  if (w && st.lit) st.lit = !walker_blocks(*w, Ray{st.point + st.n * kOffset, light.sun_direction});
  st.v = px.vsky;
  st.sky = px.sky_factor;
  if (w) {
    const HiddenSky hidden =
        sky_hidden_by_walker(scene, *w, st.point, st.n, occluder_pattern, occluder_samples, light.sky);
    st.v -= hidden.plain;
    st.sky -= hidden.weighted;
  }
  st.v = std::max(0.0, st.v);
  st.sky = std::max(0.0, st.sky);
  return st;
}

}  // namespace

FrameRender render_frame(const Scene& scene, const StaticView& base, const Lighting& light, int frame,
                         int frame_count, const HemispherePatterns& patterns,
                         const HemispherePatterns& occluder_patterns, const RenderOptions& options) {
  const ViewCamera& cam = base.camera;
  const cv::Size size(cam.width, cam.height);
  FrameRender out;
  out.radiance.create(size, CV_32FC3);
  out.depth_m.create(size, CV_32F);
  out.normal.create(size, CV_32FC3);
  out.sun_shadow.create(size, CV_8U);
  out.occluder = cv::Mat::zeros(size, CV_8U);
  out.wet = cv::Mat::zeros(size, CV_8U);
  out.vsky.create(size, CV_32F);
  std::optional<PlacedWalker> walker;
  if (scene.has_walker) walker = place_walker(scene, frame, frame_count);
  const PlacedWalker* w = walker ? &*walker : nullptr;
  const cv::Vec3d axis = cam.axis();

  cv::parallel_for_(cv::Range(0, cam.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      auto* rad = out.radiance.ptr<cv::Vec3f>(y);
      auto* depth = out.depth_m.ptr<float>(y);
      auto* normal = out.normal.ptr<cv::Vec3f>(y);
      auto* shadow = out.sun_shadow.ptr<std::uint8_t>(y);
      auto* occ = out.occluder.ptr<std::uint8_t>(y);
      auto* wet = out.wet.ptr<std::uint8_t>(y);
      auto* vs = out.vsky.ptr<float>(y);
      for (int x = 0; x < cam.width; ++x) {
        const StaticPixel& px = base.pixels[static_cast<std::size_t>(y) * cam.width + x];
        SurfaceHit hit;
        const Ray ray = cam.pixel_ray(x, y);
        const bool sees_walker = w && trace_walker(*w, ray, px.id == kIdSky ? 1e30 : px.t, hit);
        SurfaceState st;
        if (sees_walker) {
          st = walker_surface(scene, *w, hit, ray, light, patterns.pattern_for(x, y, base.view),
                              patterns.samples(), cam.fx, options);
          occ[x] = 255;
        } else if (px.id != kIdSky) {
          st = static_surface(scene, w, px, frame, light, occluder_patterns.pattern_for(x, y, base.view),
                              occluder_patterns.samples());
          wet[x] = st.wet ? 255 : 0;
        } else {
          rad[x] = cv::Vec3f(light.L_sky * (ray.d[2] > 0 ? light.sky.factor(cv::normalize(ray.d)) : 1.0));
          depth[x] = kNaN;
          normal[x] = {kNaN, kNaN, kNaN};
          shadow[x] = 0;
          vs[x] = kNaN;
          continue;
        }
        const cv::Vec3d& point = st.point;
        const cv::Vec3d& n = st.n;
        const bool lit = st.lit;
        const double v = st.v, sky = st.sky;
        const cv::Vec3f albedo = st.albedo;
        rad[x] = shade(albedo, light, n, lit, sky, sees_walker ? cv::Vec3f(0, 0, 0) : px.indirect);
        depth[x] = static_cast<float>((point - cam.centre).dot(axis));
        normal[x] = cv::Vec3f(n);
        shadow[x] = lit ? 0 : 255;
        vs[x] = static_cast<float>(v);
      }
    }
  });
  return out;
}

}  // namespace probeless::synth

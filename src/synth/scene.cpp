#include "synth/scene.hpp"

#include <cmath>
#include <numbers>

namespace probeless::synth {

namespace {

constexpr double kEps = 1e-7;

}  // namespace

cv::Vec3d Walker::position(int frame, int frame_count) const {
  const double u = frame_count > 1 ? static_cast<double>(frame) / (frame_count - 1) : 0.0;
  return start + (end - start) * u;
}

Capsule Walker::body(const cv::Vec3d& at) const {
  return {at + cv::Vec3d(0, 0, body_bottom_m), at + cv::Vec3d(0, 0, body_top_m), body_radius_m};
}

Sphere Walker::head(const cv::Vec3d& at) const {
  return {at + cv::Vec3d(0, 0, head_centre_m), head_radius_m};
}

Sphere Walker::bounds(const cv::Vec3d& at) const {
  const double top = head_centre_m + head_radius_m;
  const double half = 0.5 * top;
  return {at + cv::Vec3d(0, 0, half), std::hypot(half, std::max(body_radius_m, head_radius_m)) + 1e-3};
}

Scene build_scene(const SynthConfig& config) {
  // Layout axes: forward (horizontal view direction) and right of the camera.
  const double az = config.view_azimuth_deg * std::numbers::pi / 180.0;
  const cv::Vec3d fwd{std::sin(az), std::cos(az), 0};
  const cv::Vec3d right{std::cos(az), -std::sin(az), 0};
  // Yaw that turns local x (East) onto the camera's right axis.
  const double yaw = std::atan2(right[1], right[0]);
  auto at = [&](double f, double r) { return fwd * f + right * r; };

  Scene scene;
  if (config.with_wall)
    scene.boxes.push_back({"wall", kIdWall, Material::Brick, {at(7.0, -0.5), {12.0, 0.3, 2.4}, yaw}});
  if (config.with_box)
    scene.boxes.push_back({"box", kIdBox, Material::Wood, {at(3.4, 1.6), {0.6, 0.6, 0.6}, yaw + 0.35}});
  scene.has_walker = config.with_occluder;
  scene.walker.start = at(3.9, 2.2);
  scene.walker.end = at(4.6, -1.9);
  if (config.wet_patch) scene.wet.push_back({at(4.2, -0.2), 0.45, 0.55, config.frames / 2});
  return scene;
}

SurfaceHit trace_static(const Scene& scene, const Ray& ray, double t_max) {
  SurfaceHit best;
  best.t = t_max;
  PrimitiveHit h;
  if (intersect_ground(ray, kEps, best.t, h)) {
    best.t = h.t;
    best.normal = h.normal;
    best.id = kIdGround;
    best.material = Material::Asphalt;
    best.local = h.local;
  }
  for (const SceneBox& b : scene.boxes) {
    if (intersect(ray, b.box, kEps, best.t, h)) {
      best.t = h.t;
      best.normal = h.normal;
      best.id = b.id;
      best.material = b.material;
      best.local = h.local;
    }
  }
  if (best.id != kIdSky) best.point = ray.o + best.t * ray.d;
  return best;
}

bool trace_walker(const PlacedWalker& walker, const Ray& ray, double t_max, SurfaceHit& hit) {
  PrimitiveHit h;
  // Cull with the bounding sphere; a ray may start inside it (ground beside the feet).
  const cv::Vec3d oc = ray.o - walker.bounds.centre;
  const bool inside = oc.dot(oc) <= walker.bounds.radius * walker.bounds.radius;
  if (!inside && !intersect(ray, walker.bounds, kEps, t_max, h)) return false;
  bool found = false;
  double best = t_max;
  if (intersect(ray, walker.body, kEps, best, h)) {
    best = h.t;
    hit.normal = h.normal;
    hit.material = Material::Cloth;
    hit.local = h.local;
    found = true;
  }
  if (intersect(ray, walker.head, kEps, best, h)) {
    best = h.t;
    hit.normal = h.normal;
    hit.material = Material::Skin;
    hit.local = h.local;
    found = true;
  }
  if (found) {
    hit.t = best;
    hit.point = ray.o + best * ray.d;
    hit.id = kIdOccluder;
  }
  return found;
}

bool static_blocks(const Scene& scene, const Ray& ray, double t_max) {
  PrimitiveHit h;
  for (const SceneBox& b : scene.boxes)
    if (intersect(ray, b.box, kEps, t_max, h)) return true;
  return false;
}

bool walker_blocks(const PlacedWalker& walker, const Ray& ray, double t_max) {
  SurfaceHit h;
  return trace_walker(walker, ray, t_max, h);
}

}  // namespace probeless::synth

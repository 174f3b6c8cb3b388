#include "synth/primitives.hpp"

#include <cmath>
#include <limits>

namespace probeless::synth {

namespace {

cv::Vec3d rotate_z(const cv::Vec3d& v, double c, double s) {
  return {c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]};
}

}  // namespace

cv::Vec3d to_box_local(const OrientedBox& box, const cv::Vec3d& p) {
  return rotate_z(p - box.base_centre, std::cos(box.yaw_rad), -std::sin(box.yaw_rad));
}

bool intersect(const Ray& ray, const OrientedBox& box, double t_min, double t_max, PrimitiveHit& hit) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const cv::Vec3d o = rotate_z(ray.o - box.base_centre, c, -s);
  const cv::Vec3d d = rotate_z(ray.d, c, -s);
  const cv::Vec3d lo{-box.size[0] / 2, -box.size[1] / 2, 0};
  const cv::Vec3d hi{box.size[0] / 2, box.size[1] / 2, box.size[2]};
  // Slab method; the entering slab gives the normal.
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    const double inv = 1.0 / d[k];
    double ta = (lo[k] - o[k]) * inv, tb = (hi[k] - o[k]) * inv;
    double face_sign = -1;
    if (ta > tb) {
      std::swap(ta, tb);
      face_sign = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = k;
      sign = face_sign;
    }
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || axis < 0) return false;
  // Rays starting inside the box (t0 < t_min) are not counted as hits: surfaces
  // are seen from outside only.
  if (t0 <= t_min || t0 >= t_max) return false;
  cv::Vec3d n_local{0, 0, 0};
  n_local[axis] = sign;
  hit.t = t0;
  hit.normal = rotate_z(n_local, c, s);
  hit.local = o + t0 * d;
  return true;
}

bool intersect(const Ray& ray, const Sphere& sphere, double t_min, double t_max, PrimitiveHit& hit) {
  const cv::Vec3d oc = ray.o - sphere.centre;
  const double b = oc.dot(ray.d);
  const double c = oc.dot(oc) - sphere.radius * sphere.radius;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double t = -b - std::sqrt(disc);
  if (t <= t_min || t >= t_max) return false;
  hit.t = t;
  hit.normal = (oc + t * ray.d) * (1.0 / sphere.radius);
  hit.local = oc + t * ray.d;
  return true;
}

bool intersect(const Ray& ray, const Capsule& capsule, double t_min, double t_max, PrimitiveHit& hit) {
  // Infinite cylinder about the axis, clipped to the segment, then the end caps.
  const cv::Vec3d ba = capsule.b - capsule.a;
  const cv::Vec3d oa = ray.o - capsule.a;
  const double baba = ba.dot(ba), bard = ba.dot(ray.d), baoa = ba.dot(oa);
  const double rdoa = ray.d.dot(oa), oaoa = oa.dot(oa);
  const double r = capsule.radius;
  const double a = baba - bard * bard;
  const double b = baba * rdoa - baoa * bard;
  const double c = baba * oaoa - baoa * baoa - r * r * baba;
  bool found = false;
  if (a > 1e-12) {
    const double h = b * b - a * c;
    if (h < 0) return false;
    const double t = (-b - std::sqrt(h)) / a;
    const double y = baoa + t * bard;
    if (y > 0 && y < baba && t > t_min && t < t_max) {
      hit.t = t;
      const cv::Vec3d p = oa + t * ray.d;
      hit.normal = (p - ba * (y / baba)) * (1.0 / r);
      hit.local = p;
      found = true;
    }
  }
  if (!found) {
    PrimitiveHit cap;
    double best = t_max;
    for (const cv::Vec3d& centre : {capsule.a, capsule.b}) {
      if (intersect(ray, Sphere{centre, r}, t_min, best, cap)) {
        best = cap.t;
        hit = cap;
        hit.local = ray.o + cap.t * ray.d - capsule.a;
        found = true;
      }
    }
  }
  return found;
}

bool intersect_ground(const Ray& ray, double t_min, double t_max, PrimitiveHit& hit) {
  if (!(ray.d[2] < 0) || ray.o[2] < 0) return false;
  const double t = -ray.o[2] / ray.d[2];
  if (t <= t_min || t >= t_max) return false;
  hit.t = t;
  hit.normal = {0, 0, 1};
  hit.local = ray.o + t * ray.d;
  return true;
}

}  // namespace probeless::synth

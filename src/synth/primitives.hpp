// Analytic primitives of the synthetic scene and their ray intersections.
// Everything is in world ENU metres; rays are o + t*d with |d| = 1, t > 0.
// A handful of primitives needs no acceleration structure.
#pragma once

#include <opencv2/core.hpp>

namespace probeless::synth {

struct Ray {
  cv::Vec3d o;
  cv::Vec3d d;  // unit
};

// A box standing on the ground: it spans +-size/2 along its local x and y
// (local x = East rotated counter-clockwise about Up by yaw) and 0..size[2] in Up.
struct OrientedBox {
  cv::Vec3d base_centre;  // centre of the bottom face
  cv::Vec3d size;
  double yaw_rad = 0;
};

// A capsule: all points within radius of the segment a-b.
struct Capsule {
  cv::Vec3d a, b;
  double radius = 0;
};

struct Sphere {
  cv::Vec3d centre;
  double radius = 0;
};

// Where a ray meets a primitive: distance, outward unit normal, and for boxes
// the hit point in box-local coordinates (for texturing).
struct PrimitiveHit {
  double t = 0;
  cv::Vec3d normal;
  cv::Vec3d local;
};

// Nearest hit with t in (t_min, t_max); false when none.
bool intersect(const Ray& ray, const OrientedBox& box, double t_min, double t_max, PrimitiveHit& hit);
bool intersect(const Ray& ray, const Capsule& capsule, double t_min, double t_max, PrimitiveHit& hit);
bool intersect(const Ray& ray, const Sphere& sphere, double t_min, double t_max, PrimitiveHit& hit);
// The ground plane z = 0, seen from above (normal +z).
bool intersect_ground(const Ray& ray, double t_min, double t_max, PrimitiveHit& hit);

// World point -> box-local coordinates (inverse of the box's yaw and offset).
cv::Vec3d to_box_local(const OrientedBox& box, const cv::Vec3d& p);

}  // namespace probeless::synth

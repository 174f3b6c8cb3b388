// The synthetic scene: which primitives exist, where they stand, their ids and
// materials, and where the moving occluder is at each frame. World = ENU metres,
// the ground is the plane z = 0. The layout is placed relative to the camera's
// view azimuth so the wall, box and walker are always in view.
#pragma once

#include "probeless/synth.hpp"
#include "synth/primitives.hpp"

#include <string>
#include <vector>

namespace probeless::synth {

// Object ids as in truth object_id.png (truth-v1 and the courtyard demo).
enum ObjectId : int {
  kIdSky = 0,
  kIdGround = 1,
  kIdWall = 2,
  kIdBox = 3,
  kIdOccluder = 100,
  kIdWetBase = 200,  // 200 + j for wet patch j
};

enum class Material { Asphalt, Brick, Wood, Cloth, Skin };

struct SceneBox {
  std::string name;
  int id = 0;
  Material material = Material::Asphalt;
  OrientedBox box;
};

// A disc of darker ground (a wet patch): albedo * factor from first_frame on.
struct WetPatch {
  cv::Vec3d centre;  // on the ground
  double radius_m = 0;
  double albedo_factor = 1;
  int first_frame = 0;
};

// The walking person: a vertical body capsule and a head sphere, moving in a
// straight line at constant speed from start (frame 0) to end (last frame).
struct Walker {
  cv::Vec3d start, end;  // ground points under the walker
  double body_radius_m = 0.2;
  double body_bottom_m = 0.2;  // lowest point of the body's axis (the capsule reaches the ground)
  double body_top_m = 1.35;
  double head_radius_m = 0.11;
  double head_centre_m = 1.63;

  cv::Vec3d position(int frame, int frame_count) const;
  Capsule body(const cv::Vec3d& at) const;
  Sphere head(const cv::Vec3d& at) const;
  // A sphere containing the whole walker standing at `at` (for culling).
  Sphere bounds(const cv::Vec3d& at) const;
};

struct Scene {
  std::vector<SceneBox> boxes;
  bool has_walker = false;
  Walker walker;
  std::vector<WetPatch> wet;
};

// The layout for a config: wall ahead of the camera, a box to the right, the
// walker crossing in front, a wet patch near the image centre when asked.
Scene build_scene(const SynthConfig& config);

// The occluder placed at one frame (body + head).
struct PlacedWalker {
  Capsule body;
  Sphere head;
  Sphere bounds;
};

struct SurfaceHit {
  double t = 0;
  cv::Vec3d point;
  cv::Vec3d normal;  // unit, outward
  int id = kIdSky;
  Material material = Material::Asphalt;
  cv::Vec3d local;  // texture coordinates frame (box-local, walker-relative or world)
};

// Nearest static surface (ground and boxes) along the ray; id kIdSky if none.
SurfaceHit trace_static(const Scene& scene, const Ray& ray, double t_max = 1e30);
// The walker alone; true if hit nearer than t_max.
bool trace_walker(const PlacedWalker& walker, const Ray& ray, double t_max, SurfaceHit& hit);
// Whether anything among the boxes blocks the ray before t_max (the ground
// cannot block rays that start above it and go up).
bool static_blocks(const Scene& scene, const Ray& ray, double t_max = 1e30);
bool walker_blocks(const PlacedWalker& walker, const Ray& ray, double t_max = 1e30);

}  // namespace probeless::synth

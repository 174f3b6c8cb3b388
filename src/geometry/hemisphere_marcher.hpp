// Internal: the depth-buffer ray marcher behind sky_view_factor and
// gather_hemisphere. The estimators (V, M, G stratified at the world horizon)
// and the occlusion test are documented in geometry.hpp; frames: rays are
// built in world ENU around the world normal and marched in the camera frame.
#pragma once

#include "probeless/geometry.hpp"

#include <cstdint>
#include <vector>

namespace probeless::hemisphere {

// Cosine-weighted unit directions in the local frame (z = normal): a Fibonacci
// spiral of n points uniform on the unit disk, lifted to the hemisphere
// (Malley's method), so each carries pi/n of the cosine integral.
std::vector<cv::Vec3f> cosine_directions(int n);

// Orthonormal tangents t1, t2 of a unit normal n (Duff et al. 2017, branchless).
void tangent_frame(const cv::Vec3f& n, cv::Vec3f& t1, cv::Vec3f& t2);

// The rays of a point of the depth map: the march origin (the camera-frame
// point lifted `start_offset_m` off the surface along its normal) and the
// camera-frame images of its local axes, so that the local direction l is
// marched along d_c = l0 c1 + l1 c2 + l2 cn. `valid` is false where the depth
// or the normal cannot start a march (not finite, depth <= 0, normal length
// <= 0.5).
struct PointRays {
  bool valid = false;
  cv::Vec3f o, t1, t2, n, c1, c2, cn;  // n: the unit world normal; t1, t2 its tangents

  PointRays(int x, int y, float z, const cv::Vec3f& normal_world, float fx, float fy, float cx, float cy,
            const cv::Matx33f& R_cw, float start_offset_m);
  // World up component of local direction l: above the horizon when > 0.
  float up(const cv::Vec3f& l) const { return l[0] * t1[2] + l[1] * t2[2] + l[2] * n[2]; }
  cv::Vec3f direction(const cv::Vec3f& l) const { return l[0] * c1 + l[1] * c2 + l[2] * cn; }
};

// Step tk (m) of a march from o along d (camera frame) projected into a map
// of `map`'s size: (uf, vf) in pixels; false where the march stops there
// without reading (behind the camera, off the map). Marcher::march and the
// static V_sky field's ray records project through this one function.
inline bool project_step(const cv::Vec3f& o, const cv::Vec3f& d, float tk, float fx, float fy, float cx,
                         float cy, cv::Size map, float& uf, float& vf) {
  const float pz = o[2] + tk * d[2];
  if (pz <= 1e-3f) return false;
  const float iz = 1.0f / pz;
  uf = fx * (o[0] + tk * d[0]) * iz + cx;
  vf = fy * (o[1] + tk * d[1]) * iz + cy;
  const float umax = static_cast<float>(map.width) - 0.5f, vmax = static_cast<float>(map.height) - 0.5f;
  return uf >= -0.5f && vf >= -0.5f && uf < umax && vf < vmax;
}

// The depth map cut into square tiles, for recording which parts of it a
// march read: one bit per tile, `words` 64-bit words per record.
class TileGrid {
 public:
  TileGrid() = default;
  // Tiles of a power-of-two size, the smallest (>= 8 px) that cuts the map
  // into at most kMaxTiles.
  explicit TileGrid(cv::Size map);
  // 320: 40 bytes a record; 32 px tiles at 640x480. Finer tiles spare no
  // march on the public recordings (their changes lie where most rays pass).
  static constexpr int kMaxTiles = 320;
  int words() const { return words_; }
  int tile_px() const { return 1 << shift_; }
  void set(std::uint64_t* record, int u, int v) const {
    const int i = (v >> shift_) * cols_ + (u >> shift_);
    record[i >> 6] |= std::uint64_t{1} << (i & 63);
  }

 private:
  int shift_ = 3, cols_ = 0, words_ = 0;
};

// Whether two records of `words` words share a tile.
bool overlap(const std::uint64_t* a, const std::uint64_t* b, int words);

// Where a ray ended: leaving the view (or the march) is Open; Hit gives the
// pixel. on_occluder: the hit is on a pixel of the marcher's occluder map,
// within the occluder's own depth extent there. With a normals map the march
// goes on past back faces (but not within the occluder's extent, a solid
// whose unseen side the ray meets): hit is then the first front face, and blocked /
// blocked_on_occluder say the same of the first surface of either face
// (without one the two agree).
struct RayEnd {
  bool hit = false;
  int x = 0, y = 0;
  bool on_occluder = false;
  bool blocked = false;
  bool blocked_on_occluder = false;
};

class Marcher {
 public:
  // occluder_thickness_m: empty, or CV_32FC1 of the depth's size, > 0 at the
  // pixels of an occluder whose hits are reported (RayEnd::on_occluder).
  // normals_world: empty, or the depth's CV_32FC3 world normals, by which
  // back faces are told from front ones (VskyConfig::back_face_margin_deg).
  Marcher(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose, const VskyConfig& config,
          const cv::Mat& occluder_thickness_m = cv::Mat(), const cv::Mat& normals_world = cv::Mat());

  // Marches from camera point o along unit camera direction d. With a tile
  // grid and a record, sets the tile of every depth pixel the march read.
  RayEnd march(const cv::Vec3f& o, const cv::Vec3f& d, const TileGrid* tiles = nullptr,
               std::uint64_t* read = nullptr) const;

  // Whether the surface at map pixel (u, v) shows its back to camera
  // direction d: its world normal n has n.d_world > sin(margin). False
  // without a normals map or where the normal is missing (a hit then).
  bool back_face(int u, int v, const cv::Vec3f& d) const;

  // All directions at pixel (x, y) of the depth map, whose world normal is
  // normal_world. rgb may be empty (V and M only); fill is the colour of
  // below-horizon directions that leave the view. The sample is a function of
  // the depth and normal at (x, y) and of the depth at the pixels its marches
  // read (recorded in `read` by tile when given).
  HemisphereSample sample(int x, int y, const cv::Vec3f& normal_world, const cv::Mat& rgb,
                          const cv::Vec3f& fill, const TileGrid* tiles = nullptr,
                          std::uint64_t* read = nullptr) const;

 private:
  const cv::Mat& depth_;
  cv::Mat occluder_m_;       // the occluder's depth extent per pixel; empty when none
  cv::Mat noise_margin_m_;   // noise_sigmas * sigma_Z per pixel (metres); empty when off
  cv::Mat normals_;          // world normals for the front-face test; empty when off
  float back_face_sin_ = 0;  // sin(back_face_margin_deg)
  float fx_, fy_, cx_, cy_;
  cv::Matx33f R_cw_;  // camera from world
  std::vector<float> t_;
  std::vector<cv::Vec3f> local_dirs_;
  VskyConfig cfg_;
};

// Per pixel sigma_Z = Z^2 sigma_q (metres) of a depth map, sigma_q the noise
// of q = 1/Z from the mean absolute second difference of q over a 5x5
// window, the smaller of the horizontal and vertical one; NaN where the
// depth or both differences are missing.
cv::Mat depth_noise_m(const cv::Mat& depth);

// Throws InputError naming `where` on maps or a config the marcher cannot use.
void check_inputs(const char* where, const cv::Mat& depth, const cv::Mat& normals,
                  const CameraIntrinsics& cam, const VskyConfig& cfg);

}  // namespace probeless::hemisphere

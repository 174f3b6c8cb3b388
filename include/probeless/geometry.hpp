// Scene geometry of one frame, in the left camera: disparity, depth, 3-D points,
// normals, the sky view factor and indirect light gathered through the depth
// map. See src/geometry/ for the methods and docs/geometry.md for measurements.
#pragma once

#include "probeless/frame.hpp"
#include "probeless/rig.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <memory>
#include <optional>
#include <vector>

namespace probeless {

// Conventions: every map is the left image's size; NaN marks "no value".
struct FrameGeometry {
  cv::Mat disparity;            // CV_32FC1, pixels
  cv::Mat depth;                // CV_32FC1, metres along the camera z axis
  cv::Mat points_world;         // CV_32FC3, ENU metres
  cv::Mat normals_world;        // CV_32FC3, unit ENU normals pointing towards the camera side
  cv::Mat vsky;                 // CV_32FC1, cosine-weighted sky view factor in [0, 1]
  int disparity_search_px = 0;  // the range the disparity was searched over (full-resolution px)
};

// ---------------------------------------------------------------- disparity
// OpenCV block matching on the grey images of a rectified pair.
struct DisparityConfig {
  enum class Method { BM, SGBM, SGBM_HH, SGBM_3WAY };
  Method method = Method::SGBM_3WAY;
  int downscale = 1;          // match at 1/downscale resolution (1, 2, 4...)
  int num_disparities = 32;   // search range at FULL resolution, px (32 px = 1.85 m at fx*B = 59 px m)
  int min_disparity = 0;      // at full resolution
  int block_size = 5;         // matching window at the matching resolution (odd)
  int uniqueness_ratio = 10;  // percent margin of the best over the second-best cost
  int lr_max_diff_px = 1;     // left-right check tolerance (matching px); < 0 = no check
  int speckle_window = 100;   // speckle filter region size (0 = off)
  int speckle_range_px = 2;   // max disparity variation inside a speckle region
  int texture_threshold = 5;  // BM only: minimum texture of a block
  int prefilter_cap = 31;
  // SGBM smoothness penalties per matching-window pixel: P1 = p1 * 3 * block^2.
  int p1 = 8, p2 = 32;
  // Densify edge-aware, guided by the left image: a left-right-consistency
  // confidence and a fast global smoother (weighted least squares, docs/geometry.md).
  bool wls = false;
  double wls_lambda = 8000.0;
  double wls_sigma_color = 1.5;
  double wls_min_confidence = 0.0;  // pixels below this WLS confidence (0..255) become NaN
  // Pad both images on the left by the search range, so the leftmost columns
  // (which OpenCV leaves empty) are matched too; matches outside the right view drop.
  bool pad_left = true;
  // Fill NaN runs of up to this many full-resolution pixels along a row when
  // both ends agree within one matching pixel (linear); 0 = off.
  int fill_gaps_px = 0;

  static DisparityConfig fast();      // SGBM 3-way at half resolution, 3x3 blocks
  static DisparityConfig balanced();  // SGBM 3-way at full resolution, 5x5
  static DisparityConfig accurate();  // SGBM (5 directions) at full resolution, 5x5
};

// Disparity of the left image in full-resolution pixels, CV_32FC1, sub-pixel,
// NaN where the matcher, the left-right check or the speckle filter found none.
// Inputs: RGB (or grey) CV_8U images of equal size. Throws InputError on bad input.
cv::Mat compute_disparity(const cv::Mat& left_rgb, const cv::Mat& right_rgb, const DisparityConfig& config);

// ------------------------------------------------------------ depth, points
// depth = fx * baseline / disparity (metres along camera z); NaN where the
// disparity is zero, negative, NaN or Inf. Written into out's buffer when out
// is CV_32F of the disparity's size (every pixel is written; the caller must
// be its only user), else into a new one.
cv::Mat depth_from_disparity(const cv::Mat& disparity, const CameraIntrinsics& camera, cv::Mat out = {});
// The inverse: disparity = fx * baseline / depth (px); NaN where the depth is
// not a positive finite number.
cv::Mat disparity_from_depth(const cv::Mat& depth, const CameraIntrinsics& camera);
// One pixel of disparity_from_depth: fx·baseline / z in double, rounded to
// float; NaN where the depth is not finite or not positive.
inline float disparity_at(double fx_baseline, float z) {
  return std::isfinite(z) && z > 0 ? static_cast<float>(fx_baseline / z) : NAN;
}
// Camera-frame points X = ((u-cx) z/fx, (v-cy) z/fy, z), CV_32FC3; NaN where depth is.
cv::Mat points_camera_from_depth(const cv::Mat& depth, const CameraIntrinsics& camera);
// World (ENU) points X_w = R_world_from_camera X_c + camera_position, CV_32FC3.
cv::Mat points_world_from_depth(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose);

// ------------------------------------------------------------------ normals
// Local plane fits on the organised depth map. A plane is affine in inverse
// depth w = k/z over the image (k = fx*baseline: w is disparity in px):
// w = a (u-cx) + b (v-cy) + g, and its camera normal is n ~ -(a fx, b fy, g).
// The fit is least squares over a square window whose ten moment sums come
// from an integral image over cells of cell_px x cell_px pixels (O(1) per fit,
// exact over the window's pixels). Per cell, largest window first, the centred
// window and the four windows with the cell at a corner are fitted; the lowest
// RMS residual wins when it is <= max_residual_px, else the window halves. A
// window across a depth jump or a crease has a large residual, so a cell next
// to one takes the window on its own side. Each pixel then takes the plane,
// among its 2x2 nearest cells, that predicts its own w best (within
// max_step_px); if none does (thin objects, outliers), a direct fit over the
// 5x5 pixels within max_step_px of its w, else NaN.
struct NormalConfig {
  int max_radius = 64;           // largest window half-size, pixels (stereo noise needs big windows)
  int min_radius = 1;            // smallest half-size tried (rounded to whole cells, >= 1 cell)
  float max_step_px = 1.0f;      // a cell plane fits a pixel when it predicts its w within this (px)
  float max_residual_px = 0.2f;  // RMS plane-fit residual in disparity px before shrinking
  int min_support = 6;           // minimum valid pixels in a window
  int cell_px = 4;               // fit grid; reduced to max_radius / 4 for small windows
  // Gravity prior: world normals within this angle of up become up, those
  // within it of horizontal become horizontal (level ground, plumb walls).
  // 0 = off. See normals.cpp for why stereo needs it on far surfaces.
  double gravity_snap_deg = 0;
  // With a reference (NormalReference): a cell counts as unchanged when every
  // pixel's w is within this of the reference's (disparity px; NaN only where
  // the reference is NaN too).
  float reuse_tolerance_px = 0.25f;
  bool operator==(const NormalConfig&) const = default;
};
// Unit world normals (CV_32FC3, ENU), oriented towards the camera; NaN where
// no plane could be fitted. Disparity units use fx*baseline; with baseline 0
// the thresholds are applied to fx * 0.1 m / z instead. `out`: a buffer to
// write them into when it is CV_32FC3 of the depth's size (every pixel is
// written; a caller recycling per-frame maps passes one), else a new map.
cv::Mat estimate_normals(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose,
                         const NormalConfig& config = {}, cv::Mat out = {});

// Normals fitted before on a depth map of the same view (same camera, pose and
// NormalConfig): in the pipeline the static scene's depth and normals.
struct NormalReference {
  cv::Mat depth;          // CV_32FC1
  cv::Mat normals_world;  // CV_32FC3, estimate_normals(depth) or a map kept as close as that
  bool usable_for(const cv::Mat& frame_depth) const {
    return !depth.empty() && depth.size() == frame_depth.size() && depth.type() == CV_32FC1 &&
           normals_world.size() == frame_depth.size() && normals_world.type() == CV_32FC3;
  }
};
struct NormalEstimate {
  cv::Mat normals_world;          // as estimate_normals
  double noise_px = 0;            // the residual a window is accepted at (disparity px)
  std::size_t changed_cells = 0;  // cells whose depth differs from the reference's
  std::size_t fitted_px = 0;      // pixels whose normal was fitted (the rest: the reference's)
};
// estimate_normals, fitting only near depth that differs from the reference.
// Cells (cell_px) whose every pixel lies within reuse_tolerance_px of the
// reference's w are unchanged; the pixels of the changed cells and of the
// cells next to them are fitted exactly as estimate_normals fits them (the
// same moment integral, windows and noise level, the latter from this depth);
// every other pixel takes the reference's normal. Without a usable reference
// this is estimate_normals (fitted_px = all pixels).
NormalEstimate estimate_normals(const cv::Mat& depth, const CameraIntrinsics& camera, const Pose& pose,
                                const NormalConfig& config, const NormalReference& reference);

// -------------------------------------------------- sky view factor, gathering
// Hemisphere integrals by ray marching through the depth buffer. The
// directions are a fixed, cosine-weighted point set (a Fibonacci spiral on the
// unit disk lifted to the hemisphere around n), so each direction carries
// weight pi/N of the cosine integral. Estimators are stratified at the world
// horizon: the unoccluded values are exact,
//   V_open = (1 + n_z) / 2,                    (1 horizontal, 0.5 vertical)
//   M_open = (2 / (3 pi)) ((pi - t) cos t + sin t),  t = acos(n_z)  (2/3 horizontal)
// and the samples estimate only the visible share:
//   V = V_open * (unoccluded sky samples / sky samples),
//   M = M_open * (sum of d_z over unoccluded sky samples / sum of d_z over sky samples).
// A step of a ray is "occluded" when it lies behind the depth D seen at its
// pixel (by more than noise_margin_rel * D) and either by no more than the
// assumed thickness (thickness_m + relative_thickness * D), or the ray was in
// front at the previous step and the seen depth changed no more than the ray's
// own depth (+ thickness): it went through a face between two steps, not past
// a silhouette. A ray that leaves the image, goes behind the camera or runs
// past max_distance_m is open: above the horizon it is sky, below it is unseen
// ground. Dense V_sky marches a dense_stride grid and upsamples edge-aware.
struct VskyConfig {
  int directions = 32;
  int steps = 12;                // per ray, geometrically spaced
  float min_distance_m = 0.05f;  // first step
  float max_distance_m = 30.0f;  // last step
  float start_offset_m = 0.02f;  // ray origin lifted off the surface along n
  float thickness_m = 0.3f;
  float relative_thickness = 0.03f;
  // A step counts as behind the surface only beyond noise_margin_rel * depth
  // (stereo depth noise: 1 % halves the stereo V_sky error on the demo).
  float noise_margin_rel = 0.01f;
  // When > 0, the margin at a marched pixel is at least noise_sigmas times the
  // depth noise measured there: stereo depth Z = f B / d has
  // sigma_Z = Z^2 sigma_d / (f B) = Z^2 sigma_q with q = 1/Z, and sigma_q is
  // read from the map's own second differences of 1/Z (zero on any plane; the
  // smaller of the horizontal and vertical ones, so a silhouette edge along
  // one axis does not count as noise). 0 = the relative margin alone.
  float noise_sigmas = 0.0f;
  // Dense V_sky only: march every dense_stride-th pixel in x and y and
  // upsample edge-aware (1 = march every pixel).
  int dense_stride = 4;
  // gather_hemisphere only: light comes from the front of an opaque surface.
  // A step behind a surface whose normal (normals_world at the hit) faces
  // along the ray, n.d > sin(back_face_margin_deg), met its back: no such
  // surface is there for the ray (the depth noise of a shadow, a silhouette's
  // stereo spill), and the march goes on past it. G takes the first front
  // face; V_sky, M and the hidden sky take it too only with
  // sky_front_faces_only (else the first surface of either face stops them).
  bool front_faces_only = false;
  float back_face_margin_deg = 5.0f;
  bool sky_front_faces_only = false;
};

// Dense V_sky (CV_32FC1); NaN where depth or normal is NaN. Parallel; about
// 1/stride^2 of marching every pixel (use StaticGeometryCache for a static scene).
cv::Mat sky_view_factor(const cv::Mat& depth, const cv::Mat& normals_world, const CameraIntrinsics& camera,
                        const Pose& pose, const VskyConfig& config = {});

struct HemisphereSample {
  float vsky = NAN;                   // see VskyConfig
  cv::Vec3f indirect{NAN, NAN, NAN};  // G, linear RGB camera units (see gather_hemisphere)
  float hit_fraction = NAN;           // cosine-weighted share of the hemisphere that hits a seen surface
  float sky_moment = NAN;             // M, see VskyConfig
  // The cosine-weighted share of the hemisphere whose sky the marked occluder
  // hides (gather_hemisphere with an occluder map; NaN without one).
  float occluder_sky = NAN;
};

// One march per pixel gives V_sky, M and the indirect irradiance
//   G = integral over hemisphere directions that hit a scene surface of P_hit (n.d) d(omega),
// P_hit = the linear RGB pixel where the ray hits, in the camera units of the
// pixels (for Lambertian surfaces this is the radiance they send towards the
// point, up to the camera's constant). Directions below the world horizon that
// leave the view (or the march) are filled with the mean linear RGB of the
// seen upward-facing pixels (normal z > 0.9): the unseen ground is assumed like
// the seen ground. So a vertical wall over open ground of pixel value P gets
// G = pi * P * (1 - n_z) / 2 = pi P / 2, an unoccluded horizontal surface G = 0.
// Stratified like V: G = pi * [ V_open * mean_{sky samples}(P_hit * hit)
//                               + (1 - V_open) * mean_{ground samples}(P_hit or fill) ].
// Pixels outside the image or without depth/normal give all-NaN samples.
// occluder_thickness_m (CV_32FC1 of the depth map's size, optional) marks an
// occluder: > 0 at its pixels, its depth extent behind the seen surface there
// (metres). A sky direction whose march ends on a marked pixel no farther
// behind it than that extent counts in occluder_sky (the hit test, and so
// V_sky, M and G, are unchanged by it).
std::vector<HemisphereSample> gather_hemisphere(const std::vector<cv::Point>& pixels, const cv::Mat& depth,
                                                const cv::Mat& normals_world, const cv::Mat& linear_rgb,
                                                const CameraIntrinsics& camera, const Pose& pose,
                                                const VskyConfig& config = {},
                                                std::optional<cv::Vec3f> fill_rgb = std::nullopt,
                                                const cv::Mat& occluder_thickness_m = cv::Mat());

// 1 where the surface point of a pixel sees the sun (its ray towards sun_enu,
// from the point lifted by start_offset_m along the normal, leaves the view or
// the march unoccluded, by the test above), 0 where a seen surface blocks it;
// NaN without depth or normal. Nothing is known about what the camera does not
// see, so a blocker outside the view does not count (CV_32FC1).
cv::Mat sun_visibility(const cv::Mat& depth, const cv::Mat& normals_world, const CameraIntrinsics& camera,
                       const Pose& pose, const cv::Vec3d& sun_enu, const VskyConfig& config = {});

// The fill colour of gather_hemisphere: mean linear RGB over pixels whose normal
// has z > min_normal_z; (NaN, NaN, NaN) when there are none.
cv::Vec3f mean_upward_rgb(const cv::Mat& normals_world, const cv::Mat& linear_rgb, float min_normal_z = 0.9f);

// ------------------------------------------------------- static scene cache
struct CacheConfig {
  double max_rotation_deg = 0.05;  // pose change that invalidates the cache
  double max_translation_m = 0.005;
  float depth_tolerance_rel = 0.03f;   // a pixel "changed" when |dz| > tol * z (or valid <-> NaN)
  double min_changed_fraction = 0.01;  // fewer changed pixels than this: keep the cache as it is
  double max_changed_fraction = 0.25;  // more changed pixels than this: recompute all at once
};

// What the last StaticGeometryCache::update did.
struct CacheUpdate {
  bool full = false;                  // everything computed from scratch
  std::size_t changed_pixels = 0;     // pixels whose depth was taken (beyond the tolerance)
  std::size_t normals_changed = 0;    // normals taken (moved by more than 0.01)
  std::size_t nodes_marched = 0;      // V_sky grid nodes marched (all of them when full)
  std::size_t pixels_recomputed = 0;  // V_sky pixels blended or marched again
};

namespace hemisphere {
class SkyViewField;
}

// Dense V_sky (and normals) of the static scene. When more than
// min_changed_fraction of the pixels differ from the cached depth beyond
// depth_tolerance_rel (or gained or lost their value), the cached depth takes
// the new values at those pixels only; the normals are then fitted again (a
// plane fit reaches max_radius px, and the accepted residual follows the
// median over the whole map, normals.cpp) and taken where a component moved
// by more than 0.01 (0.6-1 deg, static_geometry_cache.cpp); V_sky is computed again only where it depends on
// a changed depth or normal (src/geometry/sky_view_field.hpp). The result is exactly sky_view_factor() of the
// cached depth and normals. A pose change beyond the tolerances, or a change of more than
// max_changed_fraction of the pixels, recomputes everything.
class StaticGeometryCache {
 public:
  StaticGeometryCache(CameraIntrinsics camera, NormalConfig normals = {}, VskyConfig vsky = {},
                      CacheConfig cache = {});
  StaticGeometryCache(StaticGeometryCache&&) noexcept;
  StaticGeometryCache& operator=(StaticGeometryCache&&) noexcept;
  ~StaticGeometryCache();
  // Returns true when anything was recomputed (see last_update()).
  bool update(const cv::Mat& static_depth, const Pose& pose);
  bool valid() const { return !vsky_.empty(); }
  const cv::Mat& vsky() const { return vsky_; }
  const cv::Mat& normals_world() const { return normals_; }
  const cv::Mat& depth() const { return depth_; }
  const Pose& pose() const { return pose_; }
  const NormalConfig& normal_config() const { return normal_config_; }
  // Whether `pose` is within the tolerances of the cached one (and the cache holds maps).
  bool pose_matches(const Pose& pose) const { return valid() && !pose_changed(pose); }
  int recomputations() const { return recomputations_; }  // from scratch
  int partial_updates() const { return partial_updates_; }
  const CacheUpdate& last_update() const { return last_; }

 private:
  bool pose_changed(const Pose& pose) const;
  cv::Mat changed_pixels(const cv::Mat& depth) const;
  void recompute(const cv::Mat& depth, const Pose& pose);
  CameraIntrinsics camera_;
  NormalConfig normal_config_;
  VskyConfig vsky_config_;
  CacheConfig cache_config_;
  cv::Mat depth_, normals_, vsky_;
  Pose pose_;
  std::unique_ptr<hemisphere::SkyViewField> field_;
  int recomputations_ = 0, partial_updates_ = 0;
  CacheUpdate last_;
};

// ----------------------------------------------------------- one whole frame
struct GeometryConfig {
  DisparityConfig disparity;
  NormalConfig normals;
  VskyConfig vsky;
  bool dense_vsky = false;  // without a cache: compute dense V_sky every frame (slow)
};

// Disparity (the frame's own when it carries one, else computed), depth,
// world points and normals; vsky from the cache (updated with this frame's
// depth, which should then be the static scene) or, with dense_vsky, computed.
FrameGeometry compute_geometry(const Frame& frame, const Rig& rig, const Pose& pose_this_frame,
                               const GeometryConfig& config, StaticGeometryCache* cache = nullptr);

// ---------------------------------------------------------- truth metrics
struct DisparityScore {
  double bad_pct = NAN;  // % of truth pixels with an estimate whose |error| > threshold
  double density = NAN;  // share of truth pixels that have an estimate
  std::size_t truth_pixels = 0;
};
// Truth disparity = fx * baseline / truth_depth (truth depth in metres, NaN/0 = none).
DisparityScore disparity_bad_pct_and_density(const cv::Mat& est_disparity, const cv::Mat& truth_depth_m,
                                             double fx, double baseline_m, double threshold_px = 2.0);
// Median angle (degrees) between estimated and truth normals where both exist.
double normal_median_error_deg(const cv::Mat& est_normals, const cv::Mat& truth_normals);
// Mean |est - truth| where both are finite (optionally only where mask != 0).
double vsky_mae(const cv::Mat& est, const cv::Mat& truth, const cv::Mat& mask = {});

// Decoders of the truth-v1 PNGs (as cv::imread(..., IMREAD_UNCHANGED) returns them).
cv::Mat decode_truth_depth_mm(const cv::Mat& depth_mm_u16);  // metres, NaN where 0
cv::Mat decode_truth_normal(const cv::Mat& normal_bgr_u16);  // CV_32FC3 ENU (x=E,y=N,z=U), NaN where 0,0,0
cv::Mat decode_truth_vsky(const cv::Mat& vsky_u16);          // [0,1]

}  // namespace probeless

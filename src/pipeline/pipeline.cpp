// Pipeline: one frame through every stage, in order, with per-stage timings.
//
//   linearise -> disparity -> depth/points/normals -> static V_sky (cached)
//   -> sun -> shadow differencing -> samples (hemisphere gather) -> estimate
#include "probeless/pipeline.hpp"

#include "pipeline/gather_maps.hpp"
#include "pipeline/sample_builder.hpp"
#include "pipeline/static_depth.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/pose.hpp"
#include "probeless/stage_configs.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <optional>

namespace probeless {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Checks what the stages downstream rely on; returns "" when the frame is usable.
std::string check_frame(const Frame& f, const Rig& rig) {
  const cv::Size expected(rig.camera.width, rig.camera.height);
  if (f.left.empty() || f.right.empty())
    return "frame " + std::to_string(f.index) + ": missing left or right image";
  if (f.left.size() != expected || f.right.size() != expected)
    return "frame " + std::to_string(f.index) + ": image size differs from the rig's " +
           std::to_string(expected.width) + "x" + std::to_string(expected.height);
  if (f.left.type() != f.right.type() || f.left.channels() != 3 ||
      (f.left.depth() != CV_8U && f.left.depth() != CV_16U && f.left.depth() != CV_32F))
    return "frame " + std::to_string(f.index) + ": expected two RGB images of one 8-, 16-bit or float type";
  if (!f.disparity.empty() && (f.disparity.size() != expected || f.disparity.type() != CV_32FC1))
    return "frame " + std::to_string(f.index) + ": disparity must be CV_32F of the image size";
  if ((f.pan_deg && !std::isfinite(*f.pan_deg)) || (f.tilt_deg && !std::isfinite(*f.tilt_deg)))
    return "frame " + std::to_string(f.index) + ": pan/tilt angle is not finite";
  return "";
}

// Median luminance of usable linear pixels (subsampled): the exposure level the
// published irradiance follows, and the frame's median colour.
ExposureInput exposure_of(const LinearImage& img) {
  std::vector<float> lum;
  std::vector<cv::Vec3f> rgb;
  const int step = 4;
  for (int y = 0; y < img.rgb.rows; y += step) {
    const auto* p = img.rgb.ptr<cv::Vec3f>(y);
    const auto* f = img.flags.ptr<std::uint8_t>(y);
    for (int x = 0; x < img.rgb.cols; x += step) {
      if (f[x] != 0) continue;
      lum.push_back(0.2126f * p[x][0] + 0.7152f * p[x][1] + 0.0722f * p[x][2]);
      rgb.push_back(p[x]);
    }
  }
  ExposureInput e;
  if (lum.empty()) return e;
  const std::size_t mid = lum.size() / 2;
  std::nth_element(lum.begin(), lum.begin() + static_cast<long>(mid), lum.end());
  e.level = lum[mid];
  cv::Vec3d med;
  for (int c = 0; c < 3; ++c) {
    std::vector<float> ch(rgb.size());
    for (std::size_t i = 0; i < rgb.size(); ++i) ch[i] = rgb[i][c];
    std::nth_element(ch.begin(), ch.begin() + static_cast<long>(mid), ch.end());
    med[c] = ch[mid];
  }
  e.frame_median = med;
  return e;
}

// Mean linear colour of the usable pixels whose world normal is within 30 deg
// of up (subsampled): the visible ground, whose upwelling light the SH carry
// below the horizon. NaN when no such pixel is in view.
cv::Vec3d ground_mean_of(const LinearImage& img, const cv::Mat& normals_world) {
  const double min_up = std::cos(30.0 * CV_PI / 180.0);
  cv::Vec3d sum(0, 0, 0);
  long n = 0;
  const int step = 4;
  for (int y = 0; y < img.rgb.rows && y < normals_world.rows; y += step) {
    const auto* p = img.rgb.ptr<cv::Vec3f>(y);
    const auto* f = img.flags.ptr<std::uint8_t>(y);
    const auto* nw = normals_world.ptr<cv::Vec3f>(y);
    for (int x = 0; x < img.rgb.cols && x < normals_world.cols; x += step) {
      if (f[x] != 0 || !(nw[x][2] >= min_up)) continue;  // NaN normals fail the test
      sum += cv::Vec3d(p[x][0], p[x][1], p[x][2]);
      ++n;
    }
  }
  if (n == 0) return {NAN, NAN, NAN};
  return sum / static_cast<double>(n);
}

bool same_angles(const std::optional<double>& a, const std::optional<double>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::abs(*a - *b) < 1e-6;
}

}  // namespace

struct Pipeline::Impl {
  Rig rig;
  PipelineConfig config;
  ResponseConfig response;
  DisparityConfig disparity;
  NormalConfig normals;
  SampleBuilderConfig samples;
  SolarOptions solar;
  PanTiltCalibration pan_tilt;
  StaticGeometryCache vsky_cache;
  StaticDepthModel static_depth;
  ShadowDetector shadows;
  IlluminationEstimator estimator;
  GatherHistory history;
  std::optional<double> last_pan, last_tilt;
  bool have_frame = false;
  Illumination last;

  Impl(const Rig& r, const PipelineConfig& c)
      : rig(r),
        config(c),
        vsky_cache(r.camera, normal_config(c), vsky_config(c)),
        shadows(shadow_config(c)),
        estimator(estimator_config(c)),
        history(8, (c.shadow_lag_s + c.shadow_lag_tolerance_s) / 8.0) {
    apply(c);
  }

  void apply(const PipelineConfig& c) {
    validate(c);
    config = c;
    response = response_config(c);
    disparity = disparity_config(c);
    normals = normal_config(c);
    samples = {c.max_votes, c.indirect_light, gather_config(c)};
    solar = solar_options(c);
    pan_tilt.pan_offset_deg = c.pan_offset_deg;
    pan_tilt.tilt_offset_deg = c.tilt_offset_deg;
    pan_tilt.pan_axis_tilt_east_deg = c.pan_axis_tilt_east_deg;
    pan_tilt.pan_axis_tilt_north_deg = c.pan_axis_tilt_north_deg;
    pan_tilt.tilt_axis_yaw_deg = c.tilt_axis_yaw_deg;
    pan_tilt.tilt_axis_roll_deg = c.tilt_axis_roll_deg;
  }

  // The frame's disparity: the camera's when supplied and allowed, else computed.
  cv::Mat disparity_of(const Frame& f) const {
    const bool supplied = !f.disparity.empty();
    if (config.disparity_source == "camera") {
      if (!supplied)
        throw std::runtime_error("disparity.source = \"camera\" but the frame carries no disparity");
      return f.disparity;
    }
    if (config.disparity_source == "auto" && supplied) return f.disparity;
    return compute_disparity(f.left, f.right, disparity);
  }

  FrameReport stale_report(const Frame& f, std::string warning) {
    FrameReport r;
    r.illumination = last;
    r.illumination.frame_index = f.index;
    r.illumination.t = f.t;
    r.illumination.stale = true;
    if (have_frame) r.illumination.age_s = seconds_between(last.t, f.t) + last.age_s;
    r.warning = std::move(warning);
    return r;
  }

  // A moving object is in view when its depth change covers at least this
  // fraction of the frame (0.05 %: 150 px at 640x480, a walker's head at 30 m);
  // stereo noise alone is filtered out by the detector's hysteresis.
  static constexpr double kMovingObjectFraction = 5e-4;
  static ShadowEvidence evidence_of(const ShadowFrameResult& shadow) {
    ShadowEvidence e;
    e.compared = shadow.compared;
    const double pixels = static_cast<double>(shadow.moving.total());
    e.moving_object = shadow.compared && pixels > 0 &&
                      static_cast<double>(shadow.counts.moving) >= kMovingObjectFraction * pixels;
    return e;
  }

  FrameReport process(const Frame& f) {
    if (std::string problem = check_frame(f, rig); !problem.empty()) return stale_report(f, problem);
    FrameReport report;
    auto& ms = report.timings_ms;
    const auto t_total = Clock::now();

    // Pose: a pan/tilt move invalidates every comparison across it, and so
    // does a gap in the stream (a reconnected camera may have moved or changed).
    const Pose pose = pose_at(rig.pose, f.pan_deg, f.tilt_deg, pan_tilt, config.north_offset_deg);
    if (have_frame &&
        (f.after_gap || !same_angles(f.pan_deg, last_pan) || !same_angles(f.tilt_deg, last_tilt))) {
      shadows.reset();
      history.clear();
      static_depth.reset();
    }
    last_pan = f.pan_deg;
    last_tilt = f.tilt_deg;

    auto t = Clock::now();
    const LinearImage linear = linearise(f.left, rig.camera.response, response);
    ms["linearise"] = ms_since(t);

    t = Clock::now();
    cv::Mat disp = disparity_of(f);
    ms["disparity"] = ms_since(t);

    t = Clock::now();
    const cv::Mat depth = depth_from_disparity(disp, rig.camera);
    const cv::Mat normals_world = estimate_normals(depth, rig.camera, pose, normals);
    ms["geometry"] = ms_since(t);

    t = Clock::now();
    // The static scene's depth (without the people walking through it): the
    // cached V_sky is computed on it, and shadow detection tells the moving
    // object by it.
    const cv::Mat& depth_static = static_depth.update(depth, f.t);
    if (config.vsky_update == "every_frame") {
      vsky_cache = StaticGeometryCache(rig.camera, normals, vsky_config(config));
      vsky_cache.update(depth, pose);
    } else {
      vsky_cache.update(depth_static, pose);
    }
    ms["vsky"] = ms_since(t);

    t = Clock::now();
    const SolarPosition sun = solar_position(rig.site, f.t, solar);
    ms["sun"] = ms_since(t);

    t = Clock::now();
    const ShadowFrameResult shadow = shadows.process(
        f.t, f.index, linear, disp,
        depth_static.empty() ? cv::Mat() : disparity_from_depth(depth_static, rig.camera), f.right);
    ms["shadow"] = ms_since(t);

    t = Clock::now();
    GatherMaps now = make_gather_maps(f.index, f.t, config.gather_scale, rig.camera, pose, depth,
                                      normals_world, linear.rgb);
    std::vector<ShadowSample> batch;
    if (shadow.compared && !shadow.observations.empty()) {
      const GatherMaps* lit =
          history.find(shadow.reference_index, shadow.reference_t, config.shadow_lag_tolerance_s);
      batch = build_samples(shadow, normals_world, now, lit, samples);
    }
    history.push(std::move(now));
    ms["samples"] = ms_since(t);

    t = Clock::now();
    SunInput sun_in;
    sun_in.direction_enu = sun.direction_enu;
    sun_in.above_horizon = sun.above_horizon;
    sun_in.azimuth_deg = sun.azimuth_deg;
    sun_in.elevation_deg = sun.elevation_deg;
    sun_in.R_world_from_camera = pose.R_world_from_camera;
    ExposureInput exposure = exposure_of(linear);
    exposure.ground_mean = ground_mean_of(linear, normals_world);
    report.illumination = estimator.update(f.t, f.index, batch, sun_in, exposure, evidence_of(shadow));
    ms["estimate"] = ms_since(t);
    ms["total"] = ms_since(t_total);

    if (config.keep_scene && vsky_cache.valid()) report.scene = snapshot_of(f, linear, pose);
    last = report.illumination;
    have_frame = true;
    geometry.disparity = disp;
    geometry.depth = depth;
    geometry.normals_world = normals_world;
    geometry.vsky = vsky_cache.vsky();
    last_shadow = shadow;
    return report;
  }

  // Copies of the static maps: the cache updates its own in place.
  std::shared_ptr<const SceneSnapshot> snapshot_of(const Frame& f, const LinearImage& linear,
                                                   const Pose& pose) {
    auto snap = std::make_shared<SceneSnapshot>();
    snap->frame_index = f.index;
    snap->left_encoded = f.left;
    snap->linear_rgb = linear.rgb;
    snap->depth = vsky_cache.depth().clone();
    snap->normals_world = vsky_cache.normals_world().clone();
    snap->vsky = vsky_cache.vsky().clone();
    snap->camera = rig.camera;
    snap->pose = pose;
    return snap;
  }

  FrameGeometry geometry;
  ShadowFrameResult last_shadow;
};

Pipeline::Pipeline(const Rig& rig, const PipelineConfig& config)
    : impl_(std::make_unique<Impl>(rig, config)) {}
Pipeline::~Pipeline() = default;

FrameReport Pipeline::process(const Frame& frame) {
  try {
    return impl_->process(frame);
  } catch (const std::exception& e) {
    // A stage refused this frame's content: the daemon goes on with the next.
    return impl_->stale_report(frame, "frame " + std::to_string(frame.index) + ": " + e.what());
  }
}

std::string Pipeline::reconfigure(const PipelineConfig& config) {
  validate(config);
  const PipelineConfig old = impl_->config;
  impl_->apply(config);
  std::string reset;
  if (old.shadow_lag_s != config.shadow_lag_s ||
      old.shadow_lag_tolerance_s != config.shadow_lag_tolerance_s) {
    impl_->shadows = ShadowDetector(shadow_config(config));
    impl_->history = GatherHistory(8, (config.shadow_lag_s + config.shadow_lag_tolerance_s) / 8.0);
    reset += "shadow history reset; ";
  }
  if (old.vsky_directions != config.vsky_directions || old.vsky_steps != config.vsky_steps ||
      old.vsky_max_distance_m != config.vsky_max_distance_m ||
      old.normal_max_radius != config.normal_max_radius ||
      old.normal_gravity_snap_deg != config.normal_gravity_snap_deg) {
    impl_->vsky_cache = StaticGeometryCache(impl_->rig.camera, normal_config(config), vsky_config(config));
    reset += "sky view factor cache recomputed; ";
  }
  // A new estimator config clears the evidence window and the held estimate
  // (they were gathered under the old knobs); an unchanged one must not.
  const EstimatorConfig estimator = estimator_config(config);
  if (!(estimator == estimator_config(old))) {
    impl_->estimator.set_config(estimator);
    reset += "estimator evidence and held estimate reset; ";
  }
  return reset;
}

const Rig& Pipeline::rig() const { return impl_->rig; }
const FrameGeometry& Pipeline::last_geometry() const { return impl_->geometry; }
const ShadowFrameResult& Pipeline::last_shadows() const { return impl_->last_shadow; }

}  // namespace probeless

// Pipeline: one frame through every stage, with per-stage timings. The work
// splits where the state begins:
//
//   prepare (needs only the frame, thread-safe):
//     linearise -> disparity -> depth, normals -> sun -> exposure -> gather maps
//   finish (carries state from frame to frame, in frame order):
//     static depth -> search range -> shadow differencing -> samples -> estimate
//   and beside finish, on a thread of its own: the static scene's normals and
//   V_sky (static_scene_updates.hpp), which a frame reports from the update
//   started at least kStaticSceneLag frames and [pipeline.vsky] join_after_s
//   of frame time before it (the first frame waits for its own)
//
// so the next frames can be prepared while the current one finishes
// (pipeline_runner.hpp), and Pipeline::process is prepare then finish.
//
// The one thing prepare takes from the state is the disparity search range
// (search_range.hpp), and it takes it with a lag of two frames: frame n
// searches the range the static scene needed after frame n - 2 finished. With
// two frames in flight that range is always known when frame n starts, so the
// lag costs no waiting, and the reports are the same however many frames are
// in flight.
#include "probeless/pipeline.hpp"

#include "pipeline/frame_measures.hpp"
#include "pipeline/gather_maps.hpp"
#include "pipeline/sample_builder.hpp"
#include "pipeline/search_range.hpp"
#include "pipeline/stage_timer.hpp"
#include "pipeline/static_depth.hpp"
#include "pipeline/static_scene_updates.hpp"
#include "probeless/mat_pool.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/pose.hpp"
#include "probeless/stage_configs.hpp"

#include <opencv2/imgproc.hpp>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace probeless {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

bool same_angles(const std::optional<double>& a, const std::optional<double>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::abs(*a - *b) < 1e-6;
}

// The knobs as each stage takes them, derived once per configuration. A frame
// being prepared keeps the settings it started with while reconfigure()
// installs new ones.
struct PipelineSettings {
  explicit PipelineSettings(const PipelineConfig& c)
      : config(c),
        response(response_config(c)),
        disparity(disparity_config(c)),
        normals(normal_config(c)),
        samples{c.max_votes, c.indirect_light, gather_config(c)},
        solar(solar_options(c)),
        pan_tilt(pan_tilt_calibration(c)) {
    samples.occluder_unsunlit = c.occluder_unsunlit;
  }
  PipelineConfig config;
  ResponseConfig response;
  DisparityConfig disparity;
  NormalConfig normals;
  SampleBuilderConfig samples;
  SolarOptions solar;
  PanTiltCalibration pan_tilt;
};

// A moving object is in view when its depth change covers at least this
// fraction of the frame (0.05 %: 150 px at 640x480, a walker's head at 30 m);
// stereo noise alone is filtered out by the detector's hysteresis.
constexpr double kMovingObjectFraction = 5e-4;

// Frames at least between the start of a static scene update and the frame
// that joins it (static_scene_updates.hpp; join_after_s sets the frame time):
// two frames' finishing steps and one frame's
// preparation run while it does, so a burst of changed static depth (a parked
// car, a revealed background) is spread over them instead of holding up one.
constexpr int kStaticSceneLag = 2;

ShadowEvidence evidence_of(const ShadowFrameResult& shadow) {
  ShadowEvidence e;
  e.compared = shadow.compared;
  const double pixels = static_cast<double>(shadow.moving.total());
  e.moving_object = shadow.compared && pixels > 0 &&
                    static_cast<double>(shadow.counts.moving) >= kMovingObjectFraction * pixels;
  return e;
}

SunInput sun_input_of(const SolarPosition& sun, const Pose& pose) {
  SunInput in;
  in.direction_enu = sun.direction_enu;
  in.above_horizon = sun.above_horizon;
  in.azimuth_deg = sun.azimuth_deg;
  in.elevation_deg = sun.elevation_deg;
  in.R_world_from_camera = pose.R_world_from_camera;
  return in;
}

// The lit frames' gather maps. A frame's shadow reference lies within
// lag_tolerance_s of lag_s before it, and the history returns an entry within
// lag_tolerance_s of the reference: an entry more than lag_s + 2
// lag_tolerance_s older than the newest is never returned again.
GatherHistory gather_history(const PipelineConfig& c) {
  return GatherHistory(8, (c.shadow_lag_s + c.shadow_lag_tolerance_s) / 8.0,
                       c.shadow_lag_s + 2 * c.shadow_lag_tolerance_s);
}

}  // namespace

// Frames in flight allocate and free maps of 0.3-4 MB on several threads
// (the frames' own, the static scene's, OpenCV's workers). glibc raises its
// mmap threshold to the size of every large block freed, after which such
// maps come from per-thread arenas that keep the freed memory: +20-30 MB of
// peak RSS over a replay. A fixed threshold returns each map to the system
// when it is freed, and two arenas bound what the small allocations keep.
void bound_heap_growth() {
#if defined(__GLIBC__)
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
    mallopt(M_ARENA_MAX, 2);
  });
#endif
}

// Everything of a frame that needs only the frame itself.
struct PreparedFrame {
  Frame frame;
  std::string problem;   // non-empty: the frame yields a stale report saying this
  bool checked = false;  // the frame passed check_frame (its pose counts even if a stage failed)
  std::shared_ptr<const PipelineSettings> settings;
  Pose pose;
  LinearImage linear;
  cv::Mat disparity, depth, normals_world;
  SolarPosition sun;
  ExposureInput exposure;
  GatherMaps gather;
  int search_px = 0;  // the disparity search range used (full-resolution px)
  StageTimings timings_ms;
  double prepare_ms = 0;  // wall time of prepare(), part of the frame's "total"
};

namespace {

// The frame's disparity: the camera's when supplied and allowed, else computed
// over search_px.
cv::Mat disparity_of(const Frame& f, const PipelineSettings& s, int search_px) {
  const bool supplied = !f.disparity.empty();
  if (s.config.disparity_source == "camera") {
    if (!supplied)
      throw std::runtime_error("disparity.source = \"camera\" but the frame carries no disparity");
    return f.disparity;
  }
  if (s.config.disparity_source == "auto" && supplied) return f.disparity;
  DisparityConfig d = s.disparity;
  d.num_disparities = std::min(d.num_disparities, search_px);
  return compute_disparity(f.left, f.right, d);
}

// A frame's linear image and gather maps outlive it (the shadow detector's and
// the gather history's frames, scene snapshots), so they come from a pool that
// hands out only buffers no one holds any more; so do the shadow detector's
// result maps. Bounds what the pool keeps: the shadow detector's 16 buffered
// frames (rgb and flags), the gather history's 8 (three maps each), the
// frames in flight, and the shadow maps (four) of the last frame's result,
// of the one being made and of one in between.
constexpr std::size_t kPooledBuffers = 84;

void prepare_stages(PreparedFrame& p, const Rig& rig, MatPool& buffers) {
  const Frame& f = p.frame;
  const PipelineSettings& s = *p.settings;
  auto& ms = p.timings_ms;
  p.pose = pose_at(rig.pose, f.pan_deg, f.tilt_deg, s.pan_tilt, s.config.north_offset_deg);
  {
    StageTimer timer(ms, "linearise");
    p.linear.rgb = buffers.take(f.left.size(), CV_32FC3);
    p.linear.flags = buffers.take(f.left.size(), CV_8UC1);
    linearise_into(f.left, rig.camera.response, s.response, p.linear);
  }
  {
    StageTimer timer(ms, "disparity");
    p.disparity = disparity_of(f, s, p.search_px);
  }
  {
    StageTimer timer(ms, "geometry");
    p.depth = depth_from_disparity(p.disparity, rig.camera, buffers.take(p.disparity.size(), CV_32F));
    p.normals_world =
        estimate_normals(p.depth, rig.camera, p.pose, s.normals, buffers.take(p.depth.size(), CV_32FC3));
  }
  {
    StageTimer timer(ms, "sun");
    p.sun = solar_position(rig.site, f.t, s.solar);
  }
  {
    StageTimer timer(ms, "exposure");
    p.exposure = exposure_of(p.linear);
    p.exposure.ground_mean = ground_mean_of(p.linear, p.normals_world);
    p.exposure.camera_exposure = relative_exposure(f.exposure);
  }
  {
    StageTimer timer(ms, "gather");
    p.gather = make_gather_maps(f.index, f.t, s.config.gather_scale, rig.camera, p.pose, p.depth,
                                p.normals_world, p.linear.rgb, &buffers);
  }
}

}  // namespace

struct Pipeline::Impl {
  Rig rig;
  StaticSceneUpdates static_scene;
  StaticDepthModel static_depth;
  // prepare() is const but takes from it (thread-safe); so does the shadow detector.
  std::shared_ptr<MatPool> buffers = std::make_shared<MatPool>(kPooledBuffers);
  ShadowDetector shadows;
  IlluminationEstimator estimator;
  GatherHistory history;
  std::optional<double> last_pan, last_tilt;
  bool have_frame = false;
  Illumination last;
  FrameGeometry geometry;
  ShadowFrameResult last_shadow;
  SearchRange search;
  SampleScratch sample_scratch;  // the samples' map buffers, kept from frame to frame (finishing thread)

  Impl(const Rig& r, const PipelineConfig& c)
      : rig(r),
        static_scene(StaticGeometryCache(r.camera, normal_config(c), vsky_config(c)), kStaticSceneLag,
                     c.vsky_min_interval_s, c.vsky_join_after_s),
        static_depth(StaticDepthConfig{}, r.camera.fx * r.camera.baseline_m),
        shadows(shadow_config(c), buffers),
        estimator(estimator_config(c)),
        history(gather_history(c)),
        search(c.num_disparities) {
    apply(c);
  }

  void apply(const PipelineConfig& c) {
    validate(c);
    auto next = std::make_shared<const PipelineSettings>(c);
    std::lock_guard lock(settings_mutex);
    settings_ = std::move(next);
  }

  std::shared_ptr<const PipelineSettings> settings() const {
    std::lock_guard lock(settings_mutex);
    return settings_;
  }
  const PipelineConfig& config() const { return settings_->config; }  // the finishing thread's view

  std::shared_ptr<PreparedFrame> prepare(const Frame& f, std::uint64_t sequence) const {
    const auto start = Clock::now();
    auto p = std::make_shared<PreparedFrame>();
    p->frame = f;
    p->settings = settings();
    const int max_px = p->settings->disparity.num_disparities;
    p->search_px = p->settings->config.adaptive_range ? search_range_for(f, sequence, max_px) : max_px;
    p->problem = check_frame(f, rig);
    if (p->problem.empty()) {
      p->checked = true;
      try {
        prepare_stages(*p, rig, *buffers);
      } catch (const std::exception& e) {
        // A stage refused this frame's content: the daemon goes on with the next.
        p->problem = "frame " + std::to_string(f.index) + ": " + e.what();
      }
    }
    p->prepare_ms = ms_since(start);
    return p;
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

  // A pan/tilt move invalidates every comparison across it, and so does a gap
  // in the stream (a reconnected camera may have moved or changed).
  void follow_pose(const Frame& f) {
    if (have_frame &&
        (f.after_gap || !same_angles(f.pan_deg, last_pan) || !same_angles(f.tilt_deg, last_tilt))) {
      shadows.reset();
      history.clear();
      static_depth.reset();
      static_scene.reset();  // the next frame computes the new view's maps at once
      search.reset(settings_->disparity.num_disparities);
    }
    last_pan = f.pan_deg;
    last_tilt = f.tilt_deg;
  }

  // The search range after the frames before `sequence - 1` finished (waits
  // for them), or the whole range when this frame is not at that frame's pose.
  int search_range_for(const Frame& f, std::uint64_t sequence, int max_px) const {
    const std::uint64_t after = sequence >= 1 ? sequence - 1 : 0;
    std::unique_lock lock(range_mutex);
    range_cv.wait(lock, [&] { return finished >= after; });
    for (const RangeAfter& r : ranges)
      if (r.finished == after) {
        const bool same_pose =
            r.has_frame && !f.after_gap && same_angles(f.pan_deg, r.pan) && same_angles(f.tilt_deg, r.tilt);
        return same_pose ? std::min(r.range_px, max_px) : max_px;
      }
    return max_px;  // not kept (a sequence far behind): search everything
  }

  // After every finish, whatever its outcome: the range the next frames need.
  void publish_range() {
    {
      std::lock_guard lock(range_mutex);
      ++finished;
      ranges.push_back({finished, search.range_px(), have_frame, last_pan, last_tilt});
      while (ranges.size() > kRangesKept) ranges.pop_front();
    }
    range_cv.notify_all();
  }

  std::uint64_t frames_finished() const {
    std::lock_guard lock(range_mutex);
    return finished;
  }

  // The static scene's depth (without the people walking through it): the
  // static V_sky is computed on it, and shadow detection tells the moving
  // object by it. "vsky" times what this frame's thread spends on the static
  // maps: starting or joining an update, or all of it for the first frame and
  // with vsky_update = "every_frame" (this frame's own depth, from scratch).
  void update_static_scene(const PreparedFrame& p, StageTimings& ms) {
    StageTimer timer(ms, "vsky");
    const cv::Mat& depth_static = static_depth.update(p.depth, p.frame.t);
    if (config().vsky_update == "every_frame") {
      static_scene.reset(StaticGeometryCache(rig.camera, settings_->normals, vsky_config(config())));
      static_scene.frame(p.depth, p.pose, p.frame.t);
    } else {
      static_scene.frame(depth_static, p.pose, p.frame.t);
    }
  }

  // The disparity range the next frames search, from the static scene and
  // this frame (only for disparity this pipeline computes).
  void follow_search_range(const PreparedFrame& p, const cv::Mat& disparity_static, StageTimings& ms) {
    StageTimer timer(ms, "range");
    const std::string& source = config().disparity_source;
    if (source == "camera" || (source == "auto" && !p.frame.disparity.empty())) return;
    search.update(p.disparity, p.search_px, disparity_static);
  }

  ShadowFrameResult detect_shadows(const PreparedFrame& p, const cv::Mat& disparity_static,
                                   StageTimings& ms) {
    StageTimer timer(ms, "shadow");
    // The right view tells non-Lambertian surfaces; the camera's own exposure,
    // when it says it, is the gain between the compared frames.
    return shadows.process(p.frame.t, p.frame.index, p.linear, p.disparity, disparity_static, p.frame.right,
                           relative_exposure(p.frame.exposure));
  }

  // Samples at the verified shadow pixels, gathered in this frame's geometry
  // and in that of the lit reference frame.
  std::vector<ShadowSample> sample(PreparedFrame& p, const ShadowFrameResult& shadow, StageTimings& ms) {
    StageTimer timer(ms, "samples");
    std::vector<ShadowSample> batch;
    if (shadow.compared && !shadow.observations.empty()) {
      const GatherMaps* lit =
          history.find(shadow.reference_index, shadow.reference_t, config().shadow_lag_tolerance_s);
      // The moving object under the light last estimated (the previous frame's k).
      batch = build_samples(shadow, p.normals_world, p.gather, lit, settings_->samples,
                            occluder_light_of(last, p.sun.direction_enu), &sample_scratch);
    }
    history.push(std::move(p.gather));
    return batch;
  }

  FrameReport finish(PreparedFrame& p) {
    const auto start = Clock::now();
    if (p.checked) follow_pose(p.frame);
    if (!p.problem.empty()) return stale_report(p.frame, p.problem);
    FrameReport report;
    report.timings_ms = p.timings_ms;
    auto& ms = report.timings_ms;
    update_static_scene(p, ms);
    // Made by the model in its update (disparity_from_depth's values, no new map).
    const cv::Mat& disparity_static = static_depth.disparity();
    follow_search_range(p, disparity_static, ms);
    ShadowFrameResult shadow = detect_shadows(p, disparity_static, ms);
    const std::vector<ShadowSample> batch = sample(p, shadow, ms);
    {
      StageTimer timer(ms, "estimate");
      report.illumination = estimator.update(p.frame.t, p.frame.index, batch, sun_input_of(p.sun, p.pose),
                                             p.exposure, evidence_of(shadow));
    }
    if (config().keep_scene && static_scene.maps().valid()) report.scene = snapshot_of(p);
    last = report.illumination;
    have_frame = true;
    geometry.disparity = p.disparity;
    geometry.depth = p.depth;
    geometry.normals_world = p.normals_world;
    geometry.vsky = static_scene.maps().vsky;
    geometry.disparity_search_px = p.search_px;
    // The frame before's maps go back to the pool once no one else holds them.
    last_shadow = std::move(shadow);
    ms["total"] = p.prepare_ms + ms_since(start);
    return report;
  }

  // The static maps are shared, not copied: no update edits them once made.
  std::shared_ptr<const SceneSnapshot> snapshot_of(const PreparedFrame& p) {
    auto snap = std::make_shared<SceneSnapshot>();
    snap->frame_index = p.frame.index;
    snap->left_encoded = p.frame.left;
    snap->linear_rgb = p.linear.rgb;
    const StaticSceneMaps& maps = static_scene.maps();
    snap->depth = maps.depth;
    snap->normals_world = maps.normals_world;
    snap->vsky = maps.vsky;
    snap->camera = rig.camera;
    snap->pose = p.pose;
    return snap;
  }

 private:
  mutable std::mutex settings_mutex;
  std::shared_ptr<const PipelineSettings> settings_;

  // The search range after each of the last finishes, for the frames being prepared.
  struct RangeAfter {
    std::uint64_t finished = 0;  // frames finished when it was published
    int range_px = 0;
    bool has_frame = false;  // a frame had been processed (else: search everything)
    std::optional<double> pan, tilt;
  };
  static constexpr std::size_t kRangesKept = 256;
  mutable std::mutex range_mutex;
  mutable std::condition_variable range_cv;
  std::uint64_t finished = 0;  // guarded by range_mutex
  std::deque<RangeAfter> ranges{RangeAfter{}};
};

Pipeline::Pipeline(const Rig& rig, const PipelineConfig& config)
    : impl_(std::make_unique<Impl>(rig, config)) {}
Pipeline::~Pipeline() = default;

std::shared_ptr<PreparedFrame> Pipeline::prepare(const Frame& frame, std::uint64_t sequence) const {
  return impl_->prepare(frame, sequence);
}

FrameReport Pipeline::finish(PreparedFrame& prepared) {
  FrameReport report;
  try {
    report = impl_->finish(prepared);
  } catch (const std::exception& e) {
    // A stage refused this frame's content: the daemon goes on with the next.
    report = impl_->stale_report(prepared.frame,
                                 "frame " + std::to_string(prepared.frame.index) + ": " + e.what());
  }
  impl_->publish_range();
  return report;
}

FrameReport Pipeline::process(const Frame& frame) { return finish(*prepare(frame, frames_finished())); }

std::uint64_t Pipeline::frames_finished() const { return impl_->frames_finished(); }

std::string Pipeline::reconfigure(const PipelineConfig& config) {
  validate(config);
  const PipelineConfig old = impl_->config();
  impl_->apply(config);
  impl_->search.reset(disparity_config(config).num_disparities);
  impl_->static_scene.set_min_interval_s(config.vsky_min_interval_s);
  impl_->static_scene.set_join_after_s(config.vsky_join_after_s);
  std::string reset;
  if (old.shadow_lag_s != config.shadow_lag_s ||
      old.shadow_lag_tolerance_s != config.shadow_lag_tolerance_s) {
    impl_->shadows = ShadowDetector(shadow_config(config), impl_->buffers);
    impl_->history = gather_history(config);
    reset += "shadow history reset; ";
  }
  if (old.vsky_directions != config.vsky_directions || old.vsky_steps != config.vsky_steps ||
      old.vsky_max_distance_m != config.vsky_max_distance_m ||
      old.normal_max_radius != config.normal_max_radius ||
      old.normal_gravity_snap_deg != config.normal_gravity_snap_deg) {
    impl_->static_scene.reset(
        StaticGeometryCache(impl_->rig.camera, normal_config(config), vsky_config(config)));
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
int Pipeline::threads() const { return impl_->settings()->config.threads; }
const FrameGeometry& Pipeline::last_geometry() const { return impl_->geometry; }
const ShadowFrameResult& Pipeline::last_shadows() const { return impl_->last_shadow; }

}  // namespace probeless

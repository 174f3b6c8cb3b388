// Internal: the static scene's normals and V_sky (StaticGeometryCache) brought
// up to date on a thread of their own, off the frames' critical path.
//
// Which maps a frame reports is fixed by the frame sequence alone, never by
// how fast the update ran, so every run of the same frames reports the same
// maps (sequential or overlapped, loaded machine or idle):
// - The first frame (and the first after reset()) has no maps: its update runs
//   at once and the frame waits for it.
// - Otherwise, when no update is in flight, frame t starts one with its own
//   static depth and pose, and the first frame at least `lag` frames and
//   `join_after_s` seconds of frame time after it joins it (waiting for it if
//   it is not done yet) and reports its maps; the frames before report the
//   maps of the update joined before. At most one update is in flight. The
//   join's delay is in frame time because an update's cost is wall time: on
//   a live stream frame time is wall time, so join_after_s is the time an
//   update is given before a frame waits for it, whatever the frame rate.
// - With a minimum interval, an update starts only when that much frame time
//   has passed since the last one started (the frame times are the frames'
//   own, so this too is the same in every run): the static scene changes over
//   seconds, and each update marches nearly every V_sky node again however
//   few pixels changed (docs/presets.md), so its cost is bounded per second.
// The static depth of the frames in between is not lost: the static depth
// model accumulates it, and the next update compares against what the cache
// last saw.
#pragma once

#include "probeless/geometry.hpp"
#include "probeless/pose.hpp"
#include "probeless/time.hpp"

#include <opencv2/core.hpp>

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>

namespace probeless {

// The maps one update left: shared, never edited afterwards (the cache makes
// new ones for each update), so a reader may keep them while the next update
// runs.
struct StaticSceneMaps {
  cv::Mat depth, normals_world, vsky;
  bool valid() const { return !vsky.empty(); }
};

class StaticSceneUpdates {
 public:
  // `lag` >= 1 frames and `join_after_s` >= 0 seconds of frame time (both)
  // between an update's start and the frame that joins it; updates start at
  // least `min_interval_s` >= 0 seconds of frame time apart.
  StaticSceneUpdates(StaticGeometryCache cache, int lag, double min_interval_s = 0, double join_after_s = 0);
  ~StaticSceneUpdates();
  StaticSceneUpdates(const StaticSceneUpdates&) = delete;
  StaticSceneUpdates& operator=(const StaticSceneUpdates&) = delete;

  // One frame's turn (frames in order, `t` its time): `static_depth` is
  // copied, so the caller may change it afterwards. Returns the maps this
  // frame reports.
  const StaticSceneMaps& frame(const cv::Mat& static_depth, const Pose& pose, TimePoint t = {});

  // Waits for an update in flight and forgets the maps: the next frame starts
  // afresh (a new pose, new knobs). With `cache`, the cache is replaced too.
  void reset();
  void reset(StaticGeometryCache cache);

  const StaticSceneMaps& maps() const { return maps_; }
  int lag() const { return lag_; }
  double min_interval_s() const { return min_interval_s_; }
  void set_min_interval_s(double seconds);
  double join_after_s() const { return join_after_s_; }
  void set_join_after_s(double seconds);

 private:
  bool interval_passed(TimePoint t) const;
  bool join_due(std::uint64_t n, TimePoint t) const;
  void start(cv::Mat depth, const Pose& pose);
  void join();  // waits for the update in flight and takes its maps
  void worker();
  StaticSceneMaps run_update(const cv::Mat& depth, const Pose& pose);

  StaticGeometryCache cache_;  // touched only by the update in flight, or with none in flight
  int lag_;
  double min_interval_s_;
  double join_after_s_;
  StaticSceneMaps maps_;      // what frames report
  std::uint64_t frames_ = 0;  // frames since the last reset
  std::uint64_t started_at_ = 0;
  TimePoint started_t_{};   // frame time of the last update's start (or of the first frame's)
  bool in_flight_ = false;  // an update was started and not joined (the frames' thread's view)

  // The hand-over to the worker thread.
  std::mutex mutex_;
  std::condition_variable cv_;
  bool has_job_ = false, done_ = false, stop_ = false;
  cv::Mat job_depth_;
  Pose job_pose_;
  StaticSceneMaps result_;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace probeless

#include "pipeline/static_scene_updates.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace probeless {

namespace {

double checked_seconds(double seconds, const char* what) {
  if (!(seconds >= 0) || !std::isfinite(seconds))
    throw std::invalid_argument(std::string("StaticSceneUpdates: ") + what +
                                " must be finite and >= 0 s, got " + std::to_string(seconds));
  return seconds;
}

}  // namespace

StaticSceneUpdates::StaticSceneUpdates(StaticGeometryCache cache, int lag, double min_interval_s,
                                       double join_after_s)
    : cache_(std::move(cache)), lag_(lag), min_interval_s_(0), join_after_s_(0) {
  if (lag < 1) throw std::invalid_argument("StaticSceneUpdates: lag must be at least one frame");
  set_min_interval_s(min_interval_s);
  set_join_after_s(join_after_s);
}

void StaticSceneUpdates::set_min_interval_s(double seconds) {
  min_interval_s_ = checked_seconds(seconds, "the minimum interval");
}

void StaticSceneUpdates::set_join_after_s(double seconds) {
  join_after_s_ = checked_seconds(seconds, "the join delay");
}

// Time running backwards (a replayed stream restarted) counts as passed.
bool StaticSceneUpdates::interval_passed(TimePoint t) const {
  const double since = seconds_between(started_t_, t);
  return since >= min_interval_s_ || since < 0;
}

// Frame `n` at time `t` joins the update in flight: both the frames and the
// frame time since its start have run out (time running backwards counts).
bool StaticSceneUpdates::join_due(std::uint64_t n, TimePoint t) const {
  if (!in_flight_ || n < started_at_ + static_cast<std::uint64_t>(lag_)) return false;
  const double since = seconds_between(started_t_, t);
  return since >= join_after_s_ || since < 0;
}

StaticSceneUpdates::~StaticSceneUpdates() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

StaticSceneMaps StaticSceneUpdates::run_update(const cv::Mat& depth, const Pose& pose) {
  cache_.update(depth, pose);
  // Shallow copies: the cache replaces its maps on the next update instead of
  // editing them.
  return StaticSceneMaps{cache_.depth(), cache_.normals_world(), cache_.vsky()};
}

const StaticSceneMaps& StaticSceneUpdates::frame(const cv::Mat& static_depth, const Pose& pose, TimePoint t) {
  const std::uint64_t n = frames_++;
  if (!maps_.valid() && !in_flight_) {
    maps_ = run_update(static_depth, pose);  // the first frame: nothing to report yet
    started_t_ = t;
    return maps_;
  }
  if (join_due(n, t)) join();
  if (!in_flight_ && interval_passed(t)) {
    started_at_ = n;
    started_t_ = t;
    start(static_depth.clone(), pose);
  }
  return maps_;
}

void StaticSceneUpdates::start(cv::Mat depth, const Pose& pose) {
  if (!thread_.joinable()) thread_ = std::thread([this] { worker(); });
  {
    std::lock_guard lock(mutex_);
    job_depth_ = std::move(depth);
    job_pose_ = pose;
    has_job_ = true;
    done_ = false;
  }
  in_flight_ = true;
  cv_.notify_all();
}

void StaticSceneUpdates::join() {
  if (!in_flight_) return;
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [&] { return done_; });
  in_flight_ = false;
  done_ = false;
  if (error_) {
    std::exception_ptr e = std::exchange(error_, nullptr);
    std::rethrow_exception(e);
  }
  maps_ = std::move(result_);
  result_ = {};
}

void StaticSceneUpdates::worker() {
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [&] { return has_job_ || stop_; });
    if (stop_) return;
    has_job_ = false;
    cv::Mat depth = std::move(job_depth_);
    const Pose pose = job_pose_;
    lock.unlock();
    StaticSceneMaps maps;
    std::exception_ptr error;
    try {
      maps = run_update(depth, pose);
    } catch (...) {
      error = std::current_exception();
    }
    depth.release();
    lock.lock();
    result_ = std::move(maps);
    error_ = error;
    done_ = true;
    cv_.notify_all();
  }
}

void StaticSceneUpdates::reset() {
  try {
    join();
  } catch (const std::exception&) {
    // The maps are being dropped: an update that failed has nothing to give.
  }
  maps_ = {};
  frames_ = 0;
}

void StaticSceneUpdates::reset(StaticGeometryCache cache) {
  reset();
  cache_ = std::move(cache);
}

}  // namespace probeless

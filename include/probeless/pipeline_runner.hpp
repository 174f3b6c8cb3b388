// Frames through the pipeline with several in flight: while one frame
// finishes (static depth, V_sky cache, shadow differencing, samples,
// estimate — the stages that carry state, one frame at a time, in frame
// order), the next ones are prepared on the other cores (linearise,
// disparity, depth, normals: work that needs only the frame). The reports
// are exactly those of Pipeline::process over the same frames, in order.
//
//   next() ──serial──> prepare ──parallel──> finish + sink ──serial, in order──>
//
// The daemon, `probeless replay`, `eval` and `bench` all run frames this way.
// run_jobs runs on threads of its own: a thread blocked in next() (a live
// source waiting for its camera) holds up no preparation.
#pragma once

#include "probeless/frame.hpp"
#include "probeless/pipeline.hpp"

#include <functional>
#include <memory>
#include <optional>

namespace probeless {

// The general form. Each job comes from `next` (called on one thread at a
// time; nullopt ends the run), goes through `prepare` (up to `threads` jobs at
// once, on any thread) and then through `finish` (one job at a time, in the
// order `next` produced them). threads = 1 runs each job to its end before
// asking for the next, on the calling thread. Returns when every job has
// finished; an exception from any step stops the run and is rethrown here.
void run_jobs(int threads, const std::function<std::shared_ptr<void>()>& next,
              const std::function<void(void*)>& prepare, const std::function<void(void*)>& finish);

template <class Job>
void run_jobs(int threads, const std::function<std::optional<Job>()>& next,
              const std::function<void(Job&)>& prepare, const std::function<void(Job&)>& finish) {
  run_jobs(
      threads,
      [&]() -> std::shared_ptr<void> {
        std::optional<Job> job = next();
        if (!job) return nullptr;
        return std::make_shared<Job>(std::move(*job));
      },
      [&](void* job) { prepare(*static_cast<Job*>(job)); },
      [&](void* job) { finish(*static_cast<Job*>(job)); });
}

// One report of run_frames, handed to its sink in frame order.
struct RunReport {
  const Frame& frame;
  FrameReport& report;
  // Wall-clock milliseconds from next() handing the frame over to its report
  // reaching the sink.
  double latency_ms;
};

// Every frame `next` yields (nullopt ends the run) through `pipeline`, with
// pipeline.threads() frames in flight; `sink` gets the reports in frame order,
// one at a time, right after the frame finished (so pipeline.last_geometry()
// and last_shadows() are that frame's while the sink runs).
void run_frames(Pipeline& pipeline, const std::function<std::optional<Frame>()>& next,
                const std::function<void(RunReport)>& sink);

}  // namespace probeless

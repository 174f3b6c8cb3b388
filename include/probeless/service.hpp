// The daemon's engine: a frame source, a processing function and a socket
// server on three threads joined by bounded queues:
//
//   capture thread  --frame_queue-->  processing  --report_queue-->  publish thread -> Server
//
// where processing keeps ServiceOptions::threads frames in flight
// (run_jobs, pipeline_runner.hpp).
//
// A full queue drops its oldest item (counted: STATUS dropped.capture /
// dropped.publish), so a slow stage costs frames, never memory. In lossless
// mode (replay at max rate) producers wait instead, so a replay is
// reproducible frame for frame.
//
// The processing function is injected (the Pipeline in probelessd, a fake in
// tests), so the transport can be tested independently of the estimator.
#pragma once

#include "probeless/frame_source.hpp"
#include "probeless/pipeline.hpp"
#include "probeless/publish.hpp"

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace probeless {

using ProcessFn = std::function<FrameReport(const Frame&)>;
// A frame's processing in two steps: the call does the work that needs only
// the frame and returns the rest. With ServiceOptions::threads > 1 the first
// step runs for the next frames while an earlier frame's rest runs; the rests
// run one at a time, in frame order (Pipeline::prepare / finish). `sequence`
// counts the frames handed over before this one; the call must not throw.
using StagedProcessFn = std::function<std::function<FrameReport()>(const Frame&, std::uint64_t sequence)>;

struct ServiceOptions {
  publish::ServerOptions server;
  std::size_t frame_queue = 4;
  std::size_t report_queue = 16;
  bool lossless = false;                   // block instead of dropping
  int threads = 1;                         // frames in flight in the processing step (StagedProcessFn)
  std::size_t wait_for_clients = 0;        // start capturing once this many clients watch
  std::function<void()> interrupt_source;  // wakes a blocked FrameSource::next() (stop)
  // Called by the processing thread at least every 100 ms while it is healthy (the watchdog).
  std::function<void()> heartbeat;
  // Frames the source could not deliver (STATUS source_errors).
  std::function<std::uint64_t()> source_errors;
  // The HTTP + WebSocket endpoint ([http]); none when empty.
  std::optional<publish::HttpOptions> http;
};

class Service {
 public:
  Service(std::unique_ptr<FrameSource> source, ProcessFn process, ServiceOptions options);
  Service(std::unique_ptr<FrameSource> source, StagedProcessFn process, ServiceOptions options);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Binds the sockets (throws std::runtime_error naming the address) and starts the threads.
  void start();
  // Stops capturing and processing at once and closes every connection.
  void stop();
  // Waits until the source has ended and its last report was published and
  // flushed to the clients (true), or the timeout passed (false).
  bool wait_finished(std::chrono::milliseconds timeout);
  bool finished() const;

  // Runs `task` in the processing step between two frames' ordered steps
  // (e.g. reconfiguring the pipeline), never while one runs.
  void run_between_frames(std::function<void()> task);
  void set_limits(const publish::ServerLimits& limits);

  publish::StatusInfo status() const;
  std::uint16_t tcp_port() const;
  std::uint16_t http_port() const;  // 0 without the HTTP endpoint
  // Non-empty when the source failed (threw); the daemon then exits 1.
  std::string source_error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace probeless

#include "probeless/service.hpp"

#include "probeless/bounded_queue.hpp"
#include "probeless/pipeline_runner.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

namespace probeless {
namespace {

using Clock = std::chrono::steady_clock;

struct CapturedFrame {
  Frame frame;
  Clock::time_point received;
};

// A frame on its way through the processing step.
struct ProcessingJob {
  CapturedFrame item;
  std::uint64_t sequence = 0;
  std::function<FrameReport()> finish;  // empty when the first step failed
  double prepare_ms = 0;
};

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

struct Service::Impl {
  Impl(std::unique_ptr<FrameSource> s, StagedProcessFn p, ServiceOptions o)
      : source(std::move(s)),
        process(std::move(p)),
        options(std::move(o)),
        description(source->describe()),
        frames(options.frame_queue),
        reports(options.report_queue),
        server(options.server, [this] { return status(); }) {
    if (options.http) http = std::make_unique<publish::HttpServer>(*options.http, server);
  }

  std::unique_ptr<FrameSource> source;
  StagedProcessFn process;
  ServiceOptions options;
  const std::string description;
  const Clock::time_point started_at = Clock::now();

  publish::BoundedQueue<CapturedFrame> frames;
  publish::BoundedQueue<publish::PublishedReport> reports;
  publish::Server server;
  std::unique_ptr<publish::HttpServer> http;
  std::thread capture_thread, processing_thread, publish_thread;
  std::atomic<bool> stopping{false};

  mutable std::mutex mutex;  // guards everything below
  std::condition_variable finished_cv;
  bool is_finished = false;
  std::string source_error;
  std::deque<Clock::time_point> recent;  // processing finish times, for fps
  double latency_ema_ms = 0;
  std::uint64_t captured = 0, processed = 0, published = 0, dropped_capture = 0, dropped_publish = 0;
  std::vector<std::function<void()>> tasks;
  // Held while a frame finishes and while tasks run: a reconfiguration never
  // runs in the middle of a frame's stateful step.
  std::mutex finishing;
  std::uint64_t sequence = 0;  // frames taken for processing (read by one thread at a time)

  void capture_loop();
  void processing_loop();
  std::optional<ProcessingJob> next_job();
  void prepare_job(ProcessingJob& job);
  void finish_job(ProcessingJob& job);
  void publish_loop();
  void run_tasks();
  publish::StatusInfo status() const;
};

void Service::Impl::capture_loop() {
  while (!stopping && server.watchers() < options.wait_for_clients)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  try {
    while (!stopping) {
      std::optional<Frame> frame = source->next();
      if (!frame) {
        const SourceState st = source->state();
        if (st == SourceState::Finished || stopping) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));  // disconnected / reconnecting
        continue;
      }
      CapturedFrame item{std::move(*frame), Clock::now()};
      {
        std::lock_guard lock(mutex);
        ++captured;
      }
      if (options.lossless) {
        frames.push_wait(std::move(item));
      } else if (frames.push_or_drop_oldest(std::move(item)) ==
                 publish::BoundedQueue<CapturedFrame>::Push::DroppedOldest) {
        std::lock_guard lock(mutex);
        ++dropped_capture;
      }
    }
  } catch (const std::exception& e) {
    spdlog::error("source {} failed: {}", description, e.what());
    std::lock_guard lock(mutex);
    source_error = e.what();
  }
  frames.close();
}

void Service::Impl::run_tasks() {
  std::vector<std::function<void()>> todo;
  {
    std::lock_guard lock(mutex);
    todo.swap(tasks);
  }
  if (todo.empty()) return;
  std::lock_guard lock(finishing);
  for (auto& t : todo) t();
}

// Waits for the next captured frame, running queued tasks and the watchdog's
// heartbeat at least every 100 ms meanwhile; nullopt once the capture ended.
std::optional<ProcessingJob> Service::Impl::next_job() {
  while (!stopping) {
    run_tasks();
    if (options.heartbeat) options.heartbeat();
    std::optional<CapturedFrame> item = frames.pop_for(std::chrono::milliseconds(100));
    if (item) return ProcessingJob{std::move(*item), sequence++, nullptr, 0};
    if (frames.closed_and_empty()) break;
  }
  return std::nullopt;
}

void Service::Impl::prepare_job(ProcessingJob& job) {
  const Clock::time_point t0 = Clock::now();
  try {
    job.finish = process(job.item.frame, job.sequence);
  } catch (const std::exception& e) {
    // The pipeline promises not to throw on bad frames; if it does, keep serving.
    spdlog::error("frame {}: processing failed: {}", job.item.frame.index, e.what());
  }
  job.prepare_ms = ms_between(t0, Clock::now());
}

void Service::Impl::finish_job(ProcessingJob& job) {
  if (!job.finish) return;
  run_tasks();
  const Clock::time_point t0 = Clock::now();
  publish::PublishedReport out;
  try {
    std::lock_guard lock(finishing);
    out.report = job.finish();
  } catch (const std::exception& e) {
    spdlog::error("frame {}: processing failed: {}", job.item.frame.index, e.what());
    return;
  }
  job.finish = nullptr;
  if (!out.report.warning.empty()) spdlog::warn("frame {}: {}", job.item.frame.index, out.report.warning);
  const Clock::time_point t1 = Clock::now();
  out.host_time = std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
  out.latency_ms = ms_between(job.item.received, t1);
  out.processing_ms = job.prepare_ms + ms_between(t0, t1);
  {
    std::lock_guard lock(mutex);
    ++processed;
    recent.push_back(t1);
    while (recent.size() > 32) recent.pop_front();
    latency_ema_ms = processed == 1 ? out.latency_ms : 0.9 * latency_ema_ms + 0.1 * out.latency_ms;
  }
  if (options.lossless) {
    reports.push_wait(std::move(out));
  } else if (reports.push_or_drop_oldest(std::move(out)) ==
             publish::BoundedQueue<publish::PublishedReport>::Push::DroppedOldest) {
    std::lock_guard lock(mutex);
    ++dropped_publish;
  }
}

void Service::Impl::processing_loop() {
  try {
    run_jobs<ProcessingJob>(
        options.threads, [this] { return next_job(); }, [this](ProcessingJob& job) { prepare_job(job); },
        [this](ProcessingJob& job) { finish_job(job); });
  } catch (const std::exception& e) {
    spdlog::error("processing stopped: {}", e.what());
  }
  reports.close();
}

void Service::Impl::publish_loop() {
  while (!stopping) {
    std::optional<publish::PublishedReport> r = reports.pop_for(std::chrono::milliseconds(100));
    if (!r) {
      if (reports.closed_and_empty()) break;
      continue;
    }
    if (http) http->publish(*r);
    server.publish(*r, options.lossless);
    std::lock_guard lock(mutex);
    ++published;
  }
  if (stopping) return;
  // The source ended: make sure the clients connected now get everything.
  if (!server.flush(std::chrono::seconds(5)))
    spdlog::warn("some clients did not take the last reports in 5 s");
  spdlog::info("source {} finished; {} frames published", description, published);
  std::lock_guard lock(mutex);
  is_finished = true;
  finished_cv.notify_all();
}

publish::StatusInfo Service::Impl::status() const {
  publish::StatusInfo s;
  s.source_state = source->state();
  s.source = description;
  if (options.source_errors) s.source_errors = options.source_errors();
  std::lock_guard lock(mutex);
  if (recent.size() >= 2) {
    const double span = std::chrono::duration<double>(recent.back() - recent.front()).count();
    // A source that stopped delivering has no current rate.
    const double idle = std::chrono::duration<double>(Clock::now() - recent.back()).count();
    if (span > 0 && idle < 2 * span) s.fps = static_cast<double>(recent.size() - 1) / span;
  }
  s.latency_ms = latency_ema_ms;
  s.frames_captured = captured;
  s.frames_processed = processed;
  s.frames_published = published;
  s.dropped_capture = dropped_capture;
  s.dropped_publish = dropped_publish;
  s.uptime_s = std::chrono::duration<double>(Clock::now() - started_at).count();
  return s;
}

Service::Service(std::unique_ptr<FrameSource> source, StagedProcessFn process, ServiceOptions options)
    : impl_(std::make_unique<Impl>(std::move(source), std::move(process), std::move(options))) {}

// A single-step process function: all of its work happens in the ordered step.
Service::Service(std::unique_ptr<FrameSource> source, ProcessFn process, ServiceOptions options)
    : Service(std::move(source),
              StagedProcessFn([process = std::make_shared<ProcessFn>(std::move(process))](
                                  const Frame& f, std::uint64_t) -> std::function<FrameReport()> {
                return [process, f] { return (*process)(f); };
              }),
              std::move(options)) {}

Service::~Service() { stop(); }

void Service::start() {
  impl_->server.start();
  if (impl_->http) impl_->http->start();
  impl_->publish_thread = std::thread([this] { impl_->publish_loop(); });
  impl_->processing_thread = std::thread([this] { impl_->processing_loop(); });
  impl_->capture_thread = std::thread([this] { impl_->capture_loop(); });
}

void Service::stop() {
  Impl& s = *impl_;
  s.stopping = true;
  if (s.options.interrupt_source) s.options.interrupt_source();
  s.frames.close();
  s.reports.close();
  for (std::thread* t : {&s.capture_thread, &s.processing_thread, &s.publish_thread})
    if (t->joinable()) t->join();
  if (s.http) s.http->stop();
  s.server.stop();
}

bool Service::wait_finished(std::chrono::milliseconds timeout) {
  std::unique_lock lock(impl_->mutex);
  return impl_->finished_cv.wait_for(lock, timeout, [&] { return impl_->is_finished; });
}

bool Service::finished() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->is_finished;
}

void Service::run_between_frames(std::function<void()> task) {
  std::lock_guard lock(impl_->mutex);
  impl_->tasks.push_back(std::move(task));
}

void Service::set_limits(const publish::ServerLimits& limits) { impl_->server.set_limits(limits); }

publish::StatusInfo Service::status() const {
  publish::StatusInfo s = impl_->status();
  s.clients = impl_->server.clients();
  s.watchers = impl_->server.watchers();
  return s;
}

std::uint16_t Service::tcp_port() const { return impl_->server.tcp_port(); }
std::uint16_t Service::http_port() const { return impl_->http ? impl_->http->port() : 0; }

std::string Service::source_error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->source_error;
}

}  // namespace probeless

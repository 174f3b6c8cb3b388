#include "encoder/encoder_angles.hpp"

#include "base/device_clock.hpp"

#include <ctime>

namespace probeless::drivers {
namespace {

// Edge times are CLOCK_MONOTONIC; samples are stamped in UTC by the offset
// between the two clocks when they are read (the host's clock, not the
// encoder's, is the reference; NTP slews reach it at once).
std::chrono::nanoseconds utc_minus_monotonic() {
  const auto now_utc =
      std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
  return now_utc.time_since_epoch() - std::chrono::nanoseconds(monotonic_ns());
}

TimePoint utc_at(std::int64_t monotonic_t_ns, std::chrono::nanoseconds offset) {
  return TimePoint(std::chrono::nanoseconds(monotonic_t_ns) + offset);
}

std::optional<double> angle_of(const QuadratureDecoder& d) {
  if (!d.certain()) return std::nullopt;
  return d.degrees();
}

}  // namespace

EncoderAngles::EncoderAngles(std::unique_ptr<EdgeReader> reader, std::optional<EncoderAxis> pan,
                             std::optional<EncoderAxis> tilt, std::chrono::nanoseconds hold)
    : reader_(std::move(reader)), hold_(hold) {
  const std::map<unsigned, bool> levels = reader_->initial_levels();
  auto level = [&](unsigned line) {
    const auto it = levels.find(line);
    return it != levels.end() && it->second;
  };
  auto make = [&](const std::optional<EncoderAxis>& w, std::optional<Axis>& out) {
    if (w) out.emplace(Axis{*w, QuadratureDecoder(w->decoder, level(w->line_a), level(w->line_b))});
  };
  make(pan, pan_);
  make(tilt, tilt_);
  thread_ = std::thread([this] { run(); });
}

EncoderAngles::~EncoderAngles() {
  stopping_ = true;
  thread_.join();
}

std::string EncoderAngles::describe() const { return "encoders on " + reader_->describe(); }

void EncoderAngles::feed(Axis& axis, const LineEdge& edge) {
  const EncoderAxis& w = axis.wiring;
  if (edge.offset == w.line_a)
    axis.decoder.on_edge({edge.t_ns, EncoderLine::A, edge.rising});
  else if (edge.offset == w.line_b)
    axis.decoder.on_edge({edge.t_ns, EncoderLine::B, edge.rising});
  else if (w.line_index && edge.offset == *w.line_index)
    axis.decoder.on_edge({edge.t_ns, EncoderLine::Index, edge.rising});
}

AngleSample EncoderAngles::sample_at(TimePoint t) const {
  AngleSample s;
  s.t = t;
  if (pan_) s.pan_deg = angle_of(pan_->decoder);
  if (tilt_) s.tilt_deg = angle_of(tilt_->decoder);
  return s;
}

// The angles change only at edges: each edge adds the angles before it (1 ns
// earlier) and after it, at its own time, so that the history, which
// interpolates between readings, holds them constant between edges and a
// frame gets the count at its time exactly. Each read adds them at the time
// of the read (nothing moved since the last edge).
void EncoderAngles::run() {
  while (!stopping_) {
    const std::vector<LineEdge> edges = reader_->wait(std::chrono::milliseconds(50));
    const std::chrono::nanoseconds offset = utc_minus_monotonic();
    std::lock_guard lock(mutex_);
    for (const LineEdge& e : edges) {
      const TimePoint t = utc_at(e.t_ns, offset);
      history_.add(sample_at(t - std::chrono::nanoseconds(1)));
      for (std::optional<Axis>* axis : {&pan_, &tilt_})
        if (*axis) feed(**axis, e);
      history_.add(sample_at(t));
    }
    const std::int64_t now = monotonic_ns();
    for (std::optional<Axis>* axis : {&pan_, &tilt_})
      if (*axis) (*axis)->decoder.settle(now);
    history_.add(sample_at(utc_at(now, offset)));
  }
}

std::optional<AngleSample> EncoderAngles::latest() const {
  std::lock_guard lock(mutex_);
  return history_.latest();
}

std::optional<AngleSample> EncoderAngles::at(TimePoint t) const {
  std::lock_guard lock(mutex_);
  return history_.at(t, hold_);
}

std::uint64_t EncoderAngles::missed_edges() const {
  std::lock_guard lock(mutex_);
  return (pan_ ? pan_->decoder.missed_edges() : 0) + (tilt_ ? tilt_->decoder.missed_edges() : 0);
}

}  // namespace probeless::drivers

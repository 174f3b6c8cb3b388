#include "probeless/angle_history.hpp"

#include <algorithm>
#include <cmath>

namespace probeless {
namespace {

// Bounds the memory of an encoder turning fast (two readings an edge).
constexpr std::size_t kMaxSamples = 200'000;

bool same_angles(const AngleSample& a, const AngleSample& b) {
  return a.pan_deg == b.pan_deg && a.tilt_deg == b.tilt_deg;
}

std::optional<double> between(const std::optional<double>& a, const std::optional<double>& b, double w) {
  if (!a || !b) return std::nullopt;
  return interpolate_degrees(*a, *b, w);
}

}  // namespace

double interpolate_degrees(double a, double b, double w) {
  double d = std::fmod(b - a, 360.0);  // the step, reduced to (-180, 180]
  if (d > 180) d -= 360;
  if (d <= -180) d += 360;
  double v = std::fmod(a + w * d + 180.0, 360.0);
  if (v < 0) v += 360;
  return v - 180.0;
}

AngleHistory::AngleHistory(std::chrono::nanoseconds keep) : keep_(keep) {}

void AngleHistory::add(AngleSample sample) {
  if (!samples_.empty() && sample.t < samples_.back().t) sample.t = samples_.back().t;
  const std::size_t n = samples_.size();
  if (n >= 2 && same_angles(sample, samples_[n - 1]) && same_angles(sample, samples_[n - 2]))
    samples_.back().t = sample.t;
  else
    samples_.push_back(sample);
  while (samples_.size() > 2 && (samples_.front().t < sample.t - keep_ || samples_.size() > kMaxSamples))
    samples_.pop_front();
}

std::optional<AngleSample> AngleHistory::latest() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.back();
}

std::optional<AngleSample> AngleHistory::at(TimePoint t, std::chrono::nanoseconds hold) const {
  if (samples_.empty() || t < samples_.front().t) return std::nullopt;
  if (t >= samples_.back().t) {
    if (t - samples_.back().t > hold) return std::nullopt;
    AngleSample held = samples_.back();
    held.t = t;
    return held;
  }
  // The first reading after t, and the one before it (t >= front, t < back).
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](TimePoint x, const AngleSample& s) { return x < s.t; });
  const AngleSample& b = *after;
  const AngleSample& a = *(after - 1);
  const double span = seconds_between(a.t, b.t);
  const double w = span > 0 ? seconds_between(a.t, t) / span : 1.0;
  return AngleSample{t, between(a.pan_deg, b.pan_deg, w), between(a.tilt_deg, b.tilt_deg, w)};
}

}  // namespace probeless

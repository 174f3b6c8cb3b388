// Recent pan/tilt readings of an angle source, and the angles at any moment
// between them: what a frame's pan_deg/tilt_deg are taken from.
//
// Readings are kept in time order. The angles at time t interpolate linearly
// between the readings just before and just after t (pan and tilt wrap at
// +-180 degrees: the interpolation takes the shorter way round). An axis that
// is absent in either of the two readings is absent at t: an encoder that lost
// its position (missed edges before the index pulse) gives no angle rather
// than a wrong one. After the newest reading the angles hold for `hold` (the
// encoder's reader has not yet reported, and a quiet encoder reports nothing
// new); later than that, or before the oldest reading, there is no sample.
#pragma once

#include "probeless/frame_source.hpp"

#include <deque>

namespace probeless {

class AngleHistory {
 public:
  // Readings older than `keep` before the newest are forgotten (and the
  // oldest beyond 200000 readings).
  explicit AngleHistory(std::chrono::nanoseconds keep = std::chrono::seconds(5));

  // A reading. One older than the newest counts at the newest's time (an
  // edge read just after the reader stamped its last reading).
  // A reading equal to the newest in both axes only moves the newest's time
  // on when the one before it is also the same (a still encoder keeps two
  // readings, the first and the last, however long it stays).
  void add(AngleSample sample);
  std::optional<AngleSample> latest() const;
  std::optional<AngleSample> at(TimePoint t, std::chrono::nanoseconds hold) const;
  std::size_t size() const { return samples_.size(); }

 private:
  std::chrono::nanoseconds keep_;
  std::deque<AngleSample> samples_;
};

// The angle of a at fraction w (0..1) of the way to b, the shorter way round
// the circle, wrapped to [-180, 180).
double interpolate_degrees(double a, double b, double w);

}  // namespace probeless

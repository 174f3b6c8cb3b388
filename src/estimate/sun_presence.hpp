// The sun / no-sun decision: a test on a fitted sun's k and its uncertainty,
// the evidence of a frame without a consistent sun, and the memory that keeps
// a decided "no sun" through undecided frames.
#pragma once

#include "output.hpp"

#include <string>

namespace probeless::estimate_detail {

struct SunTest {
  SunPresence presence = SunPresence::Unknown;
  std::string why;  // empty when a sun is present
};

// Luminance-weighted k = Y(S k) / Y(S) (S: the sky's colour in `st`) against
// config.min_sun_ratio: Present when k - n sigma >= the floor in luminance and
// in every channel, Absent when k + n sigma < it in luminance, Unknown otherwise (n = sun_test_sigmas; the
// channels' sigmas are added as fully correlated, the cautious choice).
SunTest test_fitted_sun(const EstimateState& st, const EstimatorConfig& config);

// A frame without a consistent sun: Absent when something moved through a
// compared frame and cast no consistent shadow, else Unknown (no evidence
// either way: no 0.5 s reference yet, or nothing moved).
SunPresence presence_without_sun(const ShadowEvidence& evidence);

// Keeps the last decided "no sun" for hold_s through undecided frames, so one
// ambiguous frame does not switch a renderer's sun on and off. (A decided sun
// is kept by holding the sun estimate itself.)
class PresenceMemory {
 public:
  // The presence to publish for a frame whose own evidence says `p`; appends
  // to `why` when it holds an earlier decision. A held "no sun" becomes a sun
  // only when `p` is Present in every frame over at least confirm_s.
  SunPresence decide(SunPresence p, TimePoint t, double hold_s, double confirm_s, std::string& why);
  void clear() { last_ = SunPresence::Unknown, in_streak_ = false; }
  // Whether the last decision was `p`, at most hold_s before t.
  bool holds(SunPresence p, TimePoint t, double hold_s) const {
    const double age = seconds_between(last_t_, t);
    return last_ == p && age >= 0 && age <= hold_s;
  }

 private:
  SunPresence last_ = SunPresence::Unknown;
  bool in_streak_ = false;  // the frames since streak_start_ all said Present
  TimePoint streak_start_;
  TimePoint last_t_;
};

}  // namespace probeless::estimate_detail

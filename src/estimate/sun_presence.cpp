#include "sun_presence.hpp"

#include "level.hpp"

#include <array>
#include <cmath>
#include <sstream>

namespace probeless::estimate_detail {

SunTest test_fitted_sun(const EstimateState& st, const EstimatorConfig& config) {
  std::array<double, 3> sun_rel{}, sigma_rel{};
  for (std::size_t c = 0; c < 3; ++c) {
    sun_rel[c] = st.sky_rel[c] * st.k[c];
    sigma_rel[c] = st.sky_rel[c] * std::abs(st.sigma_k[c]);
  }
  const double sky = luminance(st.sky_rel), sun = luminance(sun_rel), sigma = luminance(sigma_rel);
  SunTest out;
  if (!(sky > 0) || !std::isfinite(sun) || !std::isfinite(sigma)) {
    out.why = "sun unknown: no finite sky level or k";
    return out;
  }
  const double k = sun / sky, sk = sigma / sky, n = config.sun_test_sigmas, floor = config.min_sun_ratio;
  std::ostringstream os;
  os.precision(3);
  // Present needs every channel's k above the floor by n sigma: a direct sun
  // is broadband (its blue is dimmed by the atmosphere, never missing), so a
  // "sun" whose light one channel cannot confirm is not one. The luminance
  // test alone let pass fits whose blue k was 0.3 +- 0.2 (a walker's own sky
  // occlusion under an overcast sky, with G absorbing the rest).
  int weakest = -1;
  for (int c = 0; c < 3; ++c)
    if (!(st.k[c] - n * std::abs(st.sigma_k[c]) >= floor)) {
      weakest = c;
      break;
    }
  if (k - n * sk >= floor && weakest < 0) {
    out.presence = SunPresence::Present;
    return out;
  }
  if (k + n * sk < floor) {
    out.presence = SunPresence::Absent;
    os << "no sun: the shadows' k = " << k << " +- " << sk << " is below " << floor;
  } else if (k - n * sk >= floor) {
    static const char* const kChannel[] = {"red", "green", "blue"};
    const auto c = static_cast<std::size_t>(weakest);
    os << "sun unknown: " << kChannel[c] << " k = " << st.k[c] << " +- " << std::abs(st.sigma_k[c])
       << " cannot be told from " << floor;
  } else {
    os << "sun unknown: k = " << k << " +- " << sk << " cannot be told from " << floor;
  }
  out.why = os.str();
  return out;
}

SunPresence presence_without_sun(const ShadowEvidence& evidence) {
  return evidence.compared && evidence.moving_object ? SunPresence::Absent : SunPresence::Unknown;
}

SunPresence PresenceMemory::decide(SunPresence p, TimePoint t, double hold_s, double confirm_s,
                                   std::string& why) {
  const bool absent_held = holds(SunPresence::Absent, t, hold_s);
  if (p != SunPresence::Present) {
    in_streak_ = false;
  } else if (!in_streak_ || !(streak_start_ <= t)) {
    in_streak_ = true;
    streak_start_ = t;
  }
  const double streak_s = seconds_between(streak_start_, t);
  if (p == SunPresence::Present && absent_held && !(streak_s >= confirm_s)) {
    // A decided "no sun" is overturned only by a sun in every frame over
    // confirm_s: each frame's 2-sigma test errs now and then, and frames
    // share most of their evidence window, so the confirmation must come
    // from evidence that is mostly new.
    std::ostringstream os;
    os.precision(3);
    os << "; a sun, not yet confirmed over " << confirm_s << " s (" << streak_s << " s): no sun, as decided";
    why += os.str();
    return SunPresence::Absent;
  }
  if (p != SunPresence::Unknown) {
    last_ = p;
    last_t_ = t;
    return p;
  }
  if (absent_held) {
    std::ostringstream os;
    os.precision(3);
    os << "; no sun, as decided " << seconds_between(last_t_, t) << " s ago";
    why += os.str();
    return last_;
  }
  return p;
}

}  // namespace probeless::estimate_detail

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

SunPresence PresenceMemory::decide(SunPresence p, TimePoint t, double hold_s, int confirm_frames,
                                   std::string& why) {
  const double age = seconds_between(last_t_, t);
  const bool absent_held = holds(SunPresence::Absent, t, hold_s);
  present_streak_ = p == SunPresence::Present ? present_streak_ + 1 : 0;
  if (p == SunPresence::Present && absent_held && present_streak_ < confirm_frames) {
    // A decided "no sun" is overturned only by a sun over confirm_frames
    // consecutive frames: each frame's 2-sigma test errs now and then, and
    // frames share most of their evidence window.
    std::ostringstream os;
    os << "; a sun, not yet confirmed over " << confirm_frames << " frames: no sun, as decided";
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
    os << "; no sun, as decided " << age << " s ago";
    why += os.str();
    return last_;
  }
  return p;
}

}  // namespace probeless::estimate_detail

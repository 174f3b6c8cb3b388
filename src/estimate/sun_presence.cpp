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
  if (k - n * sk >= floor) {
    out.presence = SunPresence::Present;
    return out;
  }
  if (k + n * sk < floor) {
    out.presence = SunPresence::Absent;
    os << "no sun: the shadows' k = " << k << " +- " << sk << " is below " << floor;
  } else {
    os << "sun unknown: k = " << k << " +- " << sk << " cannot be told from " << floor;
  }
  out.why = os.str();
  return out;
}

SunPresence presence_without_sun(const ShadowEvidence& evidence) {
  return evidence.compared && evidence.moving_object ? SunPresence::Absent : SunPresence::Unknown;
}

SunPresence PresenceMemory::decide(SunPresence p, TimePoint t, double hold_s, std::string& why) {
  if (p != SunPresence::Unknown) {
    last_ = p;
    last_t_ = t;
    return p;
  }
  const double age = seconds_between(last_t_, t);
  if (last_ == SunPresence::Absent && age >= 0 && age <= hold_s) {
    std::ostringstream os;
    os.precision(3);
    os << "; no sun, as decided " << age << " s ago";
    why += os.str();
    return last_;
  }
  return p;
}

}  // namespace probeless::estimate_detail

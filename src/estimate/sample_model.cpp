// Screening of shadow samples: every input value is checked before it is used,
// so NaN/Inf, zero normals, grazing sun, black or saturated pixels never reach
// the accumulator or the solver.
#include "sample_model.hpp"

#include <algorithm>
#include <sstream>

namespace probeless::estimate_detail {
namespace {

bool finite3(const cv::Vec3f& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

}  // namespace

Reject prepare_sample(const ShadowSample& in, const cv::Vec3d& sun_enu, double exposure_level,
                      const EstimatorConfig& config, Sample& out) {
  if (!finite3(in.lit) || !finite3(in.shadow) || !finite3(in.normal_world) || !std::isfinite(in.vsky_lit) ||
      !std::isfinite(in.vsky_shadowed))
    return Reject::NonFinite;
  cv::Vec3d n(in.normal_world[0], in.normal_world[1], in.normal_world[2]);
  const double norm = cv::norm(n);
  if (!(norm > 0.5 && norm < 1.5)) return Reject::BadNormal;  // not a unit normal at all
  n /= norm;
  out = Sample{};
  out.cos_sun = n.dot(sun_enu);
  if (!(out.cos_sun >= config.min_cos_sun)) return Reject::Grazing;
  out.v_lit = std::min(1.0, static_cast<double>(in.vsky_lit));
  out.v_shadow = std::min(1.0, static_cast<double>(in.vsky_shadowed));
  if (std::isfinite(in.hidden_sky))
    out.hidden = std::clamp(static_cast<double>(in.hidden_sky), 0.0, out.v_lit);
  if (!(out.v_lit >= config.min_vsky) || !(out.v_shadow >= config.min_vsky)) return Reject::LowSky;

  for (int c = 0; c < 3; ++c) {
    const double pl = in.lit[c], ps = in.shadow[c];
    if (pl <= config.min_linear || ps <= config.min_linear) return Reject::Dark;
    if (pl >= config.max_linear || ps >= config.max_linear) return Reject::Saturated;
    const double r = ps / pl;
    if (!(r > config.min_ratio && r < config.max_ratio)) return Reject::RatioOutOfRange;
    out.p_lit[c] = pl / exposure_level;
    out.p_shadow[c] = ps / exposure_level;
    out.log_ratio[c] = std::log(r);
  }

  // The sky moment: optional, and only meaningful next to its V (0 <= M <= V).
  const double ml = in.sky_moment_lit, ms = in.sky_moment_shadowed;
  if (std::isfinite(ml) && std::isfinite(ms) && ml >= 0 && ms >= 0) {
    out.has_moment = true;
    out.m_lit = std::min(ml, out.v_lit);
    out.m_shadow = std::min(ms, out.v_shadow);
  } else {
    out.m_lit = (2.0 / 3.0) * out.v_lit;
    out.m_shadow = (2.0 / 3.0) * out.v_shadow;
  }

  // Indirect light: optional; negative gathered light is noise, clamp to 0.
  if (config.use_indirect && finite3(in.indirect_lit) && finite3(in.indirect_shadowed)) {
    out.has_indirect = true;
    for (int c = 0; c < 3; ++c) {
      out.g_lit[c] = std::max(0.0, static_cast<double>(in.indirect_lit[c])) / exposure_level;
      out.g_shadow[c] = std::max(0.0, static_cast<double>(in.indirect_shadowed[c])) / exposure_level;
    }
  }
  const int cx = std::max(0, in.x) / config.correlation_px, cy = std::max(0, in.y) / config.correlation_px;
  out.cell = (cy << 16) | (cx & 0xffff);
  return Reject::None;
}

const char* to_string(Reject r) {
  // A switch over the list: -Wswitch flags a value without its case.
#define PROBELESS_REJECT_CASE(id, name) \
  case Reject::id:                      \
    return name;
  switch (r) { PROBELESS_REJECT_REASONS(PROBELESS_REJECT_CASE) }
#undef PROBELESS_REJECT_CASE
  return "unknown";
}

std::string ScreenCounts::describe() const {
  std::ostringstream os;
  os << total << " samples, none usable (";
  bool first = true;
  for (std::size_t i = 1; i < kRejectKinds; ++i)
    if (rejected[i] > 0) {
      os << (first ? "" : ", ") << to_string(static_cast<Reject>(i)) << " " << rejected[i];
      first = false;
    }
  os << ")";
  return os.str();
}

double ratio_k(const Sample& s, int c) {
  const double r = std::exp(s.log_ratio[c]);
  const double k = (s.v_shadow - r * s.v_lit) / (r * s.cos_sun);
  return k > 0 && std::isfinite(k) ? k : NAN;
}

}  // namespace probeless::estimate_detail

// The per-sample model with its derivatives, templated on the scalar type so
// the same formulas serve the double solver and a float path (tests check both
// at the extremes of the input range).
//
// Channel c of one sample, S = exp(sigma) (1 without indirect light: S then
// cancels), k = exp(kappa), sky gradient g, Veff = V + g (M - 2V/3), and the
// circumsolar excess h of the sky the moving occluder hides from the shadow,
// H = max(0, V_l - V_s) (sample_model.hpp):
//   A = S (Veff_s - h H) + G_s              (shadowed irradiance, relative)
//   B = S Veff_l + (n.s) k S + G_l          (lit irradiance, relative)
//   e = log(P_shadow / P_sun) - (log A - log B)
// and the derivatives of the residual e:
//   de/dkappa = (n.s) k S / B
//   de/dsigma = -S Veff_s / A + S (Veff_l + (n.s) k) / B     (0 without G)
//   de/dg     = -S (M_s - 2V_s/3) / A + S (M_l - 2V_l/3) / B
//   de/dh     = S H / A
#pragma once

#include "sample_model.hpp"

#include <cmath>

namespace probeless::estimate_detail {

template <typename T>
struct ChannelTerms {
  bool ok = false;  // false: non-positive irradiance, the model is undefined here
  T e{}, d_kappa{}, d_sigma{}, d_g{}, d_h{};
};

// The pieces of one sample that every channel shares (its sky moments and
// the hidden sky; whether G is used): computed once per sample, not per
// channel, by the passes over many samples. The same arithmetic as per channel.
template <typename T>
struct SampleSky {
  bool with_g = false;
  T ms{}, ml{}, hidden{};
};

template <typename T>
SampleSky<T> sample_sky(const Sample& s, bool indirect) {
  SampleSky<T> k;
  k.with_g = indirect && s.has_indirect;
  k.ms = T(s.m_shadow) - T(2.0 / 3.0) * T(s.v_shadow);
  k.ml = T(s.m_lit) - T(2.0 / 3.0) * T(s.v_lit);
  k.hidden = T(hidden_sky(s));
  return k;
}

// The shadowed and lit irradiances A and B of channel c and the pieces their
// derivatives reuse; ok is false where either is not positive and finite.
template <typename T>
struct ChannelIrradiance {
  bool ok = false;
  bool with_g = false;
  T S{}, ms{}, ml{}, hidden{}, ves{}, vel{}, sun{}, A{}, B{};
};

template <typename T>
ChannelIrradiance<T> channel_irradiance(const Sample& s, const SampleSky<T>& sky, int c, T k, T S_level, T g,
                                        T h) {
  ChannelIrradiance<T> q;
  q.with_g = sky.with_g;
  q.S = q.with_g ? S_level : T(1);
  const T G_s = q.with_g ? T(s.g_shadow[c]) : T(0), G_l = q.with_g ? T(s.g_lit[c]) : T(0);
  q.ms = sky.ms;
  q.ml = sky.ml;
  q.hidden = sky.hidden;
  q.ves = T(s.v_shadow) + g * q.ms - h * q.hidden;
  q.vel = T(s.v_lit) + g * q.ml;
  q.sun = T(s.cos_sun) * k;
  q.A = q.S * q.ves + G_s;
  q.B = q.S * (q.vel + q.sun) + G_l;
  q.ok = q.A > T(0) && q.B > T(0) && std::isfinite(static_cast<double>(q.A)) &&
         std::isfinite(static_cast<double>(q.B));
  return q;
}

template <typename T>
ChannelIrradiance<T> channel_irradiance(const Sample& s, int c, T k, T S_level, T g, bool indirect, T h) {
  return channel_irradiance<T>(s, sample_sky<T>(s, indirect), c, k, S_level, g, h);
}

// The residual e alone (the passes that judge a model, not fit it), the same
// arithmetic as channel_terms_at; ok false where the model is undefined.
template <typename T>
bool channel_residual_at(const Sample& s, const SampleSky<T>& sky, int c, T k, T S_level, T g, T h, T& e) {
  const ChannelIrradiance<T> q = channel_irradiance<T>(s, sky, c, k, S_level, g, h);
  if (!q.ok) return false;
  e = T(s.log_ratio[c]) - T(std::log(q.A / q.B));
  return std::isfinite(static_cast<double>(e));
}

template <typename T>
bool channel_residual_at(const Sample& s, int c, T k, T S_level, T g, bool indirect, T h, T& e) {
  return channel_residual_at<T>(s, sample_sky<T>(s, indirect), c, k, S_level, g, h, e);
}

// The derivatives besides de/dkappa that a caller reads: a fit whose layout
// has no free level, g or h never reads theirs, and each costs divisions.
struct WantedTerms {
  bool sigma = true, g = true, h = true;
};

// Residual and derivatives of channel c at k, S (not logs: exp() is hoisted out
// of the per-sample loops), g and the circumsolar excess h; S is ignored for a
// sample without indirect light, and G is ignored (the ratio model) when
// `indirect` is false. The derivatives not `wanted` are left 0.
template <typename T>
ChannelTerms<T> channel_terms_at(const Sample& s, const SampleSky<T>& sky, int c, T k, T S_level, T g, T h,
                                 WantedTerms wanted) {
  ChannelTerms<T> out;
  const ChannelIrradiance<T> q = channel_irradiance<T>(s, sky, c, k, S_level, g, h);
  if (!q.ok) return out;
  out.e = T(s.log_ratio[c]) - T(std::log(q.A / q.B));
  if (!std::isfinite(static_cast<double>(out.e))) return out;
  out.ok = true;
  const T S = q.S;
  out.d_kappa = q.sun * S / q.B;
  if (wanted.sigma) out.d_sigma = q.with_g ? -S * q.ves / q.A + S * (q.vel + q.sun) / q.B : T(0);
  if (wanted.g) out.d_g = -S * q.ms / q.A + S * q.ml / q.B;
  if (wanted.h) out.d_h = S * q.hidden / q.A;
  return out;
}

template <typename T>
ChannelTerms<T> channel_terms_at(const Sample& s, int c, T k, T S_level, T g, bool indirect = true,
                                 T h = T(0), WantedTerms wanted = {}) {
  return channel_terms_at<T>(s, sample_sky<T>(s, indirect), c, k, S_level, g, h, wanted);
}

// The same at (log k, log S, g).
template <typename T>
ChannelTerms<T> channel_terms(const Sample& s, int c, T log_k, T log_s, T g, bool indirect = true,
                              T h = T(0)) {
  return channel_terms_at<T>(s, c, T(std::exp(log_k)), T(std::exp(log_s)), g, indirect, h);
}

}  // namespace probeless::estimate_detail

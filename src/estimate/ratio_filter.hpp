// Temporal filter of the sun/sky ratio: a Kalman filter on log k per channel.
//
// State x_c = log k_c with variance P_c; between frames a random walk,
//   P += q^2 dt              (q = filter_drift_per_sqrt_s: the sun's slow change),
// and each frame's refined fit is a measurement z_c = log k_c with variance
//   R_c = sigma_c^2 (2 - a) / a,   a = 1 - exp(-dt / tau),
// sigma_c the fit's (cluster-robust, see refine.hpp) uncertainty: the frame's
// fit uses the whole evidence window (weights exp(-age / tau)), an
// exponentially weighted mean whose variance is a / (2 - a) of one frame's;
// R is that one frame's, the information that is new. Counting the fit's own
// sigma every frame would count each sample many times over.
// A change: when a frame's innovation (z - x) lies beyond filter_change_sigmas
// of its predicted spread sqrt(P + R + systematic) in the luminance-weighted
// mean of the channels, the state's variance grows by the innovation's square before the
// update, so the estimate follows a real step (a cloud) within one frame of
// the fit's own response instead of the filter's time constant.
// Output: x and sqrt(P) (log k and its 1-sigma), i.e. k = exp(x).
// Innovation scatter: if the fits' sigma is right, E[nu^2] = P + R (before
// the update). A fit whose explanation of the window switches from frame to
// frame (G at one level, at another, dropped) scatters by more; the mean
// excess of nu^2 over P + R, weighted exp(-age / scatter_memory_s), estimates
// that extra variance (an innovation-based, Mehra-type estimate of the
// measurement noise), published beside sqrt(P) as scatter_var (>= 0).
#pragma once

#include "probeless/time.hpp"

#include <array>

namespace probeless::estimate_detail {

struct RatioFilterParams {
  double drift_per_sqrt_s = 0.01;  // random-walk sigma of log k per sqrt(s)
  double change_sigmas = 3.0;      // innovation beyond this: a change, followed at once
  double forgetting_s = 0.5;       // the evidence window's time constant (tau)
  double scatter_memory_s = 2.0;   // time constant of the innovation scatter's mean (the window's span)
};

struct RatioFilterOutput {
  std::array<double, 3> log_k{};
  std::array<double, 3> sigma_log_k{};
  // Variance of log k per channel that the frames' innovations show beyond
  // what the filter expects of them (P + R): the frames' scatter the fits' own
  // sigma does not carry; published, not used in the gain (k is unchanged).
  std::array<double, 3> scatter_var{};
  bool change = false;  // this frame's innovation was taken as a change
  bool restarted = false;
};

class RatioFilter {
 public:
  void reset() { have_ = false; }
  bool active() const { return have_; }
  // One frame's measurement (log k and its 1-sigma per channel) at time t.
  // systematic_var: variance shared by every frame (the sky model's choice,
  // the interreflection correction): not averaged, but a jump within it is no
  // change of the light, so the change test allows for it.
  RatioFilterOutput update(TimePoint t, const std::array<double, 3>& log_k,
                           const std::array<double, 3>& sigma, const std::array<double, 3>& systematic_var,
                           const RatioFilterParams& p);

 private:
  bool have_ = false;
  TimePoint t_;
  std::array<double, 3> x_{}, P_{};
  // Exponentially weighted sums of the innovations' excess nu^2 - (P + R) and
  // of their weights, since the last restart.
  std::array<double, 3> excess_sum_{};
  double excess_weight_ = 0;
};

}  // namespace probeless::estimate_detail

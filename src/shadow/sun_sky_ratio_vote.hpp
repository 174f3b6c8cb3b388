// The second vote of shadow verification: the sun-to-sky colour ratio that all
// shadow pixels of a frame share.
//
// A pixel that goes from sun to full shadow has, per channel c,
//   y_c = P_sun,c / P_shadow,c - 1 = (n.s) E_sun_perp,c / (V_sky E_sky_up,c),
// so the point
//   q = (log(y_R / y_G), log(y_B / y_G))
//     = (log((E_sun,R / E_sun,G) / (E_sky,R / E_sky,G)),
//        log((E_sun,B / E_sun,G) / (E_sky,B / E_sky,G)))
// depends on the colours of the sun and of the sky alone: not on albedo, camera
// gain, the normal, V_sky or how dark the shadow is. Every shadow pixel of a
// frame votes for the same q; a sky bluer than the sun puts it at q_B < 0.
//
// The blue-shift direction test cannot tell a shadow from an albedo change
// whose chromaticity happens to move the same way (a walker's shoes, darker and
// bluer than the asphalt they stand on, differ from it by too little depth for
// stereo); its shift has the shadow's direction but not its ratio. On
// courtyard-demo the walker's feet vote at q_B ~ -0.8, the shadows at -0.13.
//
// Interreflected light adds to the sky's with the colour of the surfaces
// around, so q spreads by about +-0.1 (log units) over a scene; the acceptance
// tolerance covers that plus the pixel's own noise.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace probeless::shadow {

struct RatioVoteConfig {
  double bin_width = 0.05;         // histogram bin, log units
  double half_range = 2.0;         // histogram covers [-half_range, half_range]^2
  int window_half_bins = 2;        // the peak is the (2w+1)^2 window with most votes
  double refine_half_width = 0.2;  // the mode is the median of the points this close to the peak
  int min_votes = 30;              // fewer points in the winning window: no mode
};

struct RatioVoteResult {
  bool found = false;
  cv::Vec2f mode{0, 0};  // (log(y_R/y_G), log(y_B/y_G))
  int support = 0;       // points used for the median
};

// The ratio point of one pixel from its lit and shadowed linear colours; false
// when some channel did not darken (y_c <= 0: no ratio).
bool sun_sky_ratio_point(const cv::Vec3f& lit, const cv::Vec3f& shadow, cv::Vec2f& point);

// The (2w + 1)^2 window of an n x n histogram (row-major; windows clipped at
// its edges) with the most votes: its centre's index by * n + bx, its sum in
// best_sum; -1 (and 0) when every window is empty. Ties go to the first
// centre in row order. integral: a reused buffer.
int densest_window(const std::vector<int>& histogram, int n, int w, std::vector<int>& integral,
                   int& best_sum);

// points: the ratio points of the candidates that passed the direction vote.
// histogram, scratch, integral: reused buffers.
RatioVoteResult vote_sun_sky_ratio(const std::vector<cv::Vec2f>& points, const RatioVoteConfig& config,
                                   std::vector<int>& histogram, std::vector<float>& scratch,
                                   std::vector<int>& integral);

}  // namespace probeless::shadow

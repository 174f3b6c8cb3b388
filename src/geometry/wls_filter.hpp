// Internal: edge-aware densification of a disparity map, guided by the left
// image: a left-right-consistency confidence, and the fast global smoother of
// Min et al. (2014, "Fast Global Image Smoothing Based on Weighted Least
// Squares") applied as FGS(confidence * d) / FGS(confidence).
#pragma once

#include <opencv2/core.hpp>

namespace probeless {

struct WlsSmoothing {
  double lambda = 8000.0;    // smoothness weight of the full 2-D problem
  double sigma_color = 1.5;  // guide intensity step (0..255) at which a neighbour's weight falls to 1/e
  int iterations = 3;        // row+column sweeps; lambda is attenuated 4x per sweep
};

// Confidence (0..255, CV_32FC1) of each left-view disparity: 255 where the
// right view's disparity at the pixel it maps to (x - d) agrees exactly,
// falling linearly to 0 at a disagreement of `tolerance_px`; 0 where either is
// NaN or the match leaves the right view. Both CV_32FC1, same size, positive
// disparities (the right view's measured towards its own left image).
cv::Mat left_right_confidence(const cv::Mat& left_disparity, const cv::Mat& right_disparity,
                              float tolerance_px);

// Sets the confidence to 0 within `radius` px (a square) of a depth edge: a
// pixel whose right or lower neighbour's disparity differs by more than
// `jump_px`. There the matching window straddles two surfaces and the nearer
// one's disparity spreads over the farther one; the smoother redraws the edge
// along the guide's instead.
void suppress_depth_edges(cv::Mat& confidence, const cv::Mat& disparity, int radius, float jump_px);

// Smooths each channel of `planes` (CV_32FC1 or CV_32FC2, the guide's size) in
// place: per sweep, one 1-D weighted least-squares solve along every row, then
// along every column, each a tridiagonal system. `guide` is CV_8UC1.
void fast_global_smooth(const cv::Mat& guide, cv::Mat& planes, const WlsSmoothing& smoothing);

// FGS(c * d) / FGS(c) with c = confidence / 255 and NaN disparities taken as
// c = 0: confident pixels keep their value, holes and doubtful pixels take
// their confident neighbours' values without crossing edges of the guide.
// NaN where no confidence reaches. Throws InputError on empty or mismatched input.
cv::Mat wls_densify(const cv::Mat& disparity, const cv::Mat& confidence, const cv::Mat& guide,
                    const WlsSmoothing& smoothing);

}  // namespace probeless

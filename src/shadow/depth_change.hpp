// The moving object as a depth change with hysteresis (as Canny thresholds
// edges): a pixel whose disparity changed beyond the noise threshold (weak) is
// the object only when its 8-connected region of weak changes holds a strong
// change. A walker's feet change little but touch its body, which changes a
// lot; a shadow edge shifts stereo matches by a fraction of a pixel in small
// patches that touch nothing.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace probeless::shadow {

struct DepthChangeThresholds {
  float weak = 0;          // px; |d_now - d_before| beyond this is a weak change
  float strong = 0;        // px; beyond this a strong one (seeds the object)
  bool hysteresis = true;  // false: every weak change is the object
};

// Reusable buffers so that steady state does not allocate.
struct DepthChangeScratch {
  cv::Mat weak;            // CV_8UC1, 255 = weak change
  std::vector<int> stack;  // pixel indices waiting to spread the object
};

// Writes `object` (CV_8UC1 of the disparities' size, 255 = the moving object).
// `before`: the disparity the current one is compared with. A pixel valid in
// one and NaN in the other is a weak change (stereo drops and regains matches
// all over, so it seeds nothing).
void depth_change_object(const cv::Mat& before, const cv::Mat& now, const DepthChangeThresholds& t,
                         DepthChangeScratch& scratch, cv::Mat& object);

// Hysteresis on masks: `object` (CV_8UC1, zeroed by the caller) receives 255 at
// every nonzero pixel of `weak` (continuous CV_8UC1) 8-connected through
// nonzero pixels of `weak` to a seed; `seeds` holds pixel indices
// (y * cols + x) of weak pixels and is consumed as the flood's stack. One
// visit per object pixel: the object covers a small part of most frames,
// where labelling every region of the frame visits all of it.
void grow_from_seeds(const cv::Mat& weak, std::vector<int>& seeds, cv::Mat& object);

}  // namespace probeless::shadow

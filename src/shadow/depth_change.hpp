// The moving object as a depth change with hysteresis (as Canny thresholds
// edges): a pixel whose disparity changed beyond the noise threshold (weak) is
// the object only when its 8-connected region of weak changes holds a strong
// change. A walker's feet change little but touch its body, which changes a
// lot; a shadow edge shifts stereo matches by a fraction of a pixel in small
// patches that touch nothing.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace probeless::shadow {

struct DepthChangeThresholds {
  float weak = 0;          // px; |d_now - d_before| beyond this is a weak change
  float strong = 0;        // px, >= weak; beyond this a strong one (seeds the object)
  bool hysteresis = true;  // false: every weak change is the object
};

// One row of the depth test: w[x] = 255 where the disparity changed beyond
// t.weak from `before` (or is valid in one and NaN in the other: stereo drops
// and regains matches all over, so that seeds nothing), else 0; the indices
// (row_start + x) of changes beyond t.strong (>= t.weak, so weak changes too)
// join `seeds`. The detector's single pass over the pixels calls it per row,
// beside the colour test (colour_change.hpp).
void mark_depth_change_row(const float* now, const float* before, int cols, const DepthChangeThresholds& t,
                           std::uint8_t* w, int row_start, std::vector<int>& seeds);

// Hysteresis on masks: `object` (CV_8UC1, zeroed by the caller) receives 255 at
// every nonzero pixel of `weak` (continuous CV_8UC1) 8-connected through
// nonzero pixels of `weak` to a seed; `seeds` holds pixel indices
// (y * cols + x) of weak pixels and is consumed as the flood's stack. One
// visit per object pixel: the object covers a small part of most frames,
// where labelling every region of the frame visits all of it. `marked`, when
// given, receives the index of every pixel set (each once, seeds first), so
// that the caller can zero `object` again at the object's cost, not the frame's.
void grow_from_seeds(const cv::Mat& weak, std::vector<int>& seeds, cv::Mat& object,
                     std::vector<int>* marked = nullptr);

}  // namespace probeless::shadow

// Sums over a square box around each of a sparse set of points, at the cost
// of the points rather than of the image they lie in: the grey test asks for
// the candidates' mean shift around every candidate, and candidates are a
// small, scattered part of most frames (an integral image over their
// bounding box mapped nearly the whole frame at 32 bytes a pixel).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace probeless::shadow {

// A point of the set: its pixel and the value it adds to the boxes that hold it.
struct BoxPoint {
  int x = 0, y = 0;
  cv::Vec4d value;
};

// Work buffers of point_box_sums, reused from call to call.
struct BoxSumScratch {
  std::vector<cv::Vec4d> column;  // per image column: the sum over the window's rows
  std::vector<int> count;         // per image column: the points in that sum
};

// sums[i] = the sum of the values of the points within the (2 radius + 1)^2
// box centred on points[i] (|dx| <= radius and |dy| <= radius; the point
// itself included). Points must be distinct, in non-decreasing y (the order
// of a row scan), with 0 <= x < cols. One sweep down the rows keeps, per
// column, the sum over the rows [y - radius, y + radius]; a point's box sum
// is then 2 radius + 1 column sums. A column whose last point leaves the
// window is set to exact zero, so the rounding of values added and taken away
// again does not carry past a gap in the column. Cost: O(points x radius),
// whatever the image's size. With `wanted` (one flag per point), only the
// flagged points' sums are formed (the others are left zero): every point
// still counts in the boxes of the flagged ones.
void point_box_sums(const std::vector<BoxPoint>& points, int cols, int radius, std::vector<cv::Vec4d>& sums,
                    BoxSumScratch& scratch, const std::vector<std::uint8_t>* wanted = nullptr);

}  // namespace probeless::shadow

#include "point_box_sums.hpp"

#include "probeless/error.hpp"

#include <algorithm>
#include <string>

namespace probeless::shadow {

namespace {

void check_points(const std::vector<BoxPoint>& points, int cols, int radius) {
  if (radius < 0) throw InputError("point_box_sums", 0, "radius must be >= 0");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const BoxPoint& p = points[i];
    if (p.x < 0 || p.x >= cols)
      throw InputError("point_box_sums", 0,
                       "point " + std::to_string(i) + " has x = " + std::to_string(p.x) + " outside [0, " +
                           std::to_string(cols) + ")");
    if (i > 0 && p.y < points[i - 1].y)
      throw InputError("point_box_sums", 0,
                       "point " + std::to_string(i) + " has a smaller y than the one before");
  }
}

}  // namespace

void point_box_sums(const std::vector<BoxPoint>& points, int cols, int radius, std::vector<cv::Vec4d>& sums,
                    BoxSumScratch& scratch, const std::vector<std::uint8_t>* wanted) {
  check_points(points, cols, radius);
  if (wanted != nullptr && wanted->size() != points.size())
    throw InputError("point_box_sums", 0, "wanted must hold one flag per point");
  const std::size_t n = points.size();
  sums.assign(n, cv::Vec4d::all(0));
  scratch.column.assign(static_cast<std::size_t>(cols), cv::Vec4d::all(0));
  scratch.count.assign(static_cast<std::size_t>(cols), 0);
  std::size_t enter = 0, leave = 0;  // the next point to join and to leave the window
  for (std::size_t row_begin = 0; row_begin < n;) {
    const int y = points[row_begin].y;
    // Leaving first: a column that empties restarts from exact zero before
    // the next point joins it. Every point leaving has joined (at its own row).
    for (; leave < n && points[leave].y < y - radius; ++leave) {
      const auto x = static_cast<std::size_t>(points[leave].x);
      scratch.column[x] -= points[leave].value;
      if (--scratch.count[x] == 0) scratch.column[x] = cv::Vec4d::all(0);
    }
    for (; enter < n && points[enter].y <= y + radius; ++enter) {
      const auto x = static_cast<std::size_t>(points[enter].x);
      scratch.column[x] += points[enter].value;
      ++scratch.count[x];
    }
    std::size_t row_end = row_begin;
    for (; row_end < n && points[row_end].y == y; ++row_end) {
      if (wanted != nullptr && (*wanted)[row_end] == 0) continue;
      const int x0 = std::max(points[row_end].x - radius, 0);
      const int x1 = std::min(points[row_end].x + radius, cols - 1);
      cv::Vec4d s = cv::Vec4d::all(0);
      for (int x = x0; x <= x1; ++x) s += scratch.column[static_cast<std::size_t>(x)];
      sums[row_end] = s;
    }
    row_begin = row_end;
  }
}

}  // namespace probeless::shadow

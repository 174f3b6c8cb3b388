// Exact order statistics of float vectors, faster than std::nth_element on
// the thousands of values a frame's medians take (no comparison to
// mispredict on most of them), and equal to it: the very value it puts at k.
#pragma once

#include <cstddef>
#include <vector>

namespace probeless {

// The k-th smallest value of v (k from 0; the value std::nth_element puts at
// k), found through a histogram of the values' order (reorders v). NaN when k
// is out of range.
float kth_smallest(std::vector<float>& v, std::size_t k);

// Median of v (reorders v): its (size / 2)-th smallest value. NaN when empty.
float median_inplace(std::vector<float>& v);

}  // namespace probeless

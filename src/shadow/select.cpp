// Exact order statistics of a vector of floats: the histogram selection the
// shadow stage's noise model and the pipeline's exposure measure take their
// medians with (probeless/select.hpp).
#include "probeless/select.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <limits>

namespace probeless {

namespace {

// A float's bits as an unsigned key with the same order (negative values
// reversed below the positive ones).
std::uint32_t order_key(float x) {
  const auto bits = std::bit_cast<std::uint32_t>(x);
  return (bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u;
}

// One level of kth_smallest over v[0, n): the bin of a 1024-bin histogram of
// the keys' range that holds the k-th value is moved to the front, by swaps
// without a branch (Lomuto's partition); k becomes its rank within the bin,
// the bin's size is returned. Returns n unchanged when all keys are equal or
// when one is a NaN's (NaN has no order: the caller selects among all).
std::size_t narrow_to_bin(std::vector<float>& v, std::size_t n, std::size_t& k) {
  constexpr int kBins = 1024;
  std::uint32_t lo = 0xffffffffu, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t key = order_key(v[i]);
    lo = std::min(lo, key), hi = std::max(hi, key);
  }
  // A NaN's key lies beyond infinity's of its sign; the range pass finds it
  // at no cost of its own.
  const std::uint32_t plus_inf = order_key(std::numeric_limits<float>::infinity());
  const std::uint32_t minus_inf = order_key(-std::numeric_limits<float>::infinity());
  if (hi > plus_inf || lo < minus_inf) return n;
  if (lo == hi) return n;
  int shift = 0;
  while (((hi - lo) >> shift) >= kBins) ++shift;
  std::array<std::uint32_t, kBins> count{};
  for (std::size_t i = 0; i < n; ++i) ++count[(order_key(v[i]) - lo) >> shift];
  std::size_t below = 0;
  std::uint32_t bin = 0;
  while (below + count[bin] <= k) below += count[bin++];
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = v[i];
    v[i] = v[m];
    v[m] = x;
    m += ((order_key(x) - lo) >> shift) == bin ? 1 : 0;
  }
  k -= below;
  return m;
}

}  // namespace

float kth_smallest(std::vector<float>& v, std::size_t k) {
  if (k >= v.size()) return std::numeric_limits<float>::quiet_NaN();
  // Histograms over the keys' range narrow the search to the bin holding the
  // k-th value (passes without a branch to mispredict), a bin of a bin when a
  // few outliers stretch the range and most values share one bin; only the
  // last bin's values are selected among. nth_element alone mispredicts about
  // every other comparison, and the noise model takes some twenty medians of
  // ~5000 values per frame.
  // With a NaN among them (no order), or 64 values or fewer, nth_element
  // selects among all of them.
  std::size_t n = v.size();
  while (n > 64) {
    const std::size_t m = narrow_to_bin(v, n, k);
    if (m == n) break;  // all equal, a NaN, or one bin only (keys differ by less than a bin)
    n = m;
  }
  const auto at = v.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(v.begin(), at, v.begin() + static_cast<std::ptrdiff_t>(n));
  return *at;
}

float median_inplace(std::vector<float>& v) {
  if (v.empty()) return std::numeric_limits<float>::quiet_NaN();
  return kth_smallest(v, v.size() / 2);
}

}  // namespace probeless

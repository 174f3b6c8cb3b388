// The histogram selection against std::nth_element, to the value.
#include "probeless/select.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace probeless {
namespace {

// The histogram selection must give the very value nth_element gives: the
// noise model's medians, and so every detection, stay what they were.
TEST(KthSmallest, EqualsNthElement) {
  std::mt19937 rng(5);
  std::normal_distribution<float> wide(0.0f, 3.0f);
  std::uniform_int_distribution<int> level(-3, 40);  // quantised, many ties
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t n = 1 + static_cast<std::size_t>(trial * 97 % 5000);
    std::vector<float> v(n);
    for (float& x : v)
      x = trial % 3 == 0 ? wide(rng) : trial % 3 == 1 ? level(rng) / 16.0f : 1.0f + 1e-4f * wide(rng);
    if (trial % 4 == 3) v[0] = -1e6f, v[n / 2] = 1e6f;  // outliers stretch the range: a bin of a bin
    for (const std::size_t k : {std::size_t{0}, n / 2, n - 1, n * 9 / 10}) {
      std::vector<float> expected = v, got = v;
      std::nth_element(expected.begin(), expected.begin() + static_cast<std::ptrdiff_t>(k), expected.end());
      EXPECT_EQ(kth_smallest(got, k), expected[k]) << "trial " << trial << " k " << k;
      std::sort(got.begin(), got.end());  // reordered, not changed
      std::sort(expected.begin(), expected.end());
      EXPECT_EQ(got, expected);
    }
  }
  std::vector<float> v{2.0f, 1.0f};
  EXPECT_TRUE(std::isnan(kth_smallest(v, 2)));
}

// Infinities have an order and are narrowed like any value; a NaN of either
// sign (no order) leaves the selection to nth_element over all values, as
// the caller would get from nth_element itself.
TEST(KthSmallest, InfinitiesAndNaNAsNthElement) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  std::mt19937 rng(9);
  std::normal_distribution<float> value(1.0f, 0.1f);
  for (const float odd : {kInf, -kInf, kNaN, -kNaN}) {
    std::vector<float> v(3001);
    for (float& x : v) x = value(rng);
    v[17] = odd, v[1500] = odd;
    for (const std::size_t k : {std::size_t{0}, std::size_t{1500}, std::size_t{3000}}) {
      std::vector<float> expected = v, got = v;
      std::nth_element(expected.begin(), expected.begin() + static_cast<std::ptrdiff_t>(k), expected.end());
      const float g = kth_smallest(got, k);
      EXPECT_TRUE(g == expected[k] || (std::isnan(g) && std::isnan(expected[k]))) << odd << " k " << k;
      if (std::isnan(odd)) {  // nth_element's own reordering, to the byte
        EXPECT_EQ(std::memcmp(got.data(), expected.data(), got.size() * sizeof(float)), 0)
            << odd << " k " << k;
      }
    }
  }
}

TEST(KthSmallest, AllEqual) {
  std::vector<float> same(7, 0.5f);
  EXPECT_EQ(median_inplace(same), 0.5f);
  std::vector<float> many(500, 0.25f);
  EXPECT_EQ(median_inplace(many), 0.25f);
}

}  // namespace
}  // namespace probeless

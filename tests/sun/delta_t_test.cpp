// Delta T model: observed IERS values, continuity at the joins, Espenak-Meeus elsewhere.
#include "probeless/sun.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

TEST(DeltaT, MatchesObservedValues) {
  // TT - UT1 from IERS (e.g. 2000.0: 63.83 s, 2017.0: 68.59 s, 1980.0: 50.54 s).
  EXPECT_NEAR(delta_t_model_s(2000.0), 63.83, 0.05);
  EXPECT_NEAR(delta_t_model_s(2017.0), 68.59, 0.05);
  EXPECT_NEAR(delta_t_model_s(1980.0), 50.54, 0.05);
  EXPECT_NEAR(delta_t_model_s(1950.0), 29.07, 0.2);  // Espenak-Meeus, before the table
  EXPECT_NEAR(delta_t_model_s(1900.0), -2.79, 0.2);
}

TEST(DeltaT, IsContinuousAtTheJoins) {
  for (double y : {1962.0, 2022.5, 2026.0, 2050.0}) {
    EXPECT_NEAR(delta_t_model_s(y - 1e-6), delta_t_model_s(y + 1e-6), 0.05) << y;
  }
  EXPECT_NEAR(delta_t_model_s(1962.0), 34.0, 0.1);  // the polynomial and the table agree here
}

TEST(DeltaT, GrowsIntoTheFutureAndPast) {
  EXPECT_GT(delta_t_model_s(2100.0), delta_t_model_s(2030.0));
  EXPECT_GT(delta_t_model_s(1600.0), 100.0);
  EXPECT_TRUE(std::isnan(delta_t_model_s(std::nan(""))));
}

TEST(DecimalYear, CountsTheYearsOwnLength) {
  EXPECT_DOUBLE_EQ(decimal_year(*parse_iso8601_utc("2000-01-01T00:00:00Z")), 2000.0);
  EXPECT_NEAR(decimal_year(*parse_iso8601_utc("2001-07-02T12:00:00Z")), 2001.5, 1e-9);
  EXPECT_NEAR(decimal_year(*parse_iso8601_utc("2000-07-02T00:00:00Z")), 2000.5, 1e-9);  // leap year
}

}  // namespace
}  // namespace probeless

#include "probeless/time.hpp"

#include <gtest/gtest.h>

using namespace probeless;
using namespace std::chrono;

TEST(Time, ParsesMillisecondsAndFormatsBack) {
  const auto t = parse_iso8601_utc("2009-05-12T11:30:00.250Z");
  ASSERT_TRUE(t);
  EXPECT_EQ(format_iso8601_utc(*t), "2009-05-12T11:30:00.250Z");
  const auto epoch = parse_iso8601_utc("1970-01-01T00:00:01Z");
  ASSERT_TRUE(epoch);
  EXPECT_EQ(epoch->time_since_epoch(), seconds{1});
}

TEST(Time, KeepsNanoseconds) {
  const auto t = parse_iso8601_utc("2024-04-18T08:00:00.123456789Z");
  ASSERT_TRUE(t);
  EXPECT_EQ(format_iso8601_utc(*t, 9), "2024-04-18T08:00:00.123456789Z");
  EXPECT_EQ(format_iso8601_utc(*t, 0), "2024-04-18T08:00:00Z");
}

TEST(Time, RejectsMalformedAndOutOfRange) {
  for (const char* bad :
       {"", "2024-04-18", "2024-04-18T08:00:00", "2024-04-18T08:00:00+01:00", "2024-13-01T00:00:00Z",
        "2023-02-29T00:00:00Z", "2024-04-18T24:00:00Z", "2024-04-18T08:00:60Z", "2024-04-18T08:00:00.Z",
        "2024-04-18 08:00:00Z", "2024-04-18T08:00:00ZZ"})
    EXPECT_FALSE(parse_iso8601_utc(bad)) << bad;
  EXPECT_TRUE(parse_iso8601_utc("2024-02-29T00:00:00Z"));  // leap year
}

TEST(Time, SecondsBetween) {
  const auto a = *parse_iso8601_utc("2024-04-18T08:00:00.000Z");
  const auto b = *parse_iso8601_utc("2024-04-18T08:00:00.500Z");
  EXPECT_DOUBLE_EQ(seconds_between(a, b), 0.5);
}

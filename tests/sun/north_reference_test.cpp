// North reference: true north, a given declination, and a missing magnetic model.
#include "probeless/site.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

const TimePoint kT = *parse_iso8601_utc("2021-06-01T12:00:00Z");
const Site kSite{57.05, 9.92, 10};

TEST(NorthReference, TrueNorthHasNoOffset) { EXPECT_EQ(north_offset_deg({}, kSite, kT), 0.0); }

TEST(NorthReference, MagneticWithDeclinationUsesIt) {
  NorthReference n;
  n.kind = NorthReference::Kind::Magnetic;
  n.magnetic_declination_deg = 3.25;
  EXPECT_EQ(north_offset_deg(n, kSite, kT), 3.25);
  n.magnetic_declination_deg = std::nan("");
  EXPECT_THROW(north_offset_deg(n, kSite, kT), std::invalid_argument);
}

TEST(NorthReference, MissingModelNamesTheDataAndTheConfigKey) {
  NorthReference n;
  n.kind = NorthReference::Kind::Magnetic;
  n.magnetic_model = "no-such-model";
  n.magnetic_model_dir = "/nonexistent/magnetic";
  try {
    north_offset_deg(n, kSite, kT);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no-such-model"), std::string::npos) << what;
    EXPECT_NE(what.find("/nonexistent/magnetic"), std::string::npos) << what;
    EXPECT_NE(what.find("site.magnetic_declination_deg"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace probeless

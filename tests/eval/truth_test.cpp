#include "probeless/truth.hpp"

#include "probeless/error.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace probeless;

TEST(Truth, ReadsTheDemoTruth) {
  PROBELESS_REQUIRE_DEMO(demo);
  ASSERT_TRUE(has_truth(demo));
  const Truth t = read_truth(demo);
  EXPECT_TRUE(t.sun_present);
  EXPECT_EQ(t.diff_lag_frames, 2);
  EXPECT_NEAR(t.ratio_sun_over_sky[0], 2.831451, 1e-6);
  EXPECT_NEAR(cv::norm(t.sun_direction_enu), 1.0, 1e-5);
  EXPECT_EQ(t.exposure_factor.size(), 14u);
  EXPECT_FALSE(t.has_wet);

  const cv::Mat depth = truth_depth_m(t, 0);
  ASSERT_EQ(depth.size(), cv::Size(640, 480));
  // The camera is 2.41 m above flat ground looking 26.9 deg down: the bottom
  // centre pixel sees ground a few metres away.
  const float z = depth.at<float>(470, 320);
  EXPECT_GT(z, 2.0f);
  EXPECT_LT(z, 6.0f);

  const cv::Mat n = truth_normals(t, 0);
  const cv::Vec3f ground = n.at<cv::Vec3f>(470, 320);
  EXPECT_NEAR(ground[2], 1.0f, 0.01f);  // ground faces up (ENU z), not BGR-swapped

  const cv::Mat v = truth_vsky(t);
  ASSERT_FALSE(v.empty());
  EXPECT_GT(v.at<float>(470, 320), 0.8f);
  EXPECT_LE(v.at<float>(470, 320), 1.0f);

  const cv::Mat m = truth_mask(t, "dynamic_shadow", 5);
  ASSERT_FALSE(m.empty());
  EXPECT_GT(cv::countNonZero(m), 0);
  EXPECT_TRUE(truth_mask(t, "dynamic_shadow", 0).empty());  // before the lag there is none
}

TEST(Truth, MalformedTruthNamesTheKey) {
  probeless::test::TempDir tmp;
  std::ofstream(tmp.path() / "truth.json") << "{\"sun_azimuth_deg\": 1, \"sun_elevation_deg\": 2}";
  try {
    read_truth(tmp.path());
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sun_direction_enu"), std::string::npos);
  }
  std::ofstream(tmp.path() / "truth.json") << "{not json";
  EXPECT_THROW(read_truth(tmp.path()), InputError);
}

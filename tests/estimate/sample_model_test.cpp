// Screening counts: one name per rejection reason, the table follows the enum.
#include "estimate/sample_model.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace probeless::estimate_detail {
namespace {

TEST(ScreenCounts, EveryReasonHasItsOwnName) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kRejectKinds; ++i) {
    const std::string n = to_string(static_cast<Reject>(i));
    EXPECT_NE(n, "unknown") << i;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), kRejectKinds);
}

TEST(ScreenCounts, EachReasonCountsInItsOwnSlot) {
  // The list gives the enum and the names together: the last reason is the
  // last slot, and a count of one reason describes that reason alone.
  EXPECT_EQ(static_cast<std::size_t>(Reject::RatioOutOfRange) + 1, kRejectKinds);
  for (std::size_t i = 1; i < kRejectKinds; ++i) {
    ScreenCounts n;
    n.total = 1;
    n.count(static_cast<Reject>(i));
    EXPECT_EQ(n.of(static_cast<Reject>(i)), 1);
    EXPECT_EQ(n.describe(),
              std::string("1 samples, none usable (") + to_string(static_cast<Reject>(i)) + " 1)");
  }
}

TEST(ScreenCounts, DescribeListsTheCountedReasonsInOrder) {
  ScreenCounts n;
  n.total = 7;
  n.count(Reject::Saturated);
  n.count(Reject::NonFinite);
  n.count(Reject::NonFinite);
  n.count(Reject::RatioOutOfRange);
  EXPECT_EQ(n.of(Reject::NonFinite), 2);
  EXPECT_EQ(n.describe(), "7 samples, none usable (non-finite 2, saturated 1, ratio out of range 1)");
}

TEST(ScreenCounts, UsableSamplesAreNotAReason) {
  ScreenCounts n;
  n.total = 2;
  n.count(Reject::None);
  n.count(Reject::Dark);
  EXPECT_EQ(n.describe(), "2 samples, none usable (black 1)");
}

TEST(ScreenCounts, RejectsTheSampleForEachReason) {
  // prepare_sample names the first failing check, as the counts report it.
  const EstimatorConfig cfg;
  const cv::Vec3d sun(0, 0, 1);
  ShadowSample ok;
  ok.lit = {0.5f, 0.5f, 0.5f};
  ok.shadow = {0.2f, 0.2f, 0.2f};
  ok.normal_world = {0, 0, 1};
  Sample out;
  EXPECT_EQ(prepare_sample(ok, sun, 1.0, cfg, out), Reject::None);
  ShadowSample s = ok;
  s.lit[0] = NAN;
  EXPECT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::NonFinite);
  s = ok;
  s.normal_world = {0, 0, 0};
  EXPECT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::BadNormal);
  s = ok;
  s.normal_world = {1, 0, 0};
  EXPECT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::Grazing);
  s = ok;
  s.vsky_shadowed = 0.001f;
  EXPECT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::LowSky);
  s = ok;
  s.shadow = {0, 0, 0};
  EXPECT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::Dark);
  s = ok;
  s.lit = {1, 1, 1};
  EXPECT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::Saturated);
  s = ok;
  s.shadow = s.lit;
  EXPECT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::RatioOutOfRange);
}

TEST(SampleModel, HiddenSkyIsTheGatheredOneWhenGiven) {
  const EstimatorConfig cfg;
  const cv::Vec3d sun(0, 0, 1);
  ShadowSample s;
  s.lit = {0.5f, 0.5f, 0.5f};
  s.shadow = {0.2f, 0.2f, 0.2f};
  s.normal_world = {0, 0, 1};
  s.vsky_lit = 0.9f;
  s.vsky_shadowed = 0.6f;
  Sample out;
  ASSERT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::None);
  EXPECT_NEAR(hidden_sky(out), 0.3, 1e-6) << "without a gathered one: V_lit - V_shadow";
  s.hidden_sky = 0.1f;
  ASSERT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::None);
  EXPECT_NEAR(hidden_sky(out), 0.1, 1e-6);
  s.hidden_sky = 2.0f;
  ASSERT_EQ(prepare_sample(s, sun, 1.0, cfg, out), Reject::None);
  EXPECT_NEAR(hidden_sky(out), 0.9, 1e-6) << "no more than the lit frame's sky";
}

TEST(ScreenCounts, CellFollowsThePixel) {
  EstimatorConfig cfg;
  cfg.correlation_px = 16;
  ShadowSample a;
  a.lit = {0.5f, 0.5f, 0.5f};
  a.shadow = {0.2f, 0.2f, 0.2f};
  a.normal_world = {0, 0, 1};
  ShadowSample b = a, c = a;
  a.x = 3, a.y = 5;
  b.x = 15, b.y = 15;  // same 16 px cell
  c.x = 16, c.y = 5;   // the next one
  Sample sa, sb, sc;
  ASSERT_EQ(prepare_sample(a, {0, 0, 1}, 1.0, cfg, sa), Reject::None);
  ASSERT_EQ(prepare_sample(b, {0, 0, 1}, 1.0, cfg, sb), Reject::None);
  ASSERT_EQ(prepare_sample(c, {0, 0, 1}, 1.0, cfg, sc), Reject::None);
  EXPECT_EQ(sa.cell, sb.cell);
  EXPECT_NE(sa.cell, sc.cell);
}

}  // namespace
}  // namespace probeless::estimate_detail

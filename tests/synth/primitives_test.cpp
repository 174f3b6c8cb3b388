#include "synth/primitives.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless::synth;

namespace {

Ray ray_to(const cv::Vec3d& o, const cv::Vec3d& target) {
  const cv::Vec3d d = target - o;
  return {o, d * (1.0 / cv::norm(d))};
}

}  // namespace

TEST(Primitives, BoxHitFromOutsideGivesEntryFaceNormal) {
  const OrientedBox box{{0, 0, 0}, {2, 1, 3}, 0};
  PrimitiveHit hit;
  ASSERT_TRUE(intersect(ray_to({-5, 0, 1}, {0, 0, 1}), box, 1e-9, 1e9, hit));
  EXPECT_NEAR(hit.t, 4.0, 1e-12);
  EXPECT_NEAR(hit.normal[0], -1.0, 1e-12);
  ASSERT_TRUE(intersect(ray_to({0, 0, 10}, {0, 0, 0}), box, 1e-9, 1e9, hit));
  EXPECT_NEAR(hit.t, 7.0, 1e-12);
  EXPECT_NEAR(hit.normal[2], 1.0, 1e-12);
  EXPECT_FALSE(intersect(ray_to({-5, 0, 3.5}, {0, 0, 3.5}), box, 1e-9, 1e9, hit));
  EXPECT_FALSE(intersect(ray_to({-5, 0, 1}, {0, 0, 1}), box, 1e-9, 3.0, hit)) << "beyond t_max";
}

TEST(Primitives, RotatedBoxUsesItsYaw) {
  // A thin slab along local x, turned 90 deg: it now extends along North.
  const OrientedBox box{{0, 0, 0}, {4, 0.2, 1}, std::acos(0.0)};
  PrimitiveHit hit;
  ASSERT_TRUE(intersect(ray_to({-5, 1.5, 0.5}, {0, 1.5, 0.5}), box, 1e-9, 1e9, hit));
  EXPECT_NEAR(hit.t, 4.9, 1e-9);
  EXPECT_NEAR(hit.normal[0], -1.0, 1e-9);
  EXPECT_FALSE(intersect(ray_to({-5, 2.5, 0.5}, {0, 2.5, 0.5}), box, 1e-9, 1e9, hit));
  const cv::Vec3d local = to_box_local(box, {0, 1.5, 0.5});
  EXPECT_NEAR(local[0], 1.5, 1e-12);
  EXPECT_NEAR(local[1], 0.0, 1e-12);
}

TEST(Primitives, RayFromInsideBoxIsNotAHit) {
  const OrientedBox box{{0, 0, 0}, {2, 2, 2}, 0.3};
  PrimitiveHit hit;
  EXPECT_FALSE(intersect(ray_to({0, 0, 1}, {5, 0, 1}), box, 1e-9, 1e9, hit));
}

TEST(Primitives, CapsuleSideAndCaps) {
  const Capsule cap{{0, 0, 1}, {0, 0, 2}, 0.5};
  PrimitiveHit hit;
  ASSERT_TRUE(intersect(ray_to({-3, 0, 1.5}, {0, 0, 1.5}), cap, 1e-9, 1e9, hit));
  EXPECT_NEAR(hit.t, 2.5, 1e-12);
  EXPECT_NEAR(hit.normal[0], -1.0, 1e-12);
  ASSERT_TRUE(intersect(ray_to({0, 0, 5}, {0, 0, 0}), cap, 1e-9, 1e9, hit));
  EXPECT_NEAR(hit.t, 2.5, 1e-12);
  EXPECT_NEAR(hit.normal[2], 1.0, 1e-12);
  ASSERT_TRUE(intersect(ray_to({-3, 0, 0.8}, {0, 0, 0.8}), cap, 1e-9, 1e9, hit)) << "lower cap";
  EXPECT_NEAR(hit.t, 3.0 - std::sqrt(0.25 - 0.04), 1e-12);
  EXPECT_FALSE(intersect(ray_to({-3, 0.6, 1.5}, {0, 0.6, 1.5}), cap, 1e-9, 1e9, hit));
}

TEST(Primitives, SphereAndGround) {
  PrimitiveHit hit;
  ASSERT_TRUE(intersect(ray_to({0, -4, 1}, {0, 0, 1}), Sphere{{0, 0, 1}, 1}, 1e-9, 1e9, hit));
  EXPECT_NEAR(hit.t, 3.0, 1e-12);
  ASSERT_TRUE(intersect_ground(ray_to({0, 0, 2}, {2, 0, 0}), 1e-9, 1e9, hit));
  EXPECT_NEAR(hit.t, std::sqrt(8.0), 1e-12);
  EXPECT_EQ(hit.normal, cv::Vec3d(0, 0, 1));
  EXPECT_FALSE(intersect_ground(ray_to({0, 0, 2}, {2, 0, 3}), 1e-9, 1e9, hit)) << "upward ray";
}

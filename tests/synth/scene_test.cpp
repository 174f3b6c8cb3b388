#include "synth/scene.hpp"

#include <gtest/gtest.h>

using namespace probeless;
using namespace probeless::synth;

TEST(Scene, DefaultLayoutHasWallBoxAndWalker) {
  const Scene s = build_scene(SynthConfig{});
  ASSERT_EQ(s.boxes.size(), 2u);
  EXPECT_EQ(s.boxes[0].id, kIdWall);
  EXPECT_EQ(s.boxes[1].id, kIdBox);
  EXPECT_TRUE(s.has_walker);
  EXPECT_TRUE(s.wet.empty());
  SynthConfig c;
  c.with_wall = false;
  c.with_occluder = false;
  c.wet_patch = true;
  const Scene t = build_scene(c);
  ASSERT_EQ(t.boxes.size(), 1u);
  EXPECT_FALSE(t.has_walker);
  ASSERT_EQ(t.wet.size(), 1u);
  EXPECT_EQ(t.wet[0].first_frame, c.frames / 2);
}

TEST(Scene, WalkerMovesLinearlyFromStartToEnd) {
  const Scene s = build_scene(SynthConfig{});
  const Walker& w = s.walker;
  EXPECT_LT(cv::norm(w.position(0, 5) - w.start), 1e-12);
  EXPECT_LT(cv::norm(w.position(4, 5) - w.end), 1e-12);
  EXPECT_LT(cv::norm(w.position(2, 5) - 0.5 * (w.start + w.end)), 1e-12);
  const Sphere b = w.bounds(w.start);
  // The bounds contain the feet and the top of the head.
  EXPECT_LE(cv::norm(w.start - b.centre), b.radius);
  EXPECT_LE(cv::norm(w.start + cv::Vec3d(0, 0, w.head_centre_m + w.head_radius_m) - b.centre), b.radius);
}

TEST(Scene, TraceFindsGroundWallAndWalker) {
  SynthConfig c;
  const Scene s = build_scene(c);
  // Straight down from above an open spot: the ground.
  const Ray down{{-30, -30, 5}, {0, 0, -1}};
  const SurfaceHit g = trace_static(s, down);
  EXPECT_EQ(g.id, kIdGround);
  EXPECT_NEAR(g.point[2], 0.0, 1e-12);
  EXPECT_NEAR(g.t, 5.0, 1e-12);
  // Horizontally from the camera towards the wall at 1 m height.
  const cv::Vec3d wall_c = s.boxes[0].box.base_centre;
  const cv::Vec3d to_wall = cv::Vec3d(wall_c[0], wall_c[1], 0) * (1.0 / cv::norm(wall_c));
  const Ray r{{0, 0, 1}, to_wall};
  EXPECT_EQ(trace_static(s, r).id, kIdWall);
  EXPECT_TRUE(static_blocks(s, r));
  EXPECT_FALSE(static_blocks(s, Ray{{0, 0, 1}, {0, 0, 1}}));
  // The walker, seen from beside it.
  const cv::Vec3d at = s.walker.start;
  const PlacedWalker w{s.walker.body(at), s.walker.head(at), s.walker.bounds(at)};
  SurfaceHit hit;
  ASSERT_TRUE(trace_walker(w, Ray{at + cv::Vec3d(-3, 0, 1), {1, 0, 0}}, 1e30, hit));
  EXPECT_EQ(hit.id, kIdOccluder);
  EXPECT_NEAR(hit.t, 3.0 - w.body.radius, 1e-9);
  EXPECT_FALSE(walker_blocks(w, Ray{at + cv::Vec3d(-3, 0, 2.5), {1, 0, 0}}));
  EXPECT_FALSE(walker_blocks(w, Ray{at + cv::Vec3d(-3, 0, 1), {1, 0, 0}}, 2.0)) << "beyond t_max";
}

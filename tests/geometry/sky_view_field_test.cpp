#include "geometry/sky_view_field.hpp"
#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

using hemisphere::SkyViewField;

bool same(float p, float q) { return p == q || (std::isnan(p) && std::isnan(q)); }

// Pixels where a and b differ (NaN equals NaN).
int differing(const cv::Mat& a, const cv::Mat& b) {
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) n += !same(a.at<float>(y, x), b.at<float>(y, x));
  return n;
}

// 1 where two depth maps differ (NaN equals NaN).
cv::Mat depth_changes(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat changed(a.size(), CV_8U);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) changed.at<uchar>(y, x) = !same(a.at<float>(y, x), b.at<float>(y, x));
  return changed;
}

// Takes the normals of `fitted` that moved by more than 1e-4 from `kept` (a
// fit over a changed map moves every normal in its last bits; the cache
// does the same) and returns 1 there.
cv::Mat take_changed(const cv::Mat& fitted, cv::Mat& kept) {
  cv::Mat changed(fitted.size(), CV_8U);
  for (int y = 0; y < fitted.rows; ++y)
    for (int x = 0; x < fitted.cols; ++x) {
      const cv::Vec3f f = fitted.at<cv::Vec3f>(y, x);
      cv::Vec3f& k = kept.at<cv::Vec3f>(y, x);
      const bool moved = std::isnan(f[0]) != std::isnan(k[0]) || cv::norm(f - k, cv::NORM_INF) > 1e-4;
      changed.at<uchar>(y, x) = moved;
      if (moved) k = f;
    }
  return changed;
}

struct Fixture : ::testing::Test {
  CameraIntrinsics cam = test::test_camera(160, 120, 80);
  Pose pose = test::looking_north(1.6, 25);
  VskyConfig vc;
  NormalConfig nc;
  cv::Mat depth, normals;
  void SetUp() override {
    vc.directions = 16;
    vc.steps = 12;
    nc.max_radius = 16;  // a change moves the normals within about this distance
    test::Scene scene;
    scene.wall = true;
    scene.wall_y = 6;
    scene.wall_h = 2;
    depth = test::render_depth(scene, cam, pose);
    normals = estimate_normals(depth, cam, pose, nc);
  }
};

TEST(TileGrid, CutsTheMapIntoAtMostTheAllowedTiles) {
  const hemisphere::TileGrid small(cv::Size(160, 120));
  EXPECT_EQ(small.tile_px(), 8);  // 20 x 15 tiles
  EXPECT_EQ(small.words(), (20 * 15 + 63) / 64);
  const hemisphere::TileGrid vga(cv::Size(640, 480));
  EXPECT_EQ(vga.tile_px(), 32);  // 20 x 15 = 300 tiles; 16 px would give 1200
  std::vector<std::uint64_t> a(static_cast<std::size_t>(vga.words())), b(a.size());
  vga.set(a.data(), 639, 479);
  vga.set(b.data(), 608, 448);  // the same last tile
  EXPECT_TRUE(hemisphere::overlap(a.data(), b.data(), vga.words()));
  std::fill(b.begin(), b.end(), 0);
  vga.set(b.data(), 607, 479);  // the tile to its left
  EXPECT_FALSE(hemisphere::overlap(a.data(), b.data(), vga.words()));
}

TEST_F(Fixture, ComputeIsTheDenseSkyViewFactor) {
  SkyViewField field(cam, pose, vc, true);
  field.compute(depth, normals);
  EXPECT_EQ(differing(field.vsky(), sky_view_factor(depth, normals, cam, pose, vc)), 0);
}

// A box placed on the ground in front of the wall: the update gives exactly
// what a computation from scratch on the new maps gives, marching only the
// nodes that read the box's pixels or stand on it.
TEST_F(Fixture, UpdateAfterALocalChangeEqualsAComputationFromScratch) {
  SkyViewField field(cam, pose, vc, true);
  field.compute(depth, normals);
  const cv::Mat handed_out = field.vsky(), before = handed_out.clone();
  cv::Mat placed = depth.clone();
  placed(cv::Rect(70, 70, 14, 12)).setTo(3.2f);  // a frontal face 3.2 m away, on ground ~4-5 m away
  cv::Mat placed_normals = normals.clone();
  const cv::Mat depth_changed = depth_changes(placed, depth);
  const cv::Mat normal_changed = take_changed(estimate_normals(placed, cam, pose, nc), placed_normals);
  const hemisphere::FieldUpdate done = field.update(placed, placed_normals, depth_changed, normal_changed);
  EXPECT_EQ(differing(field.vsky(), sky_view_factor(placed, placed_normals, cam, pose, vc)), 0);
  EXPECT_GT(differing(field.vsky(), before), 50);  // the box changed the view of the ground around it
  EXPECT_EQ(differing(handed_out, before), 0);     // the update made a new map instead of editing it
  const std::size_t nodes = static_cast<std::size_t>(((160 - 1 + 3) / 4 + 1) * ((120 - 1 + 3) / 4 + 1));
  EXPECT_GT(done.nodes, 0u);
  EXPECT_LT(done.nodes, nodes / 2);
  EXPECT_LT(done.pixels, 160u * 120u / 2);
  // And back: the box removed again, this time with its pixels lost (NaN).
  cv::Mat removed = depth.clone();
  removed(cv::Rect(70, 70, 14, 12)).setTo(NAN);
  cv::Mat removed_normals = placed_normals.clone();
  const cv::Mat removed_changed = depth_changes(removed, placed);
  const cv::Mat removed_normal_changed =
      take_changed(estimate_normals(removed, cam, pose, nc), removed_normals);
  field.update(removed, removed_normals, removed_changed, removed_normal_changed);
  EXPECT_EQ(differing(field.vsky(), sky_view_factor(removed, removed_normals, cam, pose, vc)), 0);
}

TEST_F(Fixture, UpdateWithoutChangesRecomputesNothing) {
  SkyViewField field(cam, pose, vc, true);
  field.compute(depth, normals);
  const cv::Mat none = cv::Mat::zeros(depth.size(), CV_8U);
  const hemisphere::FieldUpdate done = field.update(depth, normals, none, none);
  EXPECT_EQ(done.nodes, 0u);
  EXPECT_EQ(done.pixels, 0u);
  EXPECT_EQ(differing(field.vsky(), sky_view_factor(depth, normals, cam, pose, vc)), 0);
}

TEST_F(Fixture, MarchingEveryPixelUpdatesToo) {
  vc.dense_stride = 1;
  vc.directions = 8;
  SkyViewField field(cam, pose, vc, true);
  field.compute(depth, normals);
  cv::Mat placed = depth.clone();
  placed(cv::Rect(40, 90, 8, 8)).setTo(2.5f);
  cv::Mat placed_normals = normals.clone();
  const cv::Mat normal_changed = take_changed(estimate_normals(placed, cam, pose, nc), placed_normals);
  field.update(placed, placed_normals, depth_changes(placed, depth), normal_changed);
  EXPECT_EQ(differing(field.vsky(), sky_view_factor(placed, placed_normals, cam, pose, vc)), 0);
}

// Several updates in a row, each with random patches of changed depth (a
// nearer face, a farther one, lost pixels; on the ground, the wall and the
// border), every one equal to a computation from scratch of its maps; with
// the relative margin and with the depth-noise margin (which reads the depth
// around each step). Patches scale with the map.
void random_updates(const CameraIntrinsics& cam, const Pose& pose, const VskyConfig& vc,
                    const NormalConfig& nc, const cv::Mat& depth, const cv::Mat& normals) {
  SkyViewField field(cam, pose, vc, true);
  field.compute(depth, normals);
  cv::RNG rng(15);
  cv::Mat current = depth.clone(), current_normals = normals.clone();
  std::size_t rays = 0, node_rays = 0;
  for (int update = 0; update < 6; ++update) {
    cv::Mat next = current.clone();
    for (int patch = 0; patch < 3; ++patch) {
      const int scale = depth.cols / 160;
      const int w = scale * rng.uniform(3, 16), h = scale * rng.uniform(3, 12);
      const cv::Rect r(rng.uniform(0, depth.cols - w), rng.uniform(0, depth.rows - h), w, h);
      const int kind = rng.uniform(0, 3);
      if (kind == 2) {
        next(r).setTo(NAN);
      } else {
        cv::Mat face = depth(r).clone();
        face.forEach<float>(
            [&](float& z, const int*) { z = std::isnan(z) ? 6.0f : z * (kind ? 0.7f : 1.3f); });
        face.copyTo(next(r));
      }
    }
    const cv::Mat depth_changed = depth_changes(next, current);
    const cv::Mat normal_changed = take_changed(estimate_normals(next, cam, pose, nc), current_normals);
    const hemisphere::FieldUpdate done = field.update(next, current_normals, depth_changed, normal_changed);
    ASSERT_EQ(differing(field.vsky(), sky_view_factor(next, current_normals, cam, pose, vc)), 0)
        << "update " << update;
    rays += done.rays;
    node_rays += done.node_rays;
    current = next;
  }
  EXPECT_GT(rays, 0u);
  EXPECT_LT(rays, node_rays / 2);  // most rays pass by small patches
}

TEST_F(Fixture, UpdatesInARowWithRandomPatchesEqualComputationsFromScratch) {
  random_updates(cam, pose, vc, nc, depth, normals);
  vc.noise_sigmas = 2;
  random_updates(cam, pose, vc, nc, depth, normals);
}

// At 640 x 480 a ray's record keeps the 4 x 4 px cell of its last pixel, not
// the pixel (at 160 x 120 the cell is one pixel): the steps of a hit ray
// after its first one in that cell are tested through the cell.
TEST_F(Fixture, UpdatesAtFullResolutionEqualComputationsFromScratch) {
  const CameraIntrinsics vga = test::test_camera(640, 480, 320);
  test::Scene scene;
  scene.wall = true;
  scene.wall_y = 6;
  scene.wall_h = 2;
  const cv::Mat vga_depth = test::render_depth(scene, vga, pose);
  random_updates(vga, pose, vc, nc, vga_depth, estimate_normals(vga_depth, vga, pose, nc));
}

// A box on the ground: the nodes around it march again only those of their
// rays that pass near it, a small share of the grid's rays.
TEST_F(Fixture, OnlyTheRaysThatReadAChangeAreMarchedAgain) {
  SkyViewField field(cam, pose, vc, true);
  const hemisphere::FieldUpdate full = field.compute(depth, normals);
  EXPECT_EQ(full.rays, full.node_rays);
  EXPECT_GT(full.node_rays, 0u);
  cv::Mat placed = depth.clone();
  placed(cv::Rect(70, 70, 14, 12)).setTo(3.2f);
  cv::Mat placed_normals = normals.clone();
  const cv::Mat normal_changed = take_changed(estimate_normals(placed, cam, pose, nc), placed_normals);
  const hemisphere::FieldUpdate done =
      field.update(placed, placed_normals, depth_changes(placed, depth), normal_changed);
  EXPECT_EQ(differing(field.vsky(), sky_view_factor(placed, placed_normals, cam, pose, vc)), 0);
  EXPECT_GT(done.rays, 0u);
  EXPECT_LT(done.rays, done.node_rays / 4);  // a node's rays but not all of them
  EXPECT_GE(done.rays, done.nodes);
}

// The pixels marched directly (no grid node on their surface: along the
// wall's silhouette) keep their rays' records too: a box on the ground far
// from most of them marches again only the fallback rays that read it.
TEST_F(Fixture, FallbacksMarchAgainOnlyTheRaysThatReadAChange) {
  SkyViewField field(cam, pose, vc, true);
  const hemisphere::FieldUpdate full = field.compute(depth, normals);
  ASSERT_GT(full.fallbacks, 0u);
  EXPECT_EQ(full.fallback_rays, full.fallback_sky_rays);
  cv::Mat placed = depth.clone();
  placed(cv::Rect(70, 95, 8, 6)).setTo(2.8f);
  cv::Mat placed_normals = normals.clone();
  const cv::Mat normal_changed = take_changed(estimate_normals(placed, cam, pose, nc), placed_normals);
  const hemisphere::FieldUpdate done =
      field.update(placed, placed_normals, depth_changes(placed, depth), normal_changed);
  EXPECT_EQ(differing(field.vsky(), sky_view_factor(placed, placed_normals, cam, pose, vc)), 0);
  EXPECT_GE(done.fallbacks, full.fallbacks / 2);  // every fallback tested
  EXPECT_GT(done.fallback_sky_rays, 0u);
  EXPECT_LT(done.fallback_rays, done.fallback_sky_rays / 2);
}

TEST_F(Fixture, UpdateRefusesWhatItCannotUse) {
  SkyViewField untracked(cam, pose, vc, false);
  untracked.compute(depth, normals);
  const cv::Mat none = cv::Mat::zeros(depth.size(), CV_8U);
  EXPECT_THROW(untracked.update(depth, normals, none, none), std::logic_error);
  SkyViewField field(cam, pose, vc, true);
  field.compute(depth, normals);
  const cv::Mat wrong = cv::Mat::zeros(10, 10, CV_8U);
  EXPECT_THROW(field.update(depth, normals, wrong, none), InputError);
}

}  // namespace
}  // namespace probeless

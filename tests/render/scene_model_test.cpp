#include "probeless/scene_model.hpp"
#include "geometry/synthetic_scene.hpp"
#include "probeless/error.hpp"
#include "render/scene_grid.hpp"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace probeless::test {
namespace {

constexpr double kPi = std::numbers::pi;

Illumination sunny_light() {
  Illumination il;
  il.valid = true;
  il.model = LightModel::SunUniformSky;
  il.sun_direction_enu = cv::normalize(cv::Vec3d(0.3, -0.5, 0.8));
  il.sky_irradiance = {0.30, 0.32, 0.36};
  il.sun_irradiance = {0.9, 0.85, 0.8};
  return il;
}

// A snapshot of an analytic scene; the image is a Lambertian ground of albedo
// rho under the light without interreflections (open ground sees only sky).
SceneSnapshot ground_snapshot(double rho, const Illumination& il) {
  SceneSnapshot s;
  s.camera = test_camera(160, 120, 80);
  s.pose = looking_north(1.6, 60);  // only ground in view
  s.depth = render_depth(Scene{}, s.camera, s.pose);
  s.normals_world = cv::Mat(s.depth.size(), CV_32FC3, cv::Scalar(0, 0, 1));
  s.vsky = cv::Mat(s.depth.size(), CV_32FC1, cv::Scalar(1));
  cv::Vec3f colour;
  const double sz = il.sun_direction_enu[2];
  for (int c = 0; c < 3; ++c)
    colour[c] = static_cast<float>(rho * (il.sky_irradiance[c] + sz * il.sun_irradiance[c]) / kPi);
  s.linear_rgb = cv::Mat(s.depth.size(), CV_32FC3, cv::Scalar(colour[0], colour[1], colour[2]));
  return s;
}

TEST(SceneModel, OpenGroundGetsItsAlbedoBack) {
  const Illumination il = sunny_light();
  SceneModelConfig cfg;
  cfg.step_px = 4;
  const SceneModel m = build_scene_model(ground_snapshot(0.3, il), il, cfg);
  ASSERT_EQ(m.grid_width, 40);
  ASSERT_EQ(m.grid_height, 30);
  int checked = 0;
  for (int y = 0; y < m.albedo.rows; ++y)
    for (int x = 0; x < m.albedo.cols; ++x) {
      const cv::Vec3f a = m.albedo.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], 0.3, 2e-3) << x << "," << y;
      ++checked;
    }
  EXPECT_EQ(checked, 40 * 30);
  EXPECT_LT(m.albedo_change.back(), 1e-4);  // converged
  ASSERT_EQ(m.albedo_image.size(), cv::Size(160, 120));
  EXPECT_NEAR(m.albedo_image.at<cv::Vec3f>(57, 91)[2], 0.3, 2e-3);
}

// The image-sized albedo keeps the texture the 4 px grid averages away.
TEST(SceneModel, TheImageSizedAlbedoKeepsTheTexture) {
  const Illumination il = sunny_light();
  SceneSnapshot s = ground_snapshot(0.3, il);
  for (int y = 0; y < s.linear_rgb.rows; ++y)
    for (int x = 0; x < s.linear_rgb.cols; ++x)
      s.linear_rgb.at<cv::Vec3f>(y, x) *= ((x + y) % 2) ? 1.2f : 0.8f;
  SceneModelConfig cfg;
  cfg.step_px = 4;
  const SceneModel m = build_scene_model(s, il, cfg);
  EXPECT_NEAR(m.albedo.at<cv::Vec3f>(10, 10)[0], 0.3, 2e-3);         // a cell: the mean
  EXPECT_NEAR(m.albedo_image.at<cv::Vec3f>(42, 41)[0], 0.36, 3e-3);  // a bright pixel
  EXPECT_NEAR(m.albedo_image.at<cv::Vec3f>(42, 42)[0], 0.24, 3e-3);  // a dark one
}

// The albedo is relative to the estimate's level: an estimate at half the
// true light gives twice the albedo, above 1, so that rendering under that
// same estimate still gives back the image.
TEST(SceneModel, AnEstimateAtHalfTheLightDoublesTheAlbedoBeyondOne) {
  const Illumination truth = sunny_light();
  Illumination half = truth;
  for (int c = 0; c < 3; ++c) {
    half.sky_irradiance[c] /= 2;
    half.sun_irradiance[c] /= 2;
  }
  SceneModelConfig cfg;
  cfg.step_px = 4;
  const SceneModel m = build_scene_model(ground_snapshot(0.8, truth), half, cfg);
  EXPECT_NEAR(m.albedo.at<cv::Vec3f>(10, 10)[1], 1.6, 5e-3);
  cfg.max_albedo = 1.2f;
  EXPECT_NEAR(build_scene_model(ground_snapshot(0.8, truth), half, cfg).albedo.at<cv::Vec3f>(10, 10)[1], 1.2,
              1e-6);
}

TEST(SceneModel, AFlatGroundIsOneSheetOfTrianglesInWorldCoordinates) {
  const Illumination il = sunny_light();
  SceneModelConfig cfg;
  cfg.step_px = 4;
  const SceneModel m = build_scene_model(ground_snapshot(0.3, il), il, cfg);
  EXPECT_EQ(m.indices.size(), static_cast<std::size_t>(6 * (40 - 1) * (30 - 1)));
  for (const cv::Vec3f& p : m.positions_enu) EXPECT_NEAR(p[2], 0.0, 1e-3);  // the ground is z = 0
  for (const cv::Vec3f& n : m.normals_enu) EXPECT_FLOAT_EQ(n[2], 1.0f);
  EXPECT_NEAR(m.uv.front()[0], 2.5 / 160, 1e-6);  // the pixel (2, 2) of the first cell
  EXPECT_NEAR(m.uv.back()[1], (29 * 4 + 2 + 0.5) / 120, 1e-6);
  // Counter-clockwise as the camera sees it: the triangle's normal faces the camera.
  const cv::Vec3f a = m.positions_enu[m.indices[0]], b = m.positions_enu[m.indices[1]],
                  c = m.positions_enu[m.indices[2]];
  const cv::Vec3f face = (b - a).cross(c - a);
  const cv::Vec3d to_camera = ground_snapshot(0.3, il).pose.camera_position_m - cv::Vec3d(a[0], a[1], a[2]);
  EXPECT_GT(face[0] * to_camera[0] + face[1] * to_camera[1] + face[2] * to_camera[2], 0.0);
}

TEST(SceneModel, NoTrianglesAcrossADepthStep) {
  SceneSnapshot s;
  s.camera = test_camera(160, 120, 80);
  s.pose = looking_north(1.6, 20);
  s.depth = render_depth(Scene{true, true, 6.0, 0.8}, s.camera, s.pose);  // a low wall, ground behind it
  s.normals_world = cv::Mat(s.depth.size(), CV_32FC3, cv::Scalar(0, 0, 1));
  s.vsky = cv::Mat(s.depth.size(), CV_32FC1, cv::Scalar(1));
  s.linear_rgb = cv::Mat(s.depth.size(), CV_32FC3, cv::Scalar::all(0.1));
  SceneModelConfig cfg;
  cfg.step_px = 4;
  cfg.iterations = 1;
  const SceneModel m = build_scene_model(s, sunny_light(), cfg);
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    float lo = 1e9f, hi = -1e9f;
    for (int k = 0; k < 3; ++k) {
      const float y = m.positions_enu[m.indices[t + k]][1];
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    // The wall top (y = 6) and the ground behind it (y > 6.5) are never joined.
    EXPECT_FALSE(lo < 6.05f && hi > 6.5f) << "triangle " << t / 3;
  }
}

// Interreflection: the ground in front of a bright wall is lit by it, so
// dividing by sky and sun alone would overestimate its albedo. The image is
// rendered by the model's own renderer at the true albedos; the iteration
// must come back to them, closer than after its first round.
TEST(SceneModel, IterationRemovesTheWallsLightFromTheGroundsAlbedo) {
  SceneSnapshot s;
  s.camera = test_camera(160, 120, 80);
  s.pose = looking_north(1.6, 25);
  s.depth = render_depth(Scene{true, true, 4.0, 1e6}, s.camera, s.pose);
  const cv::Mat pts = points_world_from_depth(s.depth, s.camera, s.pose);
  s.normals_world = cv::Mat(s.depth.size(), CV_32FC3, cv::Scalar(0, 0, 1));
  for (int y = 0; y < pts.rows; ++y)
    for (int x = 0; x < pts.cols; ++x)
      if (std::abs(pts.at<cv::Vec3f>(y, x)[1] - 4.0f) < 1e-3f)
        s.normals_world.at<cv::Vec3f>(y, x) = {0, -1, 0};
  s.vsky = sky_view_factor(s.depth, s.normals_world, s.camera, s.pose);
  s.linear_rgb = cv::Mat(s.depth.size(), CV_32FC3, cv::Scalar::all(0));
  Illumination il = sunny_light();
  il.sun_direction_enu = cv::normalize(cv::Vec3d(0.2, -0.6, 0.6));  // from the south: lights the wall
  SceneModelConfig cfg;
  cfg.step_px = 4;
  // The image: the truth (ground 0.2, wall 0.8) rendered on the model's grid, painted back at full size.
  const render::SceneGrid g = render::sample_grid(s, cfg.step_px);
  cv::Mat truth(g.depth.size(), CV_32FC3, cv::Scalar::all(0.2));
  for (int i = 0; i < truth.rows; ++i)
    for (int j = 0; j < truth.cols; ++j)
      if (g.normals.at<cv::Vec3f>(i, j)[1] < -0.5f) truth.at<cv::Vec3f>(i, j) = cv::Vec3f::all(0.8f);
  const cv::Mat vis = sun_visibility(g.depth, g.normals, g.camera, s.pose, il.sun_direction_enu, cfg.rays);
  const cv::Mat R = render::render_grid(g, s.pose, truth, vis, il, cfg.bounces, cfg.rays);
  cv::Mat painted;
  cv::resize(R, painted, cv::Size(g.depth.cols * 4, g.depth.rows * 4), 0, 0, cv::INTER_NEAREST);
  painted.copyTo(s.linear_rgb(cv::Rect(0, 0, painted.cols, painted.rows)));

  auto ground_error = [&](int iterations) {
    SceneModelConfig c = cfg;
    c.iterations = iterations;
    const SceneModel m = build_scene_model(s, il, c);
    double err = 0;
    int n = 0;
    for (int i = 0; i < m.grid_height; ++i)
      for (int j = 0; j < m.grid_width; ++j) {
        const cv::Vec3f p = m.positions_enu[static_cast<std::size_t>(i * m.grid_width + j)];
        if (!(p[1] > 2.5f && p[1] < 3.8f && std::abs(p[2]) < 1e-3f)) continue;  // ground before the wall
        err += std::abs(m.albedo.at<cv::Vec3f>(i, j)[1] - 0.2);
        ++n;
      }
    EXPECT_GT(n, 10);
    return n ? err / n : 1.0;
  };
  const double after_one = ground_error(1), after_four = ground_error(4);
  EXPECT_LT(after_four, 0.005);  // the true 0.2 within 0.005
  EXPECT_LT(after_four, 0.5 * after_one);
}

TEST(SceneModel, BadSnapshotsAreNamed) {
  SceneSnapshot s = ground_snapshot(0.3, sunny_light());
  s.vsky = cv::Mat();
  try {
    build_scene_model(s, sunny_light());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vsky"), std::string::npos);
  }
  s = ground_snapshot(0.3, sunny_light());
  SceneModelConfig cfg;
  cfg.step_px = 0;
  EXPECT_THROW(build_scene_model(s, sunny_light(), cfg), InputError);
}

}  // namespace
}  // namespace probeless::test

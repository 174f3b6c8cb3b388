#include "synth/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace probeless;
using namespace probeless::synth;

namespace {

// One long wall along East, its south face at y = 0.
Scene long_wall(double height) {
  Scene s;
  s.boxes.push_back({"wall", kIdWall, Material::Brick, {{0, 0.15, 0}, {400, 0.3, height}, 0}});
  return s;
}

cv::Vec2i project(const ViewCamera& cam, const cv::Vec3d& p) {
  const cv::Vec3d c = cam.R_world_from_camera.t() * (p - cam.centre);
  return {static_cast<int>(std::lround(cam.fx * c[0] / c[2] + cam.cx)),
          static_cast<int>(std::lround(cam.fy * c[1] / c[2] + cam.cy))};
}

}  // namespace

TEST(Renderer, SkyVisibilityOfGroundBeforeALongWallIsAnalytic) {
  // A horizontal element at distance d from an infinitely long wall of height
  // h sees the wall with view factor (1 - d/sqrt(d^2+h^2))/2.
  const Scene s = long_wall(2.0);
  const HemispherePatterns p(4096, 1, 7);
  for (double d : {0.5, 1.0, 3.0}) {
    const double expected = 1.0 - 0.5 * (1.0 - d / std::hypot(d, 2.0));
    const double v = sky_visibility(s, nullptr, {0, -d, 0}, {0, 0, 1}, p.pattern_for(0, 0, 0), p.samples());
    EXPECT_NEAR(v, expected, 3e-3) << "d = " << d;
  }
  const Scene open;
  EXPECT_EQ(sky_visibility(open, nullptr, {0, 0, 0}, {0, 0, 1}, p.pattern_for(0, 0, 0), p.samples()), 1.0);
}

TEST(Renderer, FreeVerticalWallSeesHalfTheSky) {
  const Scene s = long_wall(2.0);
  const HemispherePatterns p(4096, 1, 7);
  const double v = sky_visibility(s, nullptr, {0, 0, 1}, {0, -1, 0}, p.pattern_for(0, 0, 0), p.samples());
  EXPECT_NEAR(v, 0.5, 3e-3);
}

TEST(Renderer, WallOverLitGroundReceivesHalfTheGroundsLight) {
  // A white wall facing south over white, sunlit open ground (sun from the
  // south, so the wall's shadow falls behind it): the lower half of the
  // wall's hemisphere (cosine-weighted share 1/2) sees ground of radiance
  // E_ground / pi, so E_ind = E_ground / 2, E_ground = E_sun s_z + pi L_sky.
  const Scene s = long_wall(2.0);
  Lighting light;
  light.sun_direction = cv::normalize(cv::Vec3d(0, -0.7, 0.6));
  light.E_sun_perp = {600, 580, 520};
  light.L_sky = {70, 74, 80};
  RenderOptions white;
  white.white_surfaces = true;
  const HemispherePatterns p(4096, 1, 7);
  const cv::Vec3f e = indirect_irradiance(s, {0, 0, 1.0}, {0, -1, 0}, p.pattern_for(0, 0, 0), p.samples(),
                                          4096, light, 500, white);
  for (int c = 0; c < 3; ++c) {
    const double ground = light.E_sun_perp[c] * light.sun_direction[2] + CV_PI * light.L_sky[c];
    EXPECT_NEAR(e[c] / (ground / 2), 1.0, 0.02) << c;
  }
  // Open ground far from everything receives nothing.
  const Scene open;
  const cv::Vec3f g = indirect_irradiance(open, {0, 0, 0}, {0, 0, 1}, p.pattern_for(0, 0, 0), p.samples(),
                                          256, light, 500, white);
  EXPECT_EQ(g, cv::Vec3f(0, 0, 0));
}

namespace {

// A walker on open ground (no wall, no box), 160x120, under a clear sun.
struct OpenGround {
  SynthConfig c;
  Scene scene;
  Rig rig;
  Lighting light;
  OpenGround() {
    c.width = 160;
    c.height = 120;
    c.with_wall = false;
    c.with_box = false;
    scene = build_scene(c);
    rig = make_rig(c);
    light.sun_direction =
        cv::Vec3d(0.6747, -0.4036, 0.6179) * (1.0 / cv::norm(cv::Vec3d(0.6747, -0.4036, 0.6179)));
    light.E_sun_perp = {600, 580, 520};
    light.L_sky = {70, 74, 80};
  }
};

// The pixel that sees the ground where the walker's head centre casts its shadow.
cv::Vec2i head_shadow_pixel(const Scene& scene, const StaticView& sv, const Lighting& light, int frame,
                            int n) {
  const PlacedWalker w = place_walker(scene, frame, n);
  const cv::Vec3d g = w.head.centre - light.sun_direction * (w.head.centre[2] / light.sun_direction[2]);
  return project(sv.camera, g);
}

}  // namespace

TEST(Renderer, WalkerCastsShadowAndHidesSky) {
  OpenGround og;
  const SynthConfig& c = og.c;
  const Scene& scene = og.scene;
  const Rig& rig = og.rig;
  Lighting& light = og.light;
  const HemispherePatterns patterns(64, 8, 1), occ(64, 8, 2);
  const RenderOptions options;
  const StaticView sv =
      render_static(scene, make_view(rig, rig.pose.R_world_from_camera, 0), 0, light, patterns, options);
  const int frame = 2, n = 6;
  const FrameRender f = render_frame(scene, sv, light, frame, n, patterns, occ, options);
  EXPECT_GT(cv::countNonZero(f.occluder), 50);

  // The shadow of the head's centre on the ground is in sun shadow.
  const cv::Vec2i px = head_shadow_pixel(scene, sv, light, frame, n);
  ASSERT_TRUE(px[0] >= 0 && px[0] < c.width && px[1] >= 0 && px[1] < c.height);
  EXPECT_EQ(f.sun_shadow.at<std::uint8_t>(px[1], px[0]), 255);
  EXPECT_EQ(f.occluder.at<std::uint8_t>(px[1], px[0]), 0);
  const cv::Vec3f rad = f.radiance.at<cv::Vec3f>(px[1], px[0]);
  const StaticPixel& sp = sv.pixels[static_cast<std::size_t>(px[1]) * c.width + px[0]];
  // In shadow only sky light remains: L = albedo * L_sky * V.
  const double v = f.vsky.at<float>(px[1], px[0]);
  EXPECT_NEAR(rad[1], sp.albedo[1] * light.L_sky[1] * v, 1e-4);
  EXPECT_LT(v, sp.vsky) << "the walker hides some sky from its own shadow";

  // Nowhere does the walker add sky.
  int lower = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const StaticPixel& s = sv.pixels[static_cast<std::size_t>(y) * c.width + x];
      if (s.id == kIdSky || f.occluder.at<std::uint8_t>(y, x)) continue;
      EXPECT_LE(f.vsky.at<float>(y, x), s.vsky);
      lower += f.vsky.at<float>(y, x) < s.vsky;
    }
  EXPECT_GT(lower, 20);
}

TEST(Renderer, AShapedSkyWeighsTheVisibleDirections) {
  SkyShape shape;
  shape.horizon = 0.6;
  shape.circumsolar = 1.8;
  shape.sun = cv::normalize(cv::Vec3d(0.5, 0.2, 0.8));
  const HemispherePatterns p(4096, 1, 7);
  const Scene open;
  double weighted = 0;
  EXPECT_EQ(sky_visibility(open, nullptr, {0, 0, 0}, {0, 0, 1}, p.pattern_for(0, 0, 0), p.samples(), &shape,
                           &weighted),
            1.0);  // the plain view factor stays the uniform sky's
  EXPECT_NEAR(weighted, shape.horizontal_factor(), 0.01);
  // The uniform sky weighs every free direction by 1.
  const Scene s = long_wall(2.0);
  const SkyShape uniform;
  const double v = sky_visibility(s, nullptr, {0, -1, 0}, {0, 0, 1}, p.pattern_for(0, 0, 0), p.samples(),
                                  &uniform, &weighted);
  EXPECT_EQ(weighted, v);
}

// The walker stands between its shadow and the sun, so under a circumsolar sky
// the sky it hides from its shadow is brighter than the sky's mean.
TEST(Renderer, TheWalkerHidesTheBrightSkyAroundTheSun) {
  OpenGround og;
  const SynthConfig& c = og.c;
  const Scene& scene = og.scene;
  const Rig& rig = og.rig;
  Lighting& light = og.light;
  light.sky.circumsolar = 1.8;
  light.sky.sun = light.sun_direction;
  light.sky_horizontal = light.sky.horizontal_factor();
  const HemispherePatterns patterns(256, 8, 1), occ(1024, 8, 2);
  const RenderOptions options;
  const StaticView sv =
      render_static(scene, make_view(rig, rig.pose.R_world_from_camera, 0), 0, light, patterns, options);
  const int frame = 2, n = 6;
  const FrameRender f = render_frame(scene, sv, light, frame, n, patterns, occ, options);
  const cv::Vec2i px = head_shadow_pixel(scene, sv, light, frame, n);
  ASSERT_TRUE(px[0] >= 0 && px[0] < c.width && px[1] >= 0 && px[1] < c.height);
  ASSERT_EQ(f.sun_shadow.at<std::uint8_t>(px[1], px[0]), 255);
  const StaticPixel& sp = sv.pixels[static_cast<std::size_t>(px[1]) * c.width + px[0]];
  const double shaded = f.radiance.at<cv::Vec3f>(px[1], px[0])[1] / (sp.albedo[1] * light.L_sky[1]);
  const double hidden_plain = sp.vsky - f.vsky.at<float>(px[1], px[0]);
  const double hidden_weighted = sp.sky_factor - shaded;  // the shaped sky's light the walker hides
  ASSERT_GT(hidden_plain, 0.005);
  EXPECT_GT(hidden_weighted / hidden_plain, 1.5 * light.sky_horizontal)
      << "the hidden sky is the bright sky around the sun";
  EXPECT_NEAR(sp.sky_factor, light.sky_horizontal * sp.vsky, 0.1);  // open ground: about the mean
}

TEST(Renderer, NoSunMeansEverySurfaceInSunShadow) {
  SynthConfig c;
  c.width = 40;
  c.height = 30;
  const Scene scene = build_scene(c);
  const Rig rig = make_rig(c);
  Lighting light;
  light.sun_present = false;
  light.L_sky = {1, 1, 1};
  const HemispherePatterns patterns(16, 4, 1), occ(16, 4, 2);
  const StaticView sv =
      render_static(scene, make_view(rig, rig.pose.R_world_from_camera, 0), 0, light, patterns, {});
  const FrameRender f = render_frame(scene, sv, light, 0, 3, patterns, occ, {});
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x)
      EXPECT_EQ(f.sun_shadow.at<std::uint8_t>(y, x), std::isfinite(f.depth_m.at<float>(y, x)) ? 255 : 0);
}

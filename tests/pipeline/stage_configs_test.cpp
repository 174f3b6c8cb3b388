#include "probeless/stage_configs.hpp"

#include "geometry/synthetic_scene.hpp"
#include "probeless/geometry.hpp"
#include "probeless/pipeline_config.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless {
namespace {

// Ground points at distance a in front of a long wall of height h, seen by a
// camera high enough to look over it: the wall's top edge is a silhouette
// against the ground behind, as a person is against the scene. A ray from the
// point that passes between two march steps through the wall lands on that
// ground and is taken for open sky unless the steps are fine enough.
// V = 1 - (1 - a / sqrt(a^2 + h^2)) / 2 (the wall hides the band from its top
// down to the horizon).
struct WallScene {
  static constexpr double kWallY = 6, kWallH = 1.5;
  CameraIntrinsics cam = test::test_camera(320, 240, 100);
  Pose pose = test::looking_north(4.0, 35);
  cv::Mat depth, normals, rgb;
  WallScene() {
    test::Scene s;
    s.wall = true;
    s.wall_y = kWallY;
    s.wall_h = kWallH;
    depth = test::render_depth(s, cam, pose);
    normals = cv::Mat(depth.size(), CV_32FC3, cv::Scalar(0, 0, 1));  // exact ground normals
    rgb = cv::Mat(depth.size(), CV_32FC3, cv::Scalar::all(0.5));
  }
  float vsky(double a, const VskyConfig& c) const {
    const cv::Point p = test::project({0, kWallY - a, 0}, cam, pose);
    return gather_hemisphere({p}, depth, normals, rgb, cam, pose, c)[0].vsky;
  }
};

// The gather's V_sky is averaged by the vote over many samples, so its
// direction set's noise may stay, its bias may not: over points from the
// wall's foot to 3 m away its mean must be a fine march's (within what the
// preset's direction set alone leaves: 32 directions, +0.018 here).
TEST(StageConfigs, EveryPresetsGatherIsUnbiasedInFrontOfAWall) {
  const WallScene scene;
  for (const std::string& preset : preset_names()) {
    const VskyConfig gather = gather_config(preset_config(preset));
    VskyConfig fine = gather;
    fine.directions = 1024;
    fine.steps = 192;
    double bias = 0;
    int n = 0;
    for (double a = 0.2; a < 3.0; a += 0.1, ++n) {
      const float reference = scene.vsky(a, fine);
      // The wall's ends are out of view, so a little more sky is seen than
      // the infinitely long wall of the formula hides.
      const double analytic = 1 - (1 - a / std::hypot(a, WallScene::kWallH)) / 2;
      ASSERT_NEAR(reference, analytic, 0.05) << "a = " << a;
      bias += scene.vsky(a, gather) - reference;
    }
    EXPECT_NEAR(bias / n, 0.0, 0.025) << preset;
  }
}

}  // namespace
}  // namespace probeless

#include "probeless/error.hpp"
#include "probeless/geometry.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace probeless {
namespace {

// Depth of the camera-frame plane n.X = c.
cv::Mat plane_depth(const CameraIntrinsics& cam, const cv::Vec3d& n, double c) {
  cv::Mat d(cam.height, cam.width, CV_32F);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const double den = n.dot(cv::Vec3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1));
      d.at<float>(v, u) = den > 0 ? static_cast<float>(c / den) : NAN;
    }
  return d;
}

// Smooth (spatially correlated, sigma 4 px) disparity noise of RMS sigma_px,
// as block matching gives, added to a planar depth map.
void add_correlated_disparity_noise(cv::Mat& depth, const CameraIntrinsics& cam, double sigma_px, int seed) {
  cv::Mat noise(depth.size(), CV_32F);
  cv::RNG(static_cast<std::uint64_t>(seed)).fill(noise, cv::RNG::NORMAL, 0, 1);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 4);
  cv::normalize(noise, noise, 0, 1, cv::NORM_MINMAX);
  noise = (noise - cv::mean(noise)[0]) *
          (sigma_px /
           std::max(1e-6, cv::norm(noise, cv::NORM_L2) / std::sqrt(static_cast<double>(noise.total()))));
  const double k = cam.fx * cam.baseline_m;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      float& z = depth.at<float>(v, u);
      if (std::isfinite(z)) z = static_cast<float>(k / (k / z + noise.at<float>(v, u)));
    }
}

TEST(Normals, TiltedPlaneGivesItsNormalFacingTheCamera) {
  const auto cam = test::test_camera();
  const cv::Vec3d n = cv::normalize(cv::Vec3d(0.3, -0.4, 1.0));  // points away from the camera
  const cv::Mat depth = plane_depth(cam, n, 3.0);
  const Pose pose;  // world = camera
  const cv::Mat normals = estimate_normals(depth, cam, pose);
  const cv::Vec3f got = normals.at<cv::Vec3f>(100, 150);
  EXPECT_NEAR(got.dot(cv::Vec3f(-n)), 1.0, 1e-5);
  EXPECT_NEAR(
      normal_median_error_deg(normals, cv::Mat(depth.size(), CV_32FC3, cv::Scalar(-n[0], -n[1], -n[2]))), 0.0,
      0.05);
}

TEST(Normals, GroundIsUpInTheWorldFrame) {
  const auto cam = test::test_camera();
  const Pose pose = test::looking_north(2.0, 35);
  const cv::Mat normals = estimate_normals(test::render_depth({}, cam, pose), cam, pose);
  const cv::Vec3f n = normals.at<cv::Vec3f>(200, 160);
  EXPECT_NEAR(n[2], 1.0, 1e-4);
}

TEST(Normals, NoSmearingAcrossADepthEdge) {
  // A near box (fronto-parallel, z = 2) in front of a far plane (z = 6).
  const auto cam = test::test_camera();
  cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(6.0f));
  depth(cv::Rect(100, 60, 80, 80)).setTo(2.0f);
  // Tilt the background so the two planes have different normals.
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u)
      if (depth.at<float>(v, u) > 5)
        depth.at<float>(v, u) = static_cast<float>(6.0 / (1 + 0.3 * (u - cam.cx) / cam.fx));
  const cv::Mat normals = estimate_normals(depth, cam, Pose{});
  const cv::Vec3f expected_box(0, 0, -1);
  // Right next to the edge on both sides the normal is that side's own.
  EXPECT_GT(normals.at<cv::Vec3f>(100, 101).dot(expected_box), 0.9999);
  const cv::Vec3f bg = normals.at<cv::Vec3f>(100, 98);
  const cv::Vec3f bg_far = normals.at<cv::Vec3f>(200, 30);
  EXPECT_GT(bg.dot(bg_far), 0.9999);
  EXPECT_LT(bg.dot(expected_box), 0.99);
}

TEST(Normals, CreaseIsSharpOnBothSides) {
  // Wall foot: ground and a vertical wall 5 m north meet in a crease that is
  // continuous in depth. Pixels a few px from it keep their own side's normal.
  const auto cam = test::test_camera();
  const Pose pose = test::looking_north(2.0, 20);
  test::Scene scene;
  scene.wall = true;
  const cv::Mat depth = test::render_depth(scene, cam, pose);
  const cv::Mat normals = estimate_normals(depth, cam, pose);
  const cv::Point foot = test::project({0, 5, 0}, cam, pose);
  for (const int d : {3, 6, 12}) {
    const cv::Vec3f wall = normals.at<cv::Vec3f>(foot.y - d, foot.x);
    const cv::Vec3f ground = normals.at<cv::Vec3f>(foot.y + d, foot.x);
    EXPECT_GT(wall.dot(cv::Vec3f(0, -1, 0)), 0.9995f) << d << " px above the foot";
    EXPECT_GT(ground.dot(cv::Vec3f(0, 0, 1)), 0.9995f) << d << " px below the foot";
  }
}

TEST(Normals, CorrelatedNoiseNeedsAndGetsLargeWindows) {
  // A tilted plane with smooth (spatially correlated) disparity noise of
  // 0.1 px, as block matching gives: the large windows average it out.
  const auto cam = test::test_camera(640, 480, 490);
  const cv::Vec3d n = cv::normalize(cv::Vec3d(0.2, -0.6, 1.0));
  cv::Mat depth = plane_depth(cam, n, 4.0);
  add_correlated_disparity_noise(depth, cam, 0.1, 3);
  const cv::Mat truth(depth.size(), CV_32FC3, cv::Scalar(-n[0], -n[1], -n[2]));
  NormalConfig small;
  small.max_radius = 4;
  const double err_large = normal_median_error_deg(estimate_normals(depth, cam, Pose{}), truth);
  const double err_small = normal_median_error_deg(estimate_normals(depth, cam, Pose{}, small), truth);
  EXPECT_LT(err_large, 1.0);
  EXPECT_GT(err_small, 3 * err_large);
}

TEST(Normals, LowFaceOnTheGroundKeepsItsOwnNormal) {
  // A 0.4 m high vertical face (a kerb, a crate's front) standing on the ground
  // 5 m away, about 40 px tall, continuous in depth with the ground at its
  // foot, under 0.15 px of correlated stereo noise. A 129 px window mostly on
  // the ground fits the face's pixels badly but its whole area within the
  // noise; the face must not take the ground's plane. Measured: 41 % of the
  // face within 8 deg (21 % when windows were judged by their overall RMS
  // only); the rest is the crease blend of the 0.15 px noise.
  const auto cam = test::test_camera(640, 480, 490);
  const Pose pose = test::looking_north(2.0, 20);
  test::Scene scene;
  scene.wall = true;
  scene.wall_h = 0.4;
  scene.wall_y = 5;
  cv::Mat depth = test::render_depth(scene, cam, pose);
  add_correlated_disparity_noise(depth, cam, 0.15, 7);
  const cv::Mat normals = estimate_normals(depth, cam, pose);
  const cv::Point foot = test::project({0, 5, 0}, cam, pose);
  const cv::Point top = test::project({0, 5, 0.4}, cam, pose);
  ASSERT_GT(foot.y - top.y, 20);
  int good = 0, total = 0;
  for (int y = top.y + 2; y <= foot.y - 2; ++y)
    for (int x = 100; x < 540; x += 4) {
      ++total;
      good += normals.at<cv::Vec3f>(y, x).dot(cv::Vec3f(0, -1, 0)) > 0.99f;  // 8 deg
    }
  EXPECT_GT(good, 0.35 * total) << good << " of " << total << " face pixels have the face's normal";
}

TEST(Normals, GravityPriorSnapsNearLevelAndNearPlumbButNotSlopes) {
  // Ground tilted by 4 deg and by 25 deg (world normal), seen from 2 m.
  const auto cam = test::test_camera();
  const Pose pose = test::looking_north(2.0, 35);
  auto tilted_ground = [&](double deg) {
    // Rotating the camera about its x axis by -deg tilts the world's ground
    // by deg in the camera's view, as a ramp rising towards the camera would.
    Pose tilted = test::looking_north(2.0, 35 + deg);
    return test::render_depth({}, cam, tilted);
  };
  auto up_angle = [&](const cv::Mat& depth, double snap) {
    NormalConfig c;
    c.gravity_snap_deg = snap;
    const cv::Vec3f n = estimate_normals(depth, cam, pose, c).at<cv::Vec3f>(200, 160);
    return std::acos(std::clamp(static_cast<double>(n[2]), -1.0, 1.0)) * 180 / CV_PI;
  };
  EXPECT_NEAR(up_angle(tilted_ground(4), 0), 4, 0.05);
  EXPECT_NEAR(up_angle(tilted_ground(4), 10), 0, 1e-3);
  EXPECT_NEAR(up_angle(tilted_ground(25), 10), 25, 0.05);
  // A face 6 deg off plumb (leaning back, facing south-west) is made plumb;
  // its azimuth is kept. plane_depth takes the camera-frame normal pointing
  // away from the camera.
  const double lean = 6 * CV_PI / 180, az = 0.3;
  const cv::Vec3d n_world(-std::sin(az) * std::cos(lean), -std::cos(az) * std::cos(lean), std::sin(lean));
  const cv::Vec3d away = -(pose.R_world_from_camera.t() * n_world);
  const cv::Mat depth = plane_depth(cam, away, 5.0 * away[2]);
  NormalConfig c;
  c.gravity_snap_deg = 10;
  const cv::Vec3f snapped = estimate_normals(depth, cam, pose, c).at<cv::Vec3f>(120, 160);
  const cv::Vec3f raw = estimate_normals(depth, cam, pose).at<cv::Vec3f>(120, 160);
  EXPECT_NEAR(raw[2], std::sin(lean), 1e-3);
  EXPECT_NEAR(snapped[2], 0.0f, 1e-5f);
  EXPECT_NEAR(std::atan2(snapped[0], snapped[1]), std::atan2(n_world[0], n_world[1]), 1e-3);
}

TEST(Normals, CellSizeDoesNotChangeAnExactPlane) {
  const auto cam = test::test_camera();
  const cv::Vec3d n = cv::normalize(cv::Vec3d(-0.5, 0.3, 1.0));
  const cv::Mat depth = plane_depth(cam, n, 2.0);
  const cv::Mat truth(depth.size(), CV_32FC3, cv::Scalar(-n[0], -n[1], -n[2]));
  for (const int cell : {1, 2, 4, 8}) {
    NormalConfig c;
    c.cell_px = cell;
    EXPECT_LT(normal_median_error_deg(estimate_normals(depth, cam, Pose{}, c), truth), 0.05) << cell;
  }
}

TEST(Normals, ThinObjectKeepsItsOwnNormal) {
  // A 3 px wide fronto-parallel post at z = 2 in front of a tilted plane: too
  // thin for any cell plane, it gets the direct fit over its own pixels.
  const auto cam = test::test_camera();
  cv::Mat depth = plane_depth(cam, cv::normalize(cv::Vec3d(0.4, 0, 1.0)), 6.0);
  depth(cv::Rect(150, 40, 3, 160)).setTo(2.0f);
  const cv::Mat normals = estimate_normals(depth, cam, Pose{});
  EXPECT_GT(normals.at<cv::Vec3f>(120, 151).dot(cv::Vec3f(0, 0, -1)), 0.999f);
}

TEST(Normals, InvalidInputsGiveNaNNotACrash) {
  const auto cam = test::test_camera();
  cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(NAN));
  cv::Mat n = estimate_normals(depth, cam, Pose{});
  EXPECT_EQ(cv::countNonZero(n.reshape(1) == n.reshape(1)), 0);  // all NaN
  depth.setTo(INFINITY);
  n = estimate_normals(depth, cam, Pose{});
  EXPECT_EQ(cv::countNonZero(n.reshape(1) == n.reshape(1)), 0);
  depth.setTo(-1.0f);
  n = estimate_normals(depth, cam, Pose{});
  EXPECT_EQ(cv::countNonZero(n.reshape(1) == n.reshape(1)), 0);
  EXPECT_THROW(estimate_normals(cv::Mat(), cam, Pose{}), InputError);
  NormalConfig bad;
  bad.min_radius = 0;
  EXPECT_THROW(estimate_normals(depth, cam, Pose{}, bad), InputError);
  NormalConfig bad_cell;
  bad_cell.cell_px = 0;
  EXPECT_THROW(estimate_normals(depth, cam, Pose{}, bad_cell), InputError);
  // Isolated NaN/Inf pixels inside a valid plane: finite normals around them.
  cv::Mat holes = plane_depth(cam, cv::Vec3d(0, 0, 1), 3.0);
  holes.at<float>(50, 50) = NAN;
  holes.at<float>(60, 60) = INFINITY;
  n = estimate_normals(holes, cam, Pose{});
  EXPECT_TRUE(std::isnan(n.at<cv::Vec3f>(50, 50)[0]));
  EXPECT_NEAR(n.at<cv::Vec3f>(50, 51)[2], -1.0f, 1e-4);
}

}  // namespace
}  // namespace probeless

#include "geometry/hemisphere_marcher.hpp"

#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace probeless {
namespace {

// A tilted plane's depth: its inverse depth is affine in the pixel, 1/Z = a + b x + c y.
cv::Mat plane_depth(cv::Size size, float sigma_q, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma_q);
  cv::Mat d(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      d.at<float>(y, x) = 1.0f / (0.2f + 0.0005f * x + 0.001f * y + (sigma_q > 0 ? noise(rng) : 0.0f));
  return d;
}

TEST(HemisphereMarcher, DepthNoiseIsZeroOnAPlane) {
  const cv::Mat n = hemisphere::depth_noise_m(plane_depth({64, 48}, 0, 1));
  for (int y = 2; y < 46; ++y)
    for (int x = 2; x < 62; ++x) EXPECT_NEAR(n.at<float>(y, x), 0.0f, 1e-4f) << x << "," << y;
}

TEST(HemisphereMarcher, DepthNoiseIsZSquaredTimesTheInverseDepthNoise) {
  const float sigma_q = 0.002f;  // 1/m
  const cv::Mat d = plane_depth({96, 96}, sigma_q, 7), n = hemisphere::depth_noise_m(d);
  // Averaged over the map, sigma_Z / Z^2 recovers sigma_q (the smaller of two
  // estimates biases it low by a few per cent).
  double sum = 0;
  int count = 0;
  for (int y = 4; y < 92; ++y)
    for (int x = 4; x < 92; ++x) {
      const float z = d.at<float>(y, x);
      sum += n.at<float>(y, x) / (z * z);
      ++count;
    }
  EXPECT_NEAR(sum / count, sigma_q, 0.15 * sigma_q);
}

TEST(HemisphereMarcher, ASilhouetteEdgeIsNotDepthNoise) {
  // A noise-free step in depth along x (an object's vertical edge): the
  // vertical second differences are zero beside it, so no noise is read there.
  cv::Mat d(32, 32, CV_32F, cv::Scalar(8.0f));
  d.colRange(16, 32).setTo(2.0f);
  const cv::Mat n = hemisphere::depth_noise_m(d);
  for (int y = 3; y < 29; ++y)
    for (int x = 13; x < 19; ++x) EXPECT_NEAR(n.at<float>(y, x), 0.0f, 1e-5f) << x << "," << y;
}

TEST(HemisphereMarcher, MissingDepthGivesNaNNoise) {
  cv::Mat d(16, 16, CV_32F, cv::Scalar(NAN));
  const cv::Mat n = hemisphere::depth_noise_m(d);
  EXPECT_TRUE(std::isnan(n.at<float>(8, 8)));
}

}  // namespace
}  // namespace probeless

namespace probeless {
namespace {

// The front-face rule on one march, in a camera whose frame is the world's
// (identity pose): depth maps of planes facing the camera.
struct FrontFaceRig {
  CameraIntrinsics cam;
  Pose pose;  // identity: camera frame = world frame
  VskyConfig cfg;
  FrontFaceRig() {
    cam.width = 320;
    cam.height = 240;
    cam.fx = cam.fy = 160;
    cam.cx = 159.5;
    cam.cy = 119.5;
    cfg.steps = 48;
    cfg.back_face_margin_deg = 5;
  }
};

// A ray from in front of a plane at Z = 5 straight away from the camera
// (d = +z) reaches the plane's back when its normal points along +z.
hemisphere::RayEnd march_into_plane(const FrontFaceRig& r, const cv::Vec3f& normal, bool with_normals) {
  const cv::Mat depth(r.cam.height, r.cam.width, CV_32F, cv::Scalar(5));
  const cv::Mat normals(depth.size(), CV_32FC3, cv::Scalar(normal[0], normal[1], normal[2]));
  const hemisphere::Marcher m(depth, r.cam, r.pose, r.cfg, cv::Mat(), with_normals ? normals : cv::Mat());
  return m.march({0, 0, 4.5f}, {0, 0, 1});
}

TEST(HemisphereMarcher, AFrontFaceStopsTheRayAndABackFaceDoesNot) {
  const FrontFaceRig r;
  const cv::Vec3f facing_camera(0, 0, -1), facing_away(0, 0, 1);
  const auto front = march_into_plane(r, facing_camera, true);
  EXPECT_TRUE(front.hit);
  EXPECT_TRUE(front.blocked);
  const auto back = march_into_plane(r, facing_away, true);
  EXPECT_FALSE(back.hit) << "a back face is no surface for the ray";
  EXPECT_TRUE(back.blocked) << "but the first surface is still reported";
  const auto untold = march_into_plane(r, facing_away, false);
  EXPECT_TRUE(untold.hit) << "without normals every surface stops the ray";
  EXPECT_TRUE(untold.blocked);
}

TEST(HemisphereMarcher, TheBackFaceMarginKeepsNearGrazingSurfacesAsHits) {
  FrontFaceRig r;
  // n.d = sin(a) for d = +z: 4 deg is within the 5 deg margin (a hit), 6 deg beyond it.
  auto tilted = [](double deg) {
    const double a = deg * std::numbers::pi / 180.0;
    return cv::Vec3f(static_cast<float>(std::cos(a)), 0, static_cast<float>(std::sin(a)));
  };
  EXPECT_TRUE(march_into_plane(r, tilted(4), true).hit);
  EXPECT_FALSE(march_into_plane(r, tilted(6), true).hit);
  EXPECT_TRUE(march_into_plane(r, tilted(-30), true).hit);
  r.cfg.back_face_margin_deg = 10;
  EXPECT_TRUE(march_into_plane(r, tilted(6), true).hit);
  EXPECT_FALSE(march_into_plane(r, tilted(12), true).hit);
  // A missing normal cannot tell: the surface stops the ray.
  EXPECT_TRUE(march_into_plane(r, cv::Vec3f(NAN, NAN, NAN), true).hit);
}

TEST(HemisphereMarcher, WithinTheOccludersExtentABackFaceIsItsUnseenSide) {
  const FrontFaceRig r;
  const cv::Mat depth(r.cam.height, r.cam.width, CV_32F, cv::Scalar(5));
  const cv::Mat away(depth.size(), CV_32FC3, cv::Scalar(0, 0, 1));
  // A solid 0.4 m deep behind its seen front: the ray inside it meets the body.
  const cv::Mat body(depth.size(), CV_32F, cv::Scalar(0.4));
  const auto end =
      hemisphere::Marcher(depth, r.cam, r.pose, r.cfg, body, away).march({0, 0, 4.5f}, {0, 0, 1});
  EXPECT_TRUE(end.hit);
  EXPECT_TRUE(end.on_occluder);
  const cv::Mat none(depth.size(), CV_32F, cv::Scalar(0));
  EXPECT_FALSE(
      hemisphere::Marcher(depth, r.cam, r.pose, r.cfg, none, away).march({0, 0, 4.5f}, {0, 0, 1}).hit);
}

TEST(HemisphereMarcher, ARayMarchesPastABackFaceToTheFrontFaceBehindIt) {
  const FrontFaceRig r;
  // Left half a spurious surface at Z = 3 facing away from the camera, right
  // half a wall at Z = 6 facing it; the ray starts before the spurious one
  // on the left and crosses to the right as it goes deeper.
  cv::Mat depth(r.cam.height, r.cam.width, CV_32F), normals(depth.size(), CV_32FC3);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const bool left = x < r.cam.cx;
      depth.at<float>(y, x) = left ? 3.0f : 6.0f;
      normals.at<cv::Vec3f>(y, x) = left ? cv::Vec3f(0, 0, 1) : cv::Vec3f(0, 0, -1);
    }
  const cv::Vec3f o(-0.5f, 0, 2.8f), d = cv::normalize(cv::Vec3f(1, 0, 2));
  const auto plain = hemisphere::Marcher(depth, r.cam, r.pose, r.cfg).march(o, d);
  ASSERT_TRUE(plain.hit);
  EXPECT_LT(plain.x, r.cam.cx) << "without the rule the spurious surface stops it";
  const auto told = hemisphere::Marcher(depth, r.cam, r.pose, r.cfg, cv::Mat(), normals).march(o, d);
  ASSERT_TRUE(told.hit);
  EXPECT_GT(told.x, r.cam.cx) << "with it the ray goes on to the wall";
  EXPECT_TRUE(told.blocked);
}

TEST(HemisphereMarcher, ABackFaceMarginOutsideZeroToNinetyDegreesIsRejected) {
  FrontFaceRig r;
  const cv::Mat depth(r.cam.height, r.cam.width, CV_32F, cv::Scalar(5));
  const cv::Mat normals(depth.size(), CV_32FC3, cv::Scalar(0, 0, -1));
  r.cfg.back_face_margin_deg = -1;
  EXPECT_THROW(hemisphere::check_inputs("test", depth, normals, r.cam, r.cfg), InputError);
  r.cfg.back_face_margin_deg = 90;
  EXPECT_THROW(hemisphere::check_inputs("test", depth, normals, r.cam, r.cfg), InputError);
  r.cfg.back_face_margin_deg = NAN;
  EXPECT_THROW(hemisphere::check_inputs("test", depth, normals, r.cam, r.cfg), InputError);
  r.cfg.back_face_margin_deg = 0;
  EXPECT_NO_THROW(hemisphere::check_inputs("test", depth, normals, r.cam, r.cfg));
}

}  // namespace
}  // namespace probeless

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

// ------------------------------------------------ fitting against a reference

// Whether two normals are the same bits, NaN equal to NaN.
bool same_normal(const cv::Vec3f& a, const cv::Vec3f& b) {
  for (int k = 0; k < 3; ++k)
    if (!(a[k] == b[k]) && !(std::isnan(a[k]) && std::isnan(b[k]))) return false;
  return true;
}

int differing_pixels(const cv::Mat& a, const cv::Mat& b, const cv::Rect& where) {
  int n = 0;
  for (int y = where.y; y < where.y + where.height; ++y)
    for (int x = where.x; x < where.x + where.width; ++x)
      n += !same_normal(a.at<cv::Vec3f>(y, x), b.at<cv::Vec3f>(y, x));
  return n;
}

// A noisy tilted ground-like plane, the static scene of these tests.
cv::Mat noisy_scene(const CameraIntrinsics& cam) {
  cv::Mat depth = plane_depth(cam, cv::normalize(cv::Vec3d(0.2, -0.6, 1.0)), 4.0);
  add_correlated_disparity_noise(depth, cam, 0.1, 7);
  return depth;
}

TEST(Normals, AGivenBufferIsWrittenWhollyAndAMisSizedOneIsLeftAlone) {
  const auto cam = test::test_camera(640, 480, 490);
  cv::Mat depth = noisy_scene(cam);
  depth(cv::Rect(100, 100, 40, 30)).setTo(NAN);  // holes: their normals are NaN, written too
  const cv::Mat fresh = estimate_normals(depth, cam, Pose{});
  // A recycled buffer holds the previous frame's normals (here: garbage).
  cv::Mat buffer(depth.size(), CV_32FC3, cv::Scalar(7, 7, 7));
  const cv::Mat written = estimate_normals(depth, cam, Pose{}, NormalConfig{}, buffer);
  EXPECT_EQ(written.data, buffer.data);
  EXPECT_EQ(differing_pixels(written, fresh, cv::Rect(0, 0, depth.cols, depth.rows)), 0);
  const cv::Mat small(10, 10, CV_32FC3, cv::Scalar(7, 7, 7)), wrong_type(depth.size(), CV_32FC1, 7.0);
  for (const cv::Mat& unusable : {small, wrong_type}) {
    const cv::Mat n = estimate_normals(depth, cam, Pose{}, NormalConfig{}, unusable);
    EXPECT_NE(n.data, unusable.data);
    EXPECT_EQ(differing_pixels(n, fresh, cv::Rect(0, 0, depth.cols, depth.rows)), 0);
  }
  EXPECT_EQ(small.at<cv::Vec3f>(0, 0)[0], 7.0f);
}

TEST(NormalsWithReference, UnchangedDepthTakesTheReferenceAndEqualsAFullFit) {
  const auto cam = test::test_camera();
  const cv::Mat depth = noisy_scene(cam);
  const cv::Mat full = estimate_normals(depth, cam, Pose{});
  const NormalEstimate got =
      estimate_normals(depth, cam, Pose{}, NormalConfig{}, NormalReference{depth, full});
  EXPECT_EQ(got.changed_cells, 0u);
  EXPECT_EQ(got.fitted_px, 0u);
  EXPECT_EQ(differing_pixels(got.normals_world, full, cv::Rect(0, 0, cam.width, cam.height)), 0);
  EXPECT_NE(got.normals_world.data, full.data);  // a copy: the reference's map is never edited
}

TEST(NormalsWithReference, DepthWithinTheToleranceCountsAsUnchanged) {
  const auto cam = test::test_camera();
  const cv::Mat reference = noisy_scene(cam);
  const cv::Mat full = estimate_normals(reference, cam, Pose{});
  cv::Mat depth = reference.clone();
  add_correlated_disparity_noise(depth, cam, 0.03, 11);  // max |dw| well below 0.25 px
  const NormalEstimate got =
      estimate_normals(depth, cam, Pose{}, NormalConfig{}, NormalReference{reference, full});
  EXPECT_EQ(got.changed_cells, 0u);
  NormalConfig strict;
  strict.reuse_tolerance_px = 0.001f;
  const NormalEstimate refit = estimate_normals(depth, cam, Pose{}, strict, NormalReference{reference, full});
  EXPECT_GT(refit.changed_cells, 0u);
}

// A fronto-parallel box at 2 m standing in the noisy scene.
struct BoxScene {
  cv::Rect box{140, 90, 30, 40};
  cv::Mat reference, reference_normals, depth;
  explicit BoxScene(const CameraIntrinsics& cam) {
    reference = noisy_scene(cam);
    reference_normals = estimate_normals(reference, cam, Pose{});
    depth = reference.clone();
    depth(box).setTo(2.0f);
  }
};

TEST(NormalsWithReference, AChangedPatchIsFittedExactlyAsAFullFitFitsIt) {
  const auto cam = test::test_camera();
  const BoxScene s(cam);
  const NormalConfig config;
  const NormalEstimate got =
      estimate_normals(s.depth, cam, Pose{}, config, NormalReference{s.reference, s.reference_normals});
  const cv::Mat full = estimate_normals(s.depth, cam, Pose{}, config);
  // The box's cells (30x40 px from (140, 90), on 4 px cells: 8x11 cells),
  // and a cell around them, are fitted; nothing else.
  EXPECT_EQ(got.changed_cells, 8u * 11u);
  EXPECT_EQ(got.fitted_px, 10u * 13u * 16u);
  const cv::Rect fitted(136, 84, 40, 52);
  EXPECT_EQ(differing_pixels(got.normals_world, full, fitted), 0);
  EXPECT_GT(got.normals_world.at<cv::Vec3f>(110, 155).dot(cv::Vec3f(0, 0, -1)), 0.9999f);
  // Outside: the reference's normals.
  const cv::Rect above(0, 0, cam.width, fitted.y);
  EXPECT_EQ(differing_pixels(got.normals_world, s.reference_normals, above), 0);
  EXPECT_GT(differing_pixels(got.normals_world, s.reference_normals, fitted), 0);
}

// What taking the reference costs against fitting the whole map again: the
// box moves the noise level (a median over the whole map) and enters the
// windows up to 2 max_radius around it, so a full fit chooses some
// neighbouring windows differently; on this scene by a fraction of a degree.
TEST(NormalsWithReference, TheReferenceOutsideTheChangeIsCloseToAFullFit) {
  const auto cam = test::test_camera();
  const BoxScene s(cam);
  const NormalEstimate got = estimate_normals(s.depth, cam, Pose{}, NormalConfig{},
                                              NormalReference{s.reference, s.reference_normals});
  const cv::Mat full = estimate_normals(s.depth, cam, Pose{});
  cv::Mat outside = got.normals_world.clone();
  outside(cv::Rect(136, 84, 40, 52)).setTo(cv::Scalar(NAN, NAN, NAN));
  EXPECT_LT(normal_median_error_deg(outside, full), 0.05);
}

TEST(NormalsWithReference, NaNDepthAndUnusableReferences) {
  const auto cam = test::test_camera();
  const cv::Mat reference = noisy_scene(cam);
  const cv::Mat normals = estimate_normals(reference, cam, Pose{});
  // Depth lost where the reference had some: those cells are changed, and NaN.
  cv::Mat depth = reference.clone();
  depth(cv::Rect(40, 40, 8, 8)).setTo(NAN);
  NormalEstimate got =
      estimate_normals(depth, cam, Pose{}, NormalConfig{}, NormalReference{reference, normals});
  EXPECT_EQ(got.changed_cells, 4u);
  EXPECT_TRUE(std::isnan(got.normals_world.at<cv::Vec3f>(44, 44)[0]));
  // NaN in both maps is no change.
  cv::Mat holed = reference.clone();
  holed(cv::Rect(40, 40, 8, 8)).setTo(NAN);
  got = estimate_normals(holed, cam, Pose{}, NormalConfig{},
                         NormalReference{holed, estimate_normals(holed, cam, Pose{})});
  EXPECT_EQ(got.changed_cells, 0u);
  // No depth at all: every normal NaN.
  const cv::Mat none(reference.size(), CV_32F, cv::Scalar(NAN));
  got = estimate_normals(none, cam, Pose{}, NormalConfig{}, NormalReference{reference, normals});
  EXPECT_EQ(cv::countNonZero(got.normals_world.reshape(1) == got.normals_world.reshape(1)), 0);
  // An empty or mis-sized reference: a full fit.
  const cv::Mat full = estimate_normals(depth, cam, Pose{});
  for (const NormalReference& unusable :
       {NormalReference{}, NormalReference{reference(cv::Rect(0, 0, 100, 100)).clone(), normals}}) {
    got = estimate_normals(depth, cam, Pose{}, NormalConfig{}, unusable);
    EXPECT_EQ(got.fitted_px, depth.total());
    EXPECT_EQ(differing_pixels(got.normals_world, full, cv::Rect(0, 0, cam.width, cam.height)), 0);
  }
  NormalConfig bad;
  bad.reuse_tolerance_px = -1;
  EXPECT_THROW(estimate_normals(depth, cam, Pose{}, bad, NormalReference{reference, normals}), InputError);
}

}  // namespace
}  // namespace probeless

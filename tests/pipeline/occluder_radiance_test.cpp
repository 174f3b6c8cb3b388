#include "pipeline/occluder_radiance.hpp"

#include "geometry/synthetic_scene.hpp"
#include "probeless/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace probeless {
namespace {

// The sun in the south at 30 degrees: s = (0, -cos 30, sin 30).
const cv::Vec3d kSun(0, -std::cos(std::numbers::pi / 6), 0.5);

OccluderLight light(double k_red, double k_green, double k_blue, double albedo) {
  OccluderLight l;
  l.active = true;
  l.sun_enu = kSun;
  l.k = {k_red, k_green, k_blue};
  l.ground_albedo = {albedo, albedo, albedo};
  return l;
}

Illumination sunny() {
  Illumination i;
  i.valid = true;
  i.sun_present = true;
  i.ratio_sun_over_sky = {6, 4, 2};
  i.ground_albedo = {0.3, 0.3, 0.3};
  return i;
}

// 8 x 6 px, level, looking north (camera z = north, y = down): the surface
// facing it faces south.
CameraIntrinsics camera() { return test::test_camera(8, 6, 10); }
Pose looking_north() { return test::looking_north(0, 0); }

}  // namespace

TEST(UnsunlitFraction, AVerticalSurfaceFacingTheSunKeepsItsSkyAndBounce) {
  // V = 1/2, b = 0.2 (1 + 4 * 0.5) / 2 = 0.3, sun term 4 cos 30.
  const cv::Vec3d n(0, -1, 0);
  const double expected = 0.8 / (0.8 + 4 * std::cos(std::numbers::pi / 6));
  EXPECT_NEAR(unsunlit_fraction(n, kSun, 4, 0.2), expected, 1e-12);
  // Without a ground to bounce light, the sky alone: 0.5 / (0.5 + k n.s).
  EXPECT_NEAR(unsunlit_fraction(n, kSun, 4, 0), 0.5 / (0.5 + 4 * std::cos(std::numbers::pi / 6)), 1e-12);
}

TEST(UnsunlitFraction, ASurfaceTheSunDoesNotReachIsAsItIs) {
  EXPECT_EQ(unsunlit_fraction(cv::Vec3d(0, 1, 0), kSun, 4, 0.2), 1.0);   // faces north, away from the sun
  EXPECT_EQ(unsunlit_fraction(cv::Vec3d(0, -1, 0), kSun, 0, 0.2), 1.0);  // no sun
  // Up-facing: V = 1, no bounce, sun term k s_z.
  EXPECT_NEAR(unsunlit_fraction(cv::Vec3d(0, 0, 1), kSun, 4, 0.2), 1.0 / 3.0, 1e-12);
}

TEST(OccluderLight, ActiveOnlyUnderASun) {
  const OccluderLight on = occluder_light_of(sunny(), cv::Vec3d(0, -2, 0));
  EXPECT_TRUE(on.active);
  EXPECT_NEAR(on.sun_enu[1], -1.0, 1e-12) << "the direction is made unit";
  EXPECT_EQ(on.k[0], 6.0);
  Illumination none = sunny();
  none.sun_present = false;
  EXPECT_FALSE(occluder_light_of(none, kSun).active);
  Illumination invalid = sunny();
  invalid.valid = false;
  EXPECT_FALSE(occluder_light_of(invalid, kSun).active);
  Illumination nan_k = sunny();
  nan_k.ratio_sun_over_sky[2] = NAN;
  EXPECT_FALSE(occluder_light_of(nan_k, kSun).active);
}

TEST(UnsunlitRadiance, OnlyTheObjectsPixelsChangeByTheirFraction) {
  cv::Mat rgb(6, 8, CV_32FC3, cv::Scalar(0.4, 0.3, 0.2));
  cv::Mat normals(6, 8, CV_32FC3, cv::Scalar(0, 0, 1));
  normals(cv::Rect(2, 1, 3, 4)).setTo(cv::Scalar(0, -1, 0));  // the object faces the camera and the sun
  cv::Mat object(6, 8, CV_32F, cv::Scalar(0));
  object(cv::Rect(2, 1, 3, 4)).setTo(0.3);
  const OccluderLight l = light(6, 4, 2, 0.25);
  const cv::Mat out = unsunlit_radiance(rgb, normals, object, camera(), looking_north(), l);
  ASSERT_EQ(out.type(), CV_32FC3);
  const cv::Vec3d n(0, -1, 0);
  const cv::Vec3f p = out.at<cv::Vec3f>(2, 3);
  EXPECT_NEAR(p[0], 0.4 * unsunlit_fraction(n, kSun, 6, 0.25), 1e-6);
  EXPECT_NEAR(p[1], 0.3 * unsunlit_fraction(n, kSun, 4, 0.25), 1e-6);
  EXPECT_NEAR(p[2], 0.2 * unsunlit_fraction(n, kSun, 2, 0.25), 1e-6);
  EXPECT_LT(p[0] / 0.4f, p[2] / 0.2f) << "the channel with more sun loses more";
  EXPECT_EQ(out.at<cv::Vec3f>(0, 0), cv::Vec3f(0.4f, 0.3f, 0.2f)) << "off the object: the image";
  EXPECT_EQ(rgb.at<cv::Vec3f>(2, 3), cv::Vec3f(0.4f, 0.3f, 0.2f)) << "the input is left as it is";
}

TEST(UnsunlitRadiance, IntoABufferTheSameInItsMemory) {
  cv::Mat rgb(6, 8, CV_32FC3, cv::Scalar(0.4, 0.3, 0.2));
  cv::Mat normals(6, 8, CV_32FC3, cv::Scalar(0, -1, 0));
  cv::Mat object(6, 8, CV_32F, cv::Scalar(0));
  object(cv::Rect(2, 1, 3, 4)).setTo(0.3);
  const OccluderLight l = light(6, 4, 2, 0.25);
  const cv::Mat fresh = unsunlit_radiance(rgb, normals, object, camera(), looking_north(), l);
  cv::Mat buffer(6, 8, CV_32FC3, cv::Scalar(9, 9, 9));
  const uchar* kept = buffer.data;
  const cv::Mat out = unsunlit_radiance(rgb, normals, object, camera(), looking_north(), l, &buffer);
  EXPECT_EQ(out.data, kept);
  EXPECT_EQ(cv::norm(out, fresh, cv::NORM_INF), 0.0);
  cv::Mat small(2, 2, CV_32FC3);  // another size: made right
  EXPECT_EQ(cv::norm(unsunlit_radiance(rgb, normals, object, camera(), looking_north(), l, &small), fresh,
                     cv::NORM_INF),
            0.0);
}

TEST(UnsunlitRadiance, AnObjectPixelWithoutANormalFacesTheCamera) {
  cv::Mat rgb(6, 8, CV_32FC3, cv::Scalar(0.4, 0.4, 0.4));
  cv::Mat normals(6, 8, CV_32FC3, cv::Scalar(NAN, NAN, NAN));
  cv::Mat object(6, 8, CV_32F, cv::Scalar(0));
  object.at<float>(2, 3) = 0.3f;  // near the image's middle: the camera's own direction, north
  const cv::Mat out = unsunlit_radiance(rgb, normals, object, camera(), looking_north(), light(4, 4, 4, 0));
  const double f = unsunlit_fraction(cv::Vec3d(0, -1, 0), kSun, 4, 0);
  EXPECT_NEAR(out.at<cv::Vec3f>(2, 3)[0], 0.4 * f, 0.4 * f * 0.02);  // pixel (3, 2) is 0.05 rad off-axis
}

TEST(UnsunlitRadiance, WithoutASunTheImageHolds) {
  cv::Mat rgb(6, 8, CV_32FC3, cv::Scalar(0.4, 0.3, 0.2));
  cv::Mat normals(6, 8, CV_32FC3, cv::Scalar(0, -1, 0));
  cv::Mat object(6, 8, CV_32F, cv::Scalar(1));
  const cv::Mat out = unsunlit_radiance(rgb, normals, object, camera(), looking_north(), OccluderLight{});
  EXPECT_EQ(out.data, rgb.data);
}

TEST(UnsunlitRadiance, MapsOfOtherSizesAreAnError) {
  cv::Mat rgb(6, 8, CV_32FC3, cv::Scalar(0.4, 0.3, 0.2));
  cv::Mat normals(6, 8, CV_32FC3, cv::Scalar(0, -1, 0));
  cv::Mat object(5, 8, CV_32F, cv::Scalar(1));
  EXPECT_THROW(unsunlit_radiance(rgb, normals, object, camera(), looking_north(), light(4, 4, 4, 0)),
               InputError);
}

}  // namespace probeless

// The camera's exposure metadata in the shadow stage: a recording whose
// frames carry exposure_us/gain_db gives the gain between the compared frames
// from the camera, not from the images.
#include "drivers/tiny_recording.hpp"
#include "probeless/frame.hpp"
#include "probeless/recording.hpp"
#include "probeless/shadow.hpp"
#include "synthetic_scene.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

namespace probeless {
namespace {

// The 8-bit sRGB image the scene's frame was linearised from.
cv::Mat encoded_of(const LinearImage& linear) {
  cv::Mat out(linear.rgb.size(), CV_8UC3);
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x)
      for (int c = 0; c < 3; ++c)
        out.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(
            std::lround(255.0 * encode_value(linear.rgb.at<cv::Vec3f>(y, x)[c], CameraResponse{})));
  return out;
}

// Frames 0 and 1 in sunshine at exposure 4000 us, 0 dB; frame 2 under a
// cloud (no sun) after the camera's auto exposure went to 5000 us and 1.9382
// dB (x 1.25 x 1.25 = x 1.5625). `with_metadata` false: the same images
// without the camera's values.
std::filesystem::path write_recording(const std::filesystem::path& dir, bool with_metadata) {
  test::SyntheticScene sunny, cloudy;
  cloudy.sun = false;
  cloudy.occluder = sunny.occluder = false;
  const double step = 1.25 * 1.25;
  cloudy.exposure = [step](int) { return step; };
  Rig rig = test::tiny_rig();
  rig.camera.width = sunny.size.width;
  rig.camera.height = sunny.size.height;
  RecordingWriter writer(dir, rig);
  for (int i = 0; i < 3; ++i) {
    Frame f;
    f.index = i;
    f.t = sunny.t(i);
    f.left = encoded_of((i < 2 ? sunny : cloudy).render(i).image);
    f.right = f.left.clone();
    if (with_metadata) {
      f.exposure.exposure_us = i < 2 ? 4000.0 : 5000.0;
      f.exposure.gain_db = i < 2 ? 0.0 : 20.0 * std::log10(1.25);
    }
    writer.write(f);
  }
  return dir;
}

// The shadow stage's result for frame 2 (compared with frame 0, 0.5 s before).
ShadowFrameResult third_frame(const std::filesystem::path& dir) {
  const RecordingReader reader(dir);
  ShadowDetector detector;
  ShadowFrameResult out;
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Frame f = reader.load(i);
    const LinearImage linear = linearise(f.left, reader.rig().camera.response);
    const cv::Mat disparity(linear.rgb.size(), CV_32F, cv::Scalar(10.0f));
    out = detector.process(f.t, f.index, linear, disparity, {}, {}, relative_exposure(f.exposure));
  }
  return out;
}

TEST(ShadowDetectorExposure, TheCamerasExposureRatioIsTheGainAndTheImagesEstimateItWithout) {
  test::TempDir with, without;
  const ShadowFrameResult known = third_frame(write_recording(with.path(), true));
  const ShadowFrameResult estimated = third_frame(write_recording(without.path(), false));
  ASSERT_TRUE(known.compared && estimated.compared);
  EXPECT_EQ(known.reference_index, 0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(known.gain[c], 1.5625, 1e-5) << c;
  // Without metadata the cloud is taken for the camera turning down: the
  // estimate is the exposure step times the cloud's darkening, sky / (sky + sun)
  // per channel (well below 1.5625, and bluer).
  const test::SyntheticScene scene;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(estimated.gain[c], 1.5625 * scene.r()[c], 0.02) << c;
  EXPECT_GT(estimated.gain[2], estimated.gain[0]);
}

TEST(ShadowDetectorExposure, RelativeExposureIsExposureTimesLinearGain) {
  ExposureInfo e;
  EXPECT_FALSE(relative_exposure(e));
  e.gain_db = 6.0;
  EXPECT_FALSE(relative_exposure(e));  // a gain without an exposure time says nothing
  e.exposure_us = 1000;
  EXPECT_NEAR(*relative_exposure(e), 1000 * std::pow(10.0, 0.3), 1e-9);
  e.gain_db.reset();
  EXPECT_FALSE(relative_exposure(e));  // the gain may have changed unseen
  e.gain_db = 0.0;
  EXPECT_NEAR(*relative_exposure(e), 1000, 1e-12);
  e.exposure_us = 0;
  EXPECT_FALSE(relative_exposure(e));
}

}  // namespace
}  // namespace probeless

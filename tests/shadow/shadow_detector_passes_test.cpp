// The detector's row scan (the colour test inside the classifying scan, after
// the depth pass and the flood) must mark what the stage's tests mark when
// each runs over the whole frame on its own: the same moving object, the same
// darkened and brightened pixels, the same counts.
#include "probeless/shadow.hpp"
#include "shadow/colour_change.hpp"
#include "shadow/depth_change.hpp"
#include "shadow/noise_estimate.hpp"
#include "synthetic_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace probeless {
namespace {

using test::SyntheticScene;

struct FullFrameMarks {
  cv::Mat code;    // CV_8UC1, shadow::ColourChange per pixel
  cv::Mat object;  // CV_8UC1, 255 = the moving object
};

// Each test over the whole frame, one after the other, with the noise
// estimate the detector makes for the pair.
FullFrameMarks mark_separately(const SyntheticScene::Rendered& now, const SyntheticScene::Rendered& ref,
                               const ShadowConfig& config) {
  shadow::NoiseConfig nc;
  nc.subsample_step = config.subsample_step;
  nc.disparity_k_sigma = config.disparity_k_sigma;
  nc.min_disparity_change_px = config.min_disparity_change_px;
  nc.disparity_noise_quantile = config.disparity_noise_quantile;
  shadow::NoiseScratch scratch;
  const shadow::NoiseEstimate noise =
      shadow::estimate_noise(now.image.rgb, now.image.flags, now.disparity, ref.image.rgb, ref.image.flags,
                             ref.disparity, nc, scratch);
  const cv::Size size = now.image.rgb.size();
  FullFrameMarks m{cv::Mat(size, CV_8UC1), cv::Mat::zeros(size, CV_8UC1)};
  const auto k = static_cast<float>(config.intensity_k_sigma);
  for (int y = 0; y < size.height; ++y)
    shadow::colour_change_row(now.image.rgb.ptr<cv::Vec3f>(y), ref.image.rgb.ptr<cv::Vec3f>(y),
                              now.image.flags.ptr<std::uint8_t>(y), ref.image.flags.ptr<std::uint8_t>(y),
                              size.width, noise.gain, k, noise, shadow::UnchangedBound{},
                              m.code.ptr<std::uint8_t>(y));  // no bound: the exact test everywhere
  const float weak = noise.disparity_threshold_px;
  const auto strong = static_cast<float>(config.strong_disparity_change_px);
  const shadow::DepthChangeThresholds t{weak, std::max(weak, strong), strong > 0};
  cv::Mat weak_change(size, CV_8UC1);
  std::vector<int> seeds;
  for (int y = 0; y < size.height; ++y)
    shadow::mark_depth_change_row(now.disparity.ptr<float>(y), ref.disparity.ptr<float>(y), size.width, t,
                                  weak_change.ptr<std::uint8_t>(y), y * size.width, seeds);
  shadow::grow_from_seeds(weak_change, seeds, m.object);
  return m;
}

// A pixel's class as the marks decide it before any candidate test: the
// object is moving; a darkened pixel off it is classified further (anything
// but unchanged or moving); a brightened usable one is brightened.
TEST(ShadowDetectorPasses, RowScanMarksWhatTheFullFramePassesMark) {
  for (const double noise_dn : {0.0, 2.0}) {
    SyntheticScene scene;
    scene.noise_dn = noise_dn;
    scene.wet = true;  // darkening that is not a shadow, in the frames compared
    ShadowDetector detector;
    std::vector<SyntheticScene::Rendered> frames;
    ShadowFrameResult last;
    for (int i = 0; i < 5; ++i) {
      frames.push_back(scene.render(i));
      last = detector.process(scene.t(i), i, frames.back().image, frames.back().disparity);
    }
    ASSERT_TRUE(last.compared);
    ASSERT_EQ(last.reference_index, 2);
    const FullFrameMarks m = mark_separately(frames[4], frames[2], detector.config());
    using C = ShadowPixelClass;
    std::int64_t darkened = 0, brightened = 0, moving = 0;
    for (int y = 0; y < m.code.rows; ++y)
      for (int x = 0; x < m.code.cols; ++x) {
        const auto cls = static_cast<C>(last.classification.at<std::uint8_t>(y, x));
        const std::uint8_t code = m.code.at<std::uint8_t>(y, x);
        const bool object = m.object.at<std::uint8_t>(y, x) != 0;
        const bool usable = (frames[4].image.flags.at<std::uint8_t>(y, x) |
                             frames[2].image.flags.at<std::uint8_t>(y, x)) == 0 &&
                            std::isfinite(frames[4].disparity.at<float>(y, x)) &&
                            std::isfinite(frames[2].disparity.at<float>(y, x));
        darkened += code == shadow::kDarker;
        ASSERT_EQ(last.moving.at<std::uint8_t>(y, x), object ? 255 : 0) << x << ", " << y;
        if (object) {
          ++moving;
          ASSERT_EQ(cls, C::kMoving) << x << ", " << y;
        } else if (code == shadow::kDarker) {
          ASSERT_NE(cls, C::kUnchanged) << x << ", " << y;
          ASSERT_NE(cls, C::kMoving) << x << ", " << y;
        } else if (code == shadow::kBrighter && usable) {
          ++brightened;
          ASSERT_EQ(cls, C::kBrightened) << x << ", " << y;
        } else {
          ASSERT_EQ(cls, C::kUnchanged) << x << ", " << y;
        }
      }
    EXPECT_EQ(last.counts.changed, darkened) << noise_dn << " DN";
    EXPECT_EQ(last.counts.brightened, brightened) << noise_dn << " DN";
    EXPECT_EQ(last.counts.moving, moving) << noise_dn << " DN";
    // Every kind of mark is exercised.
    EXPECT_GT(moving, 1000);
    EXPECT_GT(last.counts.verified, 500);
    EXPECT_GT(last.counts.rejected_grey, 500);
  }
}

}  // namespace
}  // namespace probeless

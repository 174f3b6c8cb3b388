// The courtyard demo with computed stereo disparity, as the pipeline sees it:
// the balanced preset's matcher (full-resolution SGBM, 96 px, 5 px window,
// left-right check, no WLS), which leaves ~15 % of the pixels without a value
// (NaN), mostly along depth edges and on the weakly textured ground in shadow.
// Scored like `probeless eval`: verified masks against truth/dynamic_shadow,
// pixels that showed the occluder at i - 2 excluded.
#include "probeless/geometry.hpp"
#include "probeless/recording.hpp"
#include "probeless/shadow.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include "probeless/image_file.hpp"

#include <cstdio>
#include <cstdlib>

namespace probeless {
namespace {

// Debug dump in recording-v1's disparity encoding: 1/256 px, 0 = none.
void write_disparity_png(const std::filesystem::path& file, const cv::Mat& disp) {
  cv::Mat fixed(disp.size(), CV_16UC1);
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x) {
      const float d = disp.at<float>(y, x);
      fixed.at<std::uint16_t>(y, x) =
          std::isfinite(d) && d > 0 ? cv::saturate_cast<std::uint16_t>(d * 256.0f) : 0;
    }
  write_png(file, fixed);
}

cv::Mat read_truth(const std::filesystem::path& demo, const char* kind, std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.png", i);
  cv::Mat m = probeless::read_png(demo / "truth" / kind / name);
  if (m.empty()) throw InputError((demo / "truth" / kind / name).string(), 0, "missing truth image");
  return m;
}

// The balanced preset's disparity (src/pipeline/stage_configs.cpp maps it so).
DisparityConfig balanced_stereo() {
  DisparityConfig d;
  d.method = DisparityConfig::Method::SGBM;
  d.num_disparities = 96;
  d.block_size = 5;
  d.lr_max_diff_px = 1;
  d.wls = false;
  return d;
}

ShadowMaskScores run_stereo_demo(const std::filesystem::path& demo, const DisparityConfig& stereo,
                                 const ShadowConfig& config = {}) {
  RecordingReader reader(demo);
  const auto& cam = reader.rig().camera;
  // The pipeline's response thresholds (pipeline_config.hpp defaults).
  const ResponseConfig response{250.0 / 255.0, 8.0 / 255.0};
  ShadowDetector detector(config);
  ShadowMaskAccumulator scores;
  const char* dbg = std::getenv("PROBELESS_SHADOW_DEBUG_DIR");
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Frame frame = reader.load(i);
    const LinearImage image = linearise(frame.left, cam.response, response);
    const cv::Mat disp = compute_disparity(frame.left, frame.right, stereo);
    const auto r = detector.process(frame.t, frame.index, image, disp);
    if (i < 2) {
      if (dbg) {
        char name[48];
        std::snprintf(name, sizeof name, "/disparity_%06zu.png", i);
        write_disparity_png(std::string(dbg) + name, disp);
      }
      continue;
    }
    EXPECT_TRUE(r.compared) << r.skip_reason;
    const cv::Mat truth = read_truth(demo, "dynamic_shadow", i);
    const cv::Mat exclude = read_truth(demo, "occluder", i - 2);
    if (dbg) {
      write_debug_images(r, dbg, r.index);
      char name[48];
      std::snprintf(name, sizeof name, "/disparity_%06zu.png", i);
      write_disparity_png(std::string(dbg) + name, disp);
      ShadowMaskAccumulator one;
      one.add(r.verified, truth, exclude);
      const auto& c = r.counts;
      std::printf(
          "frame %zu: P %.3f R %.3f | changed %lld moving %lld cand %lld verified %lld grey %lld off %lld "
          "off-ratio %lld bright %lld penumbra %lld unusable %lld isolated %lld | dthr %.3f\n",
          i, one.scores().precision(), one.scores().recall(), (long long)c.changed, (long long)c.moving,
          (long long)c.candidates, (long long)c.verified, (long long)c.rejected_grey,
          (long long)c.rejected_off_direction, (long long)c.rejected_off_ratio,
          (long long)c.rejected_brightened, (long long)c.rejected_penumbra, (long long)c.rejected_unusable,
          (long long)c.rejected_isolated, r.disparity_threshold_px);
    }
    scores.add(r.verified, truth, exclude);
  }
  return scores.scores();
}

// This harness compares with the reference frame's disparity (no static-scene
// model, unlike the pipeline), so recall stays low; the floors are the
// measured figures (0.989 / 0.628) less a margin, so a regression fails.
TEST(CourtyardStereo, BalancedSgbmDisparity) {
  PROBELESS_REQUIRE_DEMO(demo);
  const ShadowMaskScores s = run_stereo_demo(demo, balanced_stereo());
  std::printf("stereo disparity (SGBM), defaults: precision %.4f recall %.4f\n", s.precision(), s.recall());
  EXPECT_GE(s.precision(), 0.97);
  EXPECT_GE(s.recall(), 0.60);
}

// The tail-aware disparity threshold (90th percentile of |dd|) keeps far more of
// the new shadow (measured 0.756 vs 0.628); the feet it lets through are the
// ratio vote's to reject (precision 0.987).
TEST(CourtyardStereo, TailAwareDisparityThresholdRaisesRecall) {
  PROBELESS_REQUIRE_DEMO(demo);
  const ShadowMaskScores base = run_stereo_demo(demo, balanced_stereo());
  ShadowConfig tail;
  tail.disparity_noise_quantile = 0.9;
  const ShadowMaskScores s = run_stereo_demo(demo, balanced_stereo(), tail);
  std::printf("stereo, quantile 0.9: precision %.4f recall %.4f\n", s.precision(), s.recall());
  EXPECT_GE(s.recall(), base.recall() + 0.1);
  EXPECT_GE(s.precision(), 0.97);
}

// The walker's feet stand at the ground's depth and darken it bluish: the
// direction test verifies them, the sun/sky ratio vote does not. Measured with
// the tail-aware threshold: precision 0.919 / recall 0.717 with the direction
// test alone, 0.987 / 0.756 with the ratio vote (which also keeps weak shadows
// whose noisy shift is off the direction but whose ratio is the shadows').
TEST(CourtyardStereo, RatioVoteRemovesTheFeet) {
  PROBELESS_REQUIRE_DEMO(demo);
  ShadowConfig tail;
  tail.disparity_noise_quantile = 0.9;
  ShadowConfig direction_only = tail;
  direction_only.ratio_tolerance = 0;
  const ShadowMaskScores without = run_stereo_demo(demo, balanced_stereo(), direction_only);
  const ShadowMaskScores with = run_stereo_demo(demo, balanced_stereo(), tail);
  std::printf(
      "stereo, quantile 0.9: direction test only precision %.4f recall %.4f; with the ratio vote "
      "%.4f / %.4f\n",
      without.precision(), without.recall(), with.precision(), with.recall());
  EXPECT_GE(with.precision(), without.precision() + 0.04);
  EXPECT_GE(with.recall(), without.recall());
}

}  // namespace
}  // namespace probeless

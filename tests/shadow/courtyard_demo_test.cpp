// The path-traced demo recording: verified masks against truth/dynamic_shadow.
// The demo has no camera disparity; truth depth is converted to disparity
// (fx * baseline / depth, NaN where depth is 0), optionally with stereo-like noise.
#include "probeless/recording.hpp"
#include "probeless/shadow.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include "probeless/image_file.hpp"

#include <cmath>
#include <cstdlib>
#include <random>

namespace probeless {
namespace {

cv::Mat read_truth(const std::filesystem::path& demo, const char* kind, std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.png", i);
  cv::Mat m = probeless::read_png(demo / "truth" / kind / name);
  if (m.empty()) throw InputError((demo / "truth" / kind / name).string(), 0, "missing truth image");
  return m;
}

cv::Mat disparity_from_depth(const cv::Mat& depth_mm, double fx, double baseline_m, double noise_px,
                             std::mt19937& rng) {
  std::normal_distribution<float> noise(0.0f, static_cast<float>(noise_px));
  cv::Mat d(depth_mm.size(), CV_32F);
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      const std::uint16_t z = depth_mm.at<std::uint16_t>(y, x);
      d.at<float>(y, x) =
          z == 0 ? std::nanf("")
                 : static_cast<float>(fx * baseline_m / (z * 1e-3)) + (noise_px > 0 ? noise(rng) : 0.0f);
    }
  return d;
}

struct DemoScores {
  ShadowMaskScores all;            // against truth/dynamic_shadow as given
  ShadowMaskScores static_before;  // excluding pixels that showed the occluder at i - 2
};

DemoScores run_demo(const std::filesystem::path& demo, double noise_px, const ShadowConfig& config = {}) {
  RecordingReader reader(demo);
  const auto& cam = reader.rig().camera;
  ShadowDetector detector(config);
  ShadowMaskAccumulator all, static_before;
  std::mt19937 rng(42);
  for (std::size_t i = 0; i < reader.size(); ++i) {
    const Frame frame = reader.load(i);
    const LinearImage image = linearise(frame.left, cam.response);
    const cv::Mat disp =
        disparity_from_depth(read_truth(demo, "depth_mm", i), cam.fx, cam.baseline_m, noise_px, rng);
    const auto r = detector.process(frame.t, frame.index, image, disp);
    if (i < 2) {
      EXPECT_FALSE(r.compared);
      continue;
    }
    EXPECT_TRUE(r.compared) << r.skip_reason;
    EXPECT_EQ(r.reference_index, static_cast<std::int64_t>(i) - 2);
    const cv::Mat truth = read_truth(demo, "dynamic_shadow", i);
    if (const char* dbg = std::getenv("PROBELESS_SHADOW_DEBUG_DIR")) {
      write_debug_images(r, dbg, r.index);
      const auto& c = r.counts;
      std::printf(
          "frame %zu: changed %lld moving %lld cand %lld verified %lld grey %lld off %lld off-ratio %lld "
          "bright %lld penumbra %lld unusable %lld | gain %.3f %.3f %.3f dir %.3f %.3f noise %.4f chroma "
          "%.4f dthr %.3f\n",
          i, (long long)c.changed, (long long)c.moving, (long long)c.candidates, (long long)c.verified,
          (long long)c.rejected_grey, (long long)c.rejected_off_direction, (long long)c.rejected_off_ratio,
          (long long)c.rejected_brightened, (long long)c.rejected_penumbra, (long long)c.rejected_unusable,
          r.gain[0], r.gain[1], r.gain[2], r.blue_shift_direction[0], r.blue_shift_direction[1],
          r.intensity_noise_rel, r.chroma_noise, r.disparity_threshold_px);
    }
    all.add(r.verified, truth);
    static_before.add(r.verified, truth, read_truth(demo, "occluder", i - 2));
  }
  return {all.scores(), static_before.scores()};
}

TEST(CourtyardDemo, TruthDisparity) {
  PROBELESS_REQUIRE_DEMO(demo);
  const DemoScores s = run_demo(demo, 0.0);
  std::printf("truth disparity: precision %.4f recall %.4f (all truth: precision %.4f recall %.4f)\n",
              s.static_before.precision(), s.static_before.recall(), s.all.precision(), s.all.recall());
  EXPECT_GE(s.static_before.precision(), 0.97);
  EXPECT_GE(s.static_before.recall(), 0.85);
}

TEST(CourtyardDemo, NoisyDisparity) {
  PROBELESS_REQUIRE_DEMO(demo);
  const DemoScores s = run_demo(demo, 0.2);
  std::printf("disparity noise 0.2 px: precision %.4f recall %.4f (all truth: precision %.4f recall %.4f)\n",
              s.static_before.precision(), s.static_before.recall(), s.all.precision(), s.all.recall());
  // Per-pixel disparity noise lets the moving object's lowest parts (feet,
  // legs near the ground) pass as "no depth change"; the sun/sky ratio vote
  // rejects them (measured 0.986).
  EXPECT_GE(s.static_before.precision(), 0.97);
  EXPECT_GE(s.static_before.recall(), 0.85);
}

}  // namespace
}  // namespace probeless

// The courtyard demo recording against its truth: disparity, normals, V_sky.
// The figures are printed (docs/geometry.md quotes them); the assertions hold
// the targets reached with a small margin.
#include "probeless/geometry.hpp"
#include "probeless/recording.hpp"
#include "test_support.hpp"

#include "probeless/image_file.hpp"

#include <cstdio>
#include <string>

namespace probeless {
namespace {

struct Demo {
  RecordingReader reader;
  Frame frame;
  cv::Mat truth_depth, truth_normal, truth_vsky;
  explicit Demo(const std::filesystem::path& dir) : reader(dir), frame(reader.load(0)) {
    auto read = [&](const char* f) { return probeless::read_png(dir / f); };
    truth_depth = decode_truth_depth_mm(read("truth/depth_mm/000000.png"));
    truth_normal = decode_truth_normal(read("truth/normal/000000.png"));
    truth_vsky = decode_truth_vsky(read("truth/vsky.png"));
  }
  const CameraIntrinsics& cam() const { return reader.rig().camera; }
  const Pose& pose() const { return reader.rig().pose; }
};

// The pipeline's search range (96 px): the left border is matched by padding.
DisparityConfig with_pipeline_range(DisparityConfig c) {
  c.num_disparities = 96;
  return c;
}

TEST(DemoGeometry, DisparityMeetsTheTargets) {
  PROBELESS_REQUIRE_DEMO(dir);
  const Demo demo(dir);
  for (const auto& [name, cfg] :
       {std::pair{"fast", DisparityConfig::fast()}, std::pair{"balanced", DisparityConfig::balanced()},
        std::pair{"accurate", DisparityConfig::accurate()}}) {
    const cv::Mat disp = compute_disparity(demo.frame.left, demo.frame.right, with_pipeline_range(cfg));
    const auto s =
        disparity_bad_pct_and_density(disp, demo.truth_depth, demo.cam().fx, demo.cam().baseline_m, 2.0);
    std::printf("disparity %-9s bad-2px %.2f %%  density %.3f\n", name, s.bad_pct, s.density);
    EXPECT_LE(s.bad_pct, 3.0) << name;   // target 5
    EXPECT_GE(s.density, 0.95) << name;  // target 0.9
  }
}

TEST(DemoGeometry, NormalsFromTruthAndFromStereo) {
  PROBELESS_REQUIRE_DEMO(dir);
  const Demo demo(dir);
  const double from_truth =
      normal_median_error_deg(estimate_normals(demo.truth_depth, demo.cam(), demo.pose()), demo.truth_normal);
  std::printf("normals median error: truth depth %.3f deg\n", from_truth);
  EXPECT_LE(from_truth, 0.05);
  for (const auto& [name, cfg] :
       {std::pair{"fast", DisparityConfig::fast()}, std::pair{"balanced", DisparityConfig::balanced()},
        std::pair{"accurate", DisparityConfig::accurate()}}) {
    const cv::Mat depth = depth_from_disparity(
        compute_disparity(demo.frame.left, demo.frame.right, with_pipeline_range(cfg)), demo.cam());
    const double from_stereo =
        normal_median_error_deg(estimate_normals(depth, demo.cam(), demo.pose()), demo.truth_normal);
    std::printf("normals median error: %-9s stereo %.2f deg\n", name, from_stereo);
    EXPECT_LE(from_stereo, 3.0) << name;  // 2.2 (fast), 0.7, 0.8 reached
  }
}

TEST(DemoGeometry, SkyViewFactorAgainstTruth) {
  PROBELESS_REQUIRE_DEMO(dir);
  const Demo demo(dir);
  VskyConfig vc;  // the balanced preset's dense settings
  vc.directions = 48;
  vc.steps = 32;
  const cv::Mat v_truth = sky_view_factor(demo.truth_depth, demo.truth_normal, demo.cam(), demo.pose(), vc);
  const double mae_truth = vsky_mae(v_truth, demo.truth_vsky);
  std::printf("vsky MAE: truth depth+normals %.4f\n", mae_truth);
  EXPECT_LE(mae_truth, 0.055);
  for (const auto& [name, dc] :
       {std::pair{"fast", DisparityConfig::fast()}, std::pair{"balanced", DisparityConfig::balanced()}}) {
    const cv::Mat depth =
        depth_from_disparity(compute_disparity(demo.frame.left, demo.frame.right, dc), demo.cam());
    const cv::Mat normals = estimate_normals(depth, demo.cam(), demo.pose());
    for (float margin : {0.0f, 0.01f, 0.02f}) {
      VskyConfig c = vc;
      c.noise_margin_rel = margin;
      const double mae =
          vsky_mae(sky_view_factor(depth, normals, demo.cam(), demo.pose(), c), demo.truth_vsky);
      std::printf("vsky MAE: %-8s stereo, noise margin %.2f: %.4f\n", name, margin, mae);
      EXPECT_LE(mae, 0.125) << name;
    }
  }
}

}  // namespace
}  // namespace probeless

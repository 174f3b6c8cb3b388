// The courtyard demo recording against its truth: disparity, normals, V_sky.
#include "probeless/geometry.hpp"
#include "probeless/recording.hpp"
#include "probeless/response.hpp"
#include "test_support.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>

namespace probeless {
namespace {

struct Demo {
  RecordingReader reader;
  Frame frame;
  cv::Mat truth_depth, truth_normal, truth_vsky;
  explicit Demo(const std::filesystem::path& dir) : reader(dir), frame(reader.load(0)) {
    truth_depth = decode_truth_depth_mm(cv::imread((dir / "truth/depth_mm/000000.png").string(), cv::IMREAD_UNCHANGED));
    truth_normal = decode_truth_normal(cv::imread((dir / "truth/normal/000000.png").string(), cv::IMREAD_UNCHANGED));
    truth_vsky = decode_truth_vsky(cv::imread((dir / "truth/vsky.png").string(), cv::IMREAD_UNCHANGED));
  }
  const CameraIntrinsics& cam() const { return reader.rig().camera; }
  const Pose& pose() const { return reader.rig().pose; }
};

TEST(DemoGeometry, Explore) {
  PROBELESS_REQUIRE_DEMO(dir);
  Demo demo(dir);
#include "/tmp/explore_normals.cpp"
  return;
  struct Named { const char* name; DisparityConfig cfg; };
  std::vector<Named> configs;
  for (bool wls : {false, true}) {
    auto f = DisparityConfig::fast(); f.wls = wls; configs.push_back({wls ? "fast+wls" : "fast", f});
    auto b = DisparityConfig::balanced(); b.wls = wls; configs.push_back({wls ? "balanced+wls" : "balanced", b});
    auto a = DisparityConfig::accurate(); a.wls = wls; configs.push_back({wls ? "accurate+wls" : "accurate", a});
    auto h = DisparityConfig::accurate(); h.method = DisparityConfig::Method::SGBM_HH; h.wls = wls; configs.push_back({wls ? "HH+wls" : "HH", h});
    auto t = DisparityConfig::accurate(); t.method = DisparityConfig::Method::SGBM_3WAY; t.wls = wls; configs.push_back({wls ? "3WAY+wls" : "3WAY", t});
    auto m = DisparityConfig::accurate(); m.method = DisparityConfig::Method::BM; m.block_size = 9; m.wls = wls; configs.push_back({wls ? "BMfull+wls" : "BMfull", m});
  }
  for (const auto& c : configs) {
    const cv::Mat disp = compute_disparity(demo.frame.left, demo.frame.right, c.cfg);
    const auto s = disparity_bad_pct_and_density(disp, demo.truth_depth, demo.cam().fx, demo.cam().baseline_m);
    const cv::Mat depth = depth_from_disparity(disp, demo.cam());
    const cv::Mat n = estimate_normals(depth, demo.cam(), demo.pose());
    std::printf("%-14s bad2=%.2f%% density=%.3f normal_med=%.2f deg\n", c.name, s.bad_pct, s.density,
                normal_median_error_deg(n, demo.truth_normal));
  }
  const cv::Mat nt = estimate_normals(demo.truth_depth, demo.cam(), demo.pose());
  std::printf("truth depth normals med=%.2f deg\n", normal_median_error_deg(nt, demo.truth_normal));
  const cv::Mat v = sky_view_factor(demo.truth_depth, demo.truth_normal, demo.cam(), demo.pose(), VskyConfig{64, 24});
  std::printf("vsky truth depth+truth normals mae=%.4f\n", vsky_mae(v, demo.truth_vsky));
  const cv::Mat v2 = sky_view_factor(demo.truth_depth, nt, demo.cam(), demo.pose(), VskyConfig{64, 24});
  std::printf("vsky truth depth+est normals mae=%.4f\n", vsky_mae(v2, demo.truth_vsky));
}

}  // namespace
}  // namespace probeless

// k error on courtyard-demo from samples built from the TRUTH masks and
// normals (no detection or stereo error): the estimator's own bias, with and
// without the gathered indirect light.
#include "probeless/estimate.hpp"
#include "probeless/geometry.hpp"
#include "probeless/recording.hpp"
#include "probeless/response.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include "probeless/image_file.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace probeless {
namespace {

namespace fs = std::filesystem;

std::string frame_png(const fs::path& dir, std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.png", i);
  return (dir / name).string();
}

struct TruthRun {
  Rgb k_err{};     // median |k - k_true| / k_true over frames
  Rgb k_signed{};  // median signed relative error
  double sky_color_deg = NAN, sun_color_deg = NAN;
};

TruthRun run(const fs::path& demo, bool indirect) {
  RecordingReader rec(demo);
  std::ifstream tf(demo / "truth.json");
  const auto truth = nlohmann::json::parse(tf);
  const cv::Vec3d s(truth["sun_direction_enu"][0], truth["sun_direction_enu"][1],
                    truth["sun_direction_enu"][2]);
  Rgb k_true;
  for (int c = 0; c < 3; ++c) k_true[c] = truth["ratio_sun_over_sky_rgb"][c];
  Pose pose;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      pose.R_world_from_camera(r, c) = truth["camera_left"]["R_world_from_camera"][3 * r + c];
  for (int c = 0; c < 3; ++c) pose.camera_position_m[c] = truth["camera_left"]["camera_position_m"][c];
  const CameraIntrinsics& cam = rec.rig().camera;
  const int lag = truth["diff_lag_frames"];

  cv::Mat vsky16 = probeless::read_png(demo / "truth" / "vsky.png");
  cv::Mat vsky;
  vsky16.convertTo(vsky, CV_32F, 1.0 / 65535);
  auto load_linear = [&](std::size_t i) { return linearise(rec.load(i).left, cam.response).rgb; };
  auto load_normals = [&](std::size_t i) {
    cv::Mat n16 = probeless::read_png(frame_png(demo / "truth" / "normal", i)), n;
    cv::cvtColor(n16, n16, cv::COLOR_BGR2RGB);
    n16.convertTo(n, CV_32FC3, 2.0 / 65535, -1.0);
    return n;
  };
  auto load_depth = [&](std::size_t i) {
    cv::Mat d16 = probeless::read_png(frame_png(demo / "truth" / "depth_mm", i)), d;
    d16.convertTo(d, CV_32F, 1e-3);
    d.setTo(NAN, d16 == 0);
    return d;
  };

  EstimatorConfig cfg;
  cfg.use_indirect = indirect;
  if (const char* v = std::getenv("PROBELESS_LEVEL_SIGMA")) cfg.level_prior_sigma = std::atof(v);
  IlluminationEstimator est(cfg);
  SunInput sun;
  sun.direction_enu = s;
  sun.above_horizon = true;
  sun.R_world_from_camera = pose.R_world_from_camera;
  std::vector<Illumination> out;
  std::vector<TruthLight> tl;
  std::array<std::vector<double>, 3> signed_err;
  for (std::size_t i = lag; i < rec.size(); ++i) {
    const cv::Mat mask =
        probeless::read_png(frame_png(demo / "truth" / "dynamic_shadow", i), probeless::PngPixels::Grey8);
    const cv::Mat occl =
        probeless::read_png(frame_png(demo / "truth" / "occluder", i - lag), probeless::PngPixels::Grey8);
    const cv::Mat lit = load_linear(i - lag), shadow = load_linear(i), normals = load_normals(i);
    std::vector<cv::Point> px;
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x)
        if (mask.at<std::uint8_t>(y, x) && !occl.at<std::uint8_t>(y, x)) px.emplace_back(x, y);
    std::vector<HemisphereSample> h_shadow, h_lit;
    if (indirect) {
      h_shadow = gather_hemisphere(px, load_depth(i), normals, shadow, cam, pose);
      h_lit = gather_hemisphere(px, load_depth(i - lag), load_normals(i - lag), lit, cam, pose);
    }
    std::vector<ShadowSample> samples;
    for (std::size_t j = 0; j < px.size(); ++j) {
      const auto p = px[j];
      ShadowSample smp;
      smp.x = p.x, smp.y = p.y;
      smp.lit = lit.at<cv::Vec3f>(p);
      smp.shadow = shadow.at<cv::Vec3f>(p);
      smp.normal_world = normals.at<cv::Vec3f>(p);
      smp.vsky_lit = smp.vsky_shadowed = vsky.at<float>(p);
      if (indirect) {
        smp.vsky_shadowed = h_shadow[j].vsky;
        smp.vsky_lit = h_lit[j].vsky;
        smp.indirect_shadowed = h_shadow[j].indirect;
        smp.indirect_lit = h_lit[j].indirect;
        smp.sky_moment_shadowed = h_shadow[j].sky_moment;
        smp.sky_moment_lit = h_lit[j].sky_moment;
      }
      samples.push_back(smp);
    }
    const auto ill = est.update(rec.entries()[i].t, rec.entries()[i].index, samples, sun, {});
    out.push_back(ill);
    if (std::getenv("PROBELESS_TRACE"))
      std::printf("frame %zu n=%zu model=%s k=%.3f %.3f %.3f votes=%lld inl=%lld S=%.3f %s\n", i,
                  samples.size(), to_string(ill.model), ill.ratio_sun_over_sky[0], ill.ratio_sun_over_sky[1],
                  ill.ratio_sun_over_sky[2], (long long)ill.votes, (long long)ill.inliers,
                  ill.sky_irradiance[0], ill.reason.c_str());
    TruthLight t;
    t.sun_direction_enu = s;
    for (int c = 0; c < 3; ++c) {
      t.sun_irradiance[c] = truth["E_sun_perp_rgb"][c];
      t.sky_irradiance[c] = truth["E_sky_horizontal_rgb"][c];
      if (ill.sun_present) signed_err[c].push_back(ill.ratio_sun_over_sky[c] / k_true[c] - 1);
    }
    tl.push_back(t);
  }
  TruthRun r;
  r.k_err = ratio_rel_err_rgb(out, tl);
  for (int c = 0; c < 3; ++c) {
    auto& v = signed_err[c];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    r.k_signed[c] = v.empty() ? NAN : v[v.size() / 2];
  }
  r.sky_color_deg = sky_color_err_deg(out, tl);
  r.sun_color_deg = sun_color_err_deg(out, tl);
  return r;
}

TEST(CourtyardTruth, RatioErrorWithAndWithoutIndirectLight) {
  PROBELESS_REQUIRE_DEMO(demo);
  const TruthRun without = run(demo, false);
  const TruthRun with = run(demo, true);
  std::printf(
      "courtyard-demo k error without G: %.3f %.3f %.3f (signed %+.3f %+.3f %+.3f), colour sky %.2f sun %.2f "
      "deg\n",
      without.k_err[0], without.k_err[1], without.k_err[2], without.k_signed[0], without.k_signed[1],
      without.k_signed[2], without.sky_color_deg, without.sun_color_deg);
  std::printf(
      "courtyard-demo k error with G:    %.3f %.3f %.3f (signed %+.3f %+.3f %+.3f), colour sky %.2f sun %.2f "
      "deg\n",
      with.k_err[0], with.k_err[1], with.k_err[2], with.k_signed[0], with.k_signed[1], with.k_signed[2],
      with.sky_color_deg, with.sun_color_deg);
  // Interreflection biases k low when ignored, most in red (measured -27/-19/-13 %).
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(without.k_signed[c], 0.0) << c;
    EXPECT_LT(without.k_err[c], 0.3) << c;
    EXPECT_TRUE(std::isfinite(with.k_err[c])) << c;
  }
  EXPECT_GT(without.k_err[0], without.k_err[2]);
  // With G the red error (the brick wall's interreflection) drops (measured
  // 11 / 14 / 16 % against 24 / 17 / 12 %: G over-corrects green and blue on
  // truth geometry, where the line level is often implausible and the
  // fixed-level fallback sets it); 5 % is not reached (docs/estimator.md).
  EXPECT_LT(with.k_err[0], without.k_err[0]);
  for (int c = 0; c < 3; ++c) EXPECT_LT(with.k_err[c], 0.2) << c;
}

}  // namespace
}  // namespace probeless

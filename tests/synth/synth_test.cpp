// End to end: write small recordings and check them against the model, the
// truth-v1 encodings and recording-v1.
#include "probeless/synth.hpp"
#include "probeless/recording.hpp"
#include "probeless/response.hpp"
#include "synth/camera.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include "probeless/image_file.hpp"

#include <cmath>
#include <fstream>

using namespace probeless;
using probeless::test::TempDir;

namespace {

SynthConfig small_config() {
  SynthConfig c;
  c.width = 161;
  c.height = 121;
  c.frames = 6;
  c.seed = 3;
  c.sky_samples = 64;
  c.occluder_sky_samples = 16;
  c.sun_azimuth_deg = 120.8858;
  c.sun_elevation_deg = 38.1659;
  return c;
}

nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

cv::Mat read_rgb_png(const std::filesystem::path& p) {
  cv::Mat m = probeless::read_png(p);
  if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
  return m;
}

cv::Vec3d vec3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

cv::Vec2i project(const Rig& rig, const cv::Vec3d& p) {
  const cv::Vec3d c = rig.pose.R_world_from_camera.t() * (p - rig.pose.camera_position_m);
  return {static_cast<int>(std::lround(rig.camera.fx * c[0] / c[2] + rig.camera.cx)),
          static_cast<int>(std::lround(rig.camera.fy * c[1] / c[2] + rig.camera.cy))};
}

// Radiance of a left pixel, from its 8-bit value: L = linear / (K * factor).
cv::Vec3d radiance_at(const cv::Mat& rgb8, int x, int y, double gain) {
  const CameraResponse srgb{CameraResponse::Kind::Srgb, 2.2};
  const cv::Vec3b v = rgb8.at<cv::Vec3b>(y, x);
  cv::Vec3d L;
  for (int c = 0; c < 3; ++c) L[c] = linearise_value(v[c] / 255.0, srgb) / gain;
  return L;
}

}  // namespace

TEST(Synth, WhiteGroundFollowsTheModelInSunAndShadow) {
  TempDir tmp;
  SynthConfig c = small_config();
  c.with_wall = false;
  c.with_occluder = false;
  c.white_surfaces = true;
  c.interreflection = false;  // the paper's model exactly
  c.frames = 2;
  write_synthetic_recording(tmp.path(), c);
  const auto truth = read_json(tmp.path() / "truth.json");
  const cv::Vec3d E_sun = vec3(truth["E_sun_perp_rgb"]), L_sky = vec3(truth["L_sky_rgb"]);
  const cv::Vec3d s = vec3(truth["sun_direction_enu"]);
  const double K = truth["exposure"]["K"].get<double>();
  const Rig rig = RecordingReader(tmp.path()).rig();
  const cv::Mat left = read_rgb_png(tmp.path() / "left" / "000000.png");
  const cv::Mat shadow = read_rgb_png(tmp.path() / "truth" / "sun_shadow" / "000000.png");
  const cv::Mat vsky = read_rgb_png(tmp.path() / "truth" / "vsky.png");
  const cv::Mat ids = read_rgb_png(tmp.path() / "truth" / "object_id.png");

  // Open ground: the image point 1 m right of the optical axis's ground point.
  const cv::Vec3d axis = rig.pose.R_world_from_camera * cv::Vec3d(0, 0, 1);
  const cv::Vec3d centre_ground =
      rig.pose.camera_position_m - axis * (rig.pose.camera_position_m[2] / axis[2]);
  const cv::Vec3d right = rig.pose.R_world_from_camera * cv::Vec3d(1, 0, 0);
  const cv::Vec2i open = project(rig, centre_ground - right * 1.0);
  // Box shadow: where the sun ray through the top centre of the box meets the ground.
  const auto& box = truth["scene"]["static_boxes"][0];
  const cv::Vec3d top = vec3(box["base_centre_enu"]) + cv::Vec3d(0, 0, box["size_m"][2].get<double>());
  const cv::Vec2i shade = project(rig, top - s * (top[2] / s[2]));

  for (const cv::Vec2i& p : {open, shade}) {
    ASSERT_TRUE(p[0] >= 0 && p[0] < c.width && p[1] >= 0 && p[1] < c.height);
    EXPECT_EQ(ids.at<std::uint8_t>(p[1], p[0]), 1) << "ground";
    const bool lit = shadow.at<std::uint8_t>(p[1], p[0]) == 0;
    EXPECT_EQ(lit, p == open);
    const double V = vsky.at<std::uint16_t>(p[1], p[0]) / 65535.0;
    EXPECT_GT(V, p == open ? 0.97 : 0.7);
    const cv::Vec3d L = radiance_at(left, p[0], p[1], K);
    for (int k = 0; k < 3; ++k) {
      const double model = (E_sun[k] * std::max(0.0, s[2]) * (lit ? 1 : 0) + CV_PI * L_sky[k] * V) / CV_PI;
      EXPECT_NEAR(L[k] / model, 1.0, 0.012) << "channel " << k << (lit ? " sunlit" : " shadow");
    }
  }
}

TEST(Synth, TruthFilesFollowTruthV1) {
  TempDir tmp;
  SynthConfig c = small_config();
  c.with_wall = false;
  c.with_box = false;
  c.with_occluder = false;
  c.frames = 3;
  c.interval_s = 0.25;
  c.pitch_down_deg = 20;  // the top rows see the sky
  write_synthetic_recording(tmp.path(), c);
  const auto truth = read_json(tmp.path() / "truth.json");
  EXPECT_EQ(truth["frame_count"], 3);
  EXPECT_EQ(truth["diff_lag_frames"], 2);
  const auto t = tmp.path() / "truth";
  for (int i = 0; i < 3; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", i);
    const cv::Mat depth = read_rgb_png(t / "depth_mm" / name), normal = read_rgb_png(t / "normal" / name);
    ASSERT_EQ(depth.type(), CV_16UC1);
    ASSERT_EQ(normal.type(), CV_16UC3);
    EXPECT_EQ(depth.size(), cv::Size(c.width, c.height));
    EXPECT_EQ(read_rgb_png(t / "sun_shadow" / name).type(), CV_8UC1);
    EXPECT_EQ(read_rgb_png(t / "occluder" / name).type(), CV_8UC1);
    EXPECT_EQ(std::filesystem::exists(t / "dynamic_shadow" / name), i >= 2);
    EXPECT_FALSE(std::filesystem::exists(t / "wet" / name));
    // The optical axis meets flat ground at depth h / sin(pitch).
    const double expected_mm = 1000.0 * c.camera_height_m / std::sin(c.pitch_down_deg * CV_PI / 180.0);
    EXPECT_NEAR(depth.at<std::uint16_t>(60, 80), expected_mm, 1.0);
    EXPECT_EQ(normal.at<cv::Vec3w>(60, 80), (cv::Vec3w(32768, 32768, 65535)));
    // The top rows look above the horizon: sky, depth 0, normal 0.
    EXPECT_EQ(depth.at<std::uint16_t>(0, 80), 0);
    EXPECT_EQ(normal.at<cv::Vec3w>(0, 80), (cv::Vec3w(0, 0, 0)));
  }
  const cv::Mat vsky = read_rgb_png(t / "vsky.png");
  ASSERT_EQ(vsky.type(), CV_16UC1);
  EXPECT_EQ(vsky.at<std::uint16_t>(60, 80), 65535) << "open flat ground sees the whole sky";
  EXPECT_EQ(read_rgb_png(t / "object_id.png").at<std::uint8_t>(60, 80), 1);
}

TEST(Synth, SameSeedSameBytesOtherSeedOtherTexture) {
  TempDir a, b, d;
  SynthConfig c = small_config();
  c.frames = 2;
  c.noise_sigma_dn = 1.5;
  write_synthetic_recording(a.path(), c);
  write_synthetic_recording(b.path(), c);
  c.seed = 4;
  write_synthetic_recording(d.path(), c);
  for (const char* f : {"left/000001.png", "right/000001.png", "truth/vsky.png", "truth/depth_mm/000001.png"})
    EXPECT_EQ(cv::norm(read_rgb_png(a.path() / f), read_rgb_png(b.path() / f), cv::NORM_INF), 0.0) << f;
  EXPECT_EQ(read_json(a.path() / "truth.json"), read_json(b.path() / "truth.json"));
  EXPECT_GT(cv::norm(read_rgb_png(a.path() / "left/000001.png"), read_rgb_png(d.path() / "left/000001.png"),
                     cv::NORM_L1),
            0.0);
}

TEST(Synth, RightViewIsShiftedByTrueDisparity) {
  TempDir tmp;
  SynthConfig c = small_config();
  c.width = 321;
  c.height = 241;
  c.with_wall = false;
  c.with_box = false;
  c.with_occluder = false;
  c.frames = 1;
  c.with_disparity = true;
  write_synthetic_recording(tmp.path(), c);
  const RecordingReader reader(tmp.path());
  const Frame f = reader.load(0);
  const cv::Mat depth = read_rgb_png(tmp.path() / "truth" / "depth_mm" / "000000.png");
  const double fxB = reader.rig().camera.fx * reader.rig().camera.baseline_m;
  cv::Mat left, right;
  cv::cvtColor(f.left, left, cv::COLOR_RGB2GRAY);
  cv::cvtColor(f.right, right, cv::COLOR_RGB2GRAY);
  left.convertTo(left, CV_32F);
  right.convertTo(right, CV_32F);
  // Warp the right image into the left by the disparity of the true depth,
  // and by that disparity +-1 px as a control.
  double err[3] = {0, 0, 0};
  int count = 0;
  for (int y = 60; y < c.height; ++y)
    for (int x = 40; x < c.width; ++x) {
      const int z_mm = depth.at<std::uint16_t>(y, x);
      if (z_mm == 0 || z_mm > 15000) continue;
      const double disp = fxB / (z_mm / 1000.0);
      EXPECT_NEAR(f.disparity.at<float>(y, x), disp, 2.0 / 256 + disp * 1e-3);
      for (int k = 0; k < 3; ++k) {
        const double xr = x - disp + (k - 1);
        const int x0 = static_cast<int>(std::floor(xr));
        if (x0 < 0 || x0 + 1 >= c.width) continue;
        const double a = xr - x0;
        const double v = (1 - a) * right.at<float>(y, x0) + a * right.at<float>(y, x0 + 1);
        err[k] += std::abs(v - left.at<float>(y, x));
      }
      ++count;
    }
  ASSERT_GT(count, 1000);
  EXPECT_LT(err[1] / count, 2.0) << "mean |left - warped right| in DN";
  EXPECT_LT(err[1], 0.5 * err[0]);
  EXPECT_LT(err[1], 0.5 * err[2]);
}

TEST(Synth, RecordingReadsBackWithAllOptions) {
  TempDir tmp;
  SynthConfig c = small_config();
  c.frames = 6;
  c.pan_tilt = true;
  c.wet_patch = true;
  c.clouds = {{4, 0.5}};
  c.exposure_steps = {{3, 0.8}};
  c.noise_sigma_dn = 1.0;
  int progress_calls = 0;
  c.progress = [&](int done, int total) {
    ++progress_calls;
    EXPECT_EQ(total, 6);
    EXPECT_EQ(done, progress_calls);
  };
  write_synthetic_recording(tmp.path(), c);
  EXPECT_EQ(progress_calls, 6);
  const RecordingReader reader(tmp.path());
  ASSERT_EQ(reader.size(), 6u);
  EXPECT_EQ(reader.rig().camera.response.kind, CameraResponse::Kind::Srgb);
  EXPECT_FALSE(reader.rig().disparity.has_value());
  EXPECT_NEAR(seconds_between(reader.entries()[0].t, reader.entries()[5].t), 1.25, 1e-9);
  const Frame f = reader.load(5);
  EXPECT_EQ(f.left.size(), cv::Size(c.width, c.height));
  ASSERT_TRUE(f.pan_deg && f.tilt_deg);
  EXPECT_EQ(*f.pan_deg, 6.0);

  const auto truth = read_json(tmp.path() / "truth.json");
  ASSERT_EQ(truth["per_frame"].size(), 6u);
  EXPECT_NEAR(truth["per_frame"][4]["E_sun_perp_rgb"][0].get<double>(),
              0.5 * truth["per_frame"][3]["E_sun_perp_rgb"][0].get<double>(), 1e-9);
  EXPECT_EQ(truth["exposure"]["per_frame_factor"][3].get<double>(), 0.8);
  EXPECT_TRUE(truth["exposure"]["auto_exposure_changes"].get<bool>());
  // The per-frame rotations follow recording-v1's pan/tilt composition.
  const auto& R5 = truth["camera_R_world_from_camera_per_frame"][5];
  const cv::Matx33d expected = synth::pan_tilt_rotation(reader.rig().pose.R_world_from_camera, 6.0, -3.0);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(R5[k].get<double>(), expected.val[k], 1e-12);
  ASSERT_EQ(truth["wet_patches"].size(), 1u);
  const int wet_from = truth["wet_patches"][0]["first_frame"].get<int>();
  EXPECT_EQ(cv::countNonZero(read_rgb_png(tmp.path() / "truth" / "wet" / "000000.png")), 0);
  EXPECT_GT(cv::countNonZero(
                read_rgb_png(tmp.path() / "truth" / "wet" / ("00000" + std::to_string(wet_from) + ".png"))),
            20);
  int dynamic = 0;
  for (int i = 2; i < 6; ++i)
    dynamic += cv::countNonZero(
        read_rgb_png(tmp.path() / "truth" / "dynamic_shadow" / ("00000" + std::to_string(i) + ".png")));
  EXPECT_GT(dynamic, 20) << "the walker's moving shadow";
}

TEST(Synth, OvercastAndBadConfig) {
  TempDir tmp;
  SynthConfig c = small_config();
  c.sun = false;
  c.frames = 1;
  write_synthetic_recording(tmp.path(), c);
  const auto truth = read_json(tmp.path() / "truth.json");
  EXPECT_FALSE(truth["sun_present"].get<bool>());
  EXPECT_EQ(truth["E_sun_perp_rgb"][1].get<double>(), 0.0);
  SynthConfig bad = small_config();
  bad.height = -1;
  EXPECT_THROW(write_synthetic_recording(tmp.path() / "bad", bad), InputError);
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "bad"));
}

// The `probeless sun` and `probeless calibrate-pose` commands, run as a user would.
// Skipped when the probeless tool has not been built in this build directory.
#include "board_render.hpp"
#include "probeless/recording.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "probeless/image_file.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "build_paths.hpp"

namespace probeless {
namespace {

std::filesystem::path tool() { return probeless::test::binary_dir() / "src" / "cli" / "probeless"; }

struct ToolRun {
  int status;
  std::string out;
};

ToolRun run(const std::string& args) {
  const std::string cmd = tool().string() + " " + args + " 2>&1";
  ToolRun r{-1, {}};
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  r.status = pclose(pipe);
  return r;
}

#define REQUIRE_TOOL() \
  if (!std::filesystem::exists(tool())) GTEST_SKIP() << tool() << " not built"

TEST(SunCommand, PrintsOneJsonLine) {
  REQUIRE_TOOL();
  const ToolRun r =
      run("sun --lat 39.742476 --lon -105.1786 --height 1830.14 --time 2003-10-17T19:30:30Z --pressure 820 "
          "--temperature 11 --delta-t 64.184 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j.at("zenith_deg").get<double>(), 50.111622, 0.001);
  EXPECT_NEAR(j.at("azimuth_deg").get<double>(), 194.340241, 0.001);
  EXPECT_NEAR(j.at("elevation_deg").get<double>() + j.at("zenith_deg").get<double>(), 90, 1e-9);
  EXPECT_EQ(j.at("direction_enu").size(), 3u);
}

TEST(SunCommand, AcceptsPositionStringsAndRejectsGarbage) {
  REQUIRE_TOOL();
  const ToolRun dms =
      run("sun --lat \"57°02'55.7\\\"N\" --lon \"9°55'12\\\"E\" --time 2021-06-21T12:00:00Z --json");
  ASSERT_EQ(dms.status, 0) << dms.out;
  const ToolRun utm = run("sun --lat \"32V 552340 6322175\" --time 2021-06-21T12:00:00Z --no-refraction");
  EXPECT_EQ(utm.status, 0) << utm.out;
  EXPECT_NE(utm.out.find("azimuth"), std::string::npos);
  const ToolRun bad = run("sun --lat nowhere --time 2021-06-21T12:00:00Z");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("nowhere"), std::string::npos) << bad.out;
  const ToolRun bad_time = run("sun --lat 10 --lon 10 --time yesterday");
  EXPECT_NE(bad_time.status, 0);
  EXPECT_NE(bad_time.out.find("yesterday"), std::string::npos) << bad_time.out;
}

TEST(CalibratePoseCommand, RecoversOffsetsFromRenderedImages) {
  REQUIRE_TOOL();
  test::TempDir dir;
  Rig rig;
  rig.camera.model = "test";
  rig.camera.width = 800;
  rig.camera.height = 600;
  rig.camera.fx = rig.camera.fy = 420;
  rig.camera.cx = 399.5;
  rig.camera.cy = 299.5;
  rig.camera.baseline_m = 0.12;
  std::ofstream(dir.path() / "recording.json") << rig_to_json(rig);
  const CheckerboardSpec board{9, 6, 0.12};
  Pose base;
  base.R_world_from_camera = level_north_looking();
  base.camera_position_m = {0, -1.2, 1.4};
  PanTiltCalibration truth;
  truth.pan_offset_deg = 0.7;
  truth.tilt_offset_deg = -0.4;
  std::string args = "calibrate-pose --intrinsics " + (dir.path() / "recording.json").string() +
                     " --board 9x6 --square 0.12 --json";
  const std::array<std::array<double, 2>, 4> encoders{{{-15, -45}, {0, -55}, {15, -40}, {5, -60}}};
  for (std::size_t i = 0; i < encoders.size(); ++i) {
    const auto file = dir.path() / ("view" + std::to_string(i) + ".png");
    probeless::write_png(
        file, test::render_board(board, rig.camera, pose_at(base, encoders[i][0], encoders[i][1], truth)));
    args += " " + file.string() + " --pan-tilt=" + std::to_string(encoders[i][0]) + "," +
            std::to_string(encoders[i][1]);
  }
  const ToolRun r = run(args);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j.at("calibration").at("pan_offset_deg").get<double>(), 0.7, 0.05);
  EXPECT_NEAR(j.at("calibration").at("tilt_offset_deg").get<double>(), -0.4, 0.05);
  EXPECT_LT(j.at("rms_px").get<double>(), 0.3);
  EXPECT_EQ(j.at("views").size(), 4u);

  const ToolRun mismatch = run("calibrate-pose --intrinsics " + (dir.path() / "recording.json").string() +
                               " --board 9x6 --square 0.12 " + (dir.path() / "view0.png").string() +
                               " --pan-tilt=1,2 --pan-tilt=3,4");
  EXPECT_NE(mismatch.status, 0);
  EXPECT_NE(mismatch.out.find("--pan-tilt"), std::string::npos) << mismatch.out;
  const ToolRun bad_board = run("calibrate-pose --intrinsics " + (dir.path() / "recording.json").string() +
                                " --board nine --square 0.12 " + (dir.path() / "view0.png").string());
  EXPECT_NE(bad_board.status, 0);
  EXPECT_NE(bad_board.out.find("nine"), std::string::npos) << bad_board.out;
}

}  // namespace
}  // namespace probeless

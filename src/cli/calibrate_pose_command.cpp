// probeless calibrate-pose IMAGES... --intrinsics recording.json --board COLSxROWS
// --square M [--pan-tilt pan,tilt ...] [--json]: camera pose from a level,
// north-aligned checkerboard, and with several views the pan-tilt calibration.
#include "cli/commands.hpp"
#include "probeless/image_file.hpp"
#include "probeless/pose.hpp"
#include "probeless/recording.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace probeless::cli {
namespace {

struct CalibrateArgs {
  std::vector<std::string> images;
  std::string intrinsics;
  std::string board;
  double square_m = 0;
  std::vector<std::string> pan_tilt;
  bool json = false;
};

CheckerboardSpec parse_board(const std::string& text, double square_m) {
  static const std::regex pattern(R"(^\s*(\d+)\s*[xX]\s*(\d+)\s*$)");
  std::smatch m;
  if (!std::regex_match(text, m, pattern))
    throw std::invalid_argument("--board \"" + text + "\" is not COLSxROWS (inner corners, e.g. 9x6)");
  return {std::stoi(m[1]), std::stoi(m[2]), square_m};
}

std::pair<double, double> parse_pan_tilt(const std::string& text) {
  static const std::regex pattern(R"(^\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*$)");
  std::smatch m;
  try {
    if (std::regex_match(text, m, pattern)) return {std::stod(m[1]), std::stod(m[2])};
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("--pan-tilt \"" + text + "\" is not PAN,TILT in degrees (e.g. 12.5,-30)");
}

nlohmann::json pose_json(const Pose& p) {
  const ViewDirection v = view_direction(p);
  nlohmann::json r = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    r.push_back({p.R_world_from_camera(i, 0), p.R_world_from_camera(i, 1), p.R_world_from_camera(i, 2)});
  return {{"R_world_from_camera", r},
          {"camera_position_m", {p.camera_position_m[0], p.camera_position_m[1], p.camera_position_m[2]}},
          {"view_azimuth_deg", v.azimuth_deg},
          {"view_elevation_deg", v.elevation_deg},
          {"view_roll_deg", v.roll_deg}};
}

int run(const CalibrateArgs& args) {
  std::ifstream in(args.intrinsics);
  if (!in) throw InputError(args.intrinsics, 0, "cannot read");
  std::stringstream text;
  text << in.rdbuf();
  const Rig rig = parse_rig_json(text.str(), args.intrinsics);
  const CheckerboardSpec spec = parse_board(args.board, args.square_m);
  if (!args.pan_tilt.empty() && args.pan_tilt.size() != args.images.size())
    throw std::invalid_argument("--pan-tilt given " + std::to_string(args.pan_tilt.size()) + " times for " +
                                std::to_string(args.images.size()) +
                                " images (give it once per image, in order)");

  std::vector<BoardView> views;
  for (std::size_t i = 0; i < args.images.size(); ++i) {
    cv::Mat image = read_colour_image(args.images[i]);
    cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
    const auto corners = detect_checkerboard(image, spec);
    if (!corners) throw InputError(args.images[i], 0, "checkerboard " + args.board + " not found");
    BoardView v{*corners, std::nullopt, std::nullopt};
    if (!args.pan_tilt.empty()) std::tie(v.pan_deg, v.tilt_deg) = parse_pan_tilt(args.pan_tilt[i]);
    views.push_back(v);
  }
  Pose base;
  base.R_world_from_camera = level_north_looking();
  const PoseCalibrationResult r = calibrate_pan_tilt(views, spec, rig.camera, base);

  const PanTiltCalibration& c = r.calibration;
  nlohmann::json out = {
      {"rms_px", r.rms_px},
      {"axes_refined", r.axes_refined},
      {"camera_position_m", {r.camera_position_m[0], r.camera_position_m[1], r.camera_position_m[2]}},
      {"calibration",
       {{"pan_offset_deg", c.pan_offset_deg},
        {"tilt_offset_deg", c.tilt_offset_deg},
        {"pan_axis_tilt_east_deg", c.pan_axis_tilt_east_deg},
        {"pan_axis_tilt_north_deg", c.pan_axis_tilt_north_deg},
        {"tilt_axis_yaw_deg", c.tilt_axis_yaw_deg},
        {"tilt_axis_roll_deg", c.tilt_axis_roll_deg}}},
      {"views", nlohmann::json::array()}};
  for (std::size_t i = 0; i < views.size(); ++i) {
    nlohmann::json v = pose_json(r.views[i].pose);
    v["image"] = args.images[i];
    v["rms_px"] = r.views[i].rms_px;
    out["views"].push_back(v);
  }
  if (args.json) {
    std::cout << out.dump() << "\n";
    return 0;
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    const ViewDirection v = view_direction(r.views[i].pose);
    std::printf(
        "%s: looking at azimuth %.3f, elevation %.3f, roll %.3f deg; position %.3f %.3f %.3f m; %.3f px\n",
        args.images[i].c_str(), v.azimuth_deg, v.elevation_deg, v.roll_deg,
        r.views[i].pose.camera_position_m[0], r.views[i].pose.camera_position_m[1],
        r.views[i].pose.camera_position_m[2], r.views[i].rms_px);
  }
  std::printf("rig model reprojection RMS %.3f px over %zu views\n", r.rms_px, views.size());
  std::printf("encoder offsets: pan %.4f deg, tilt %.4f deg\n", c.pan_offset_deg, c.tilt_offset_deg);
  if (r.axes_refined)
    std::printf("pan axis leans %.4f deg east, %.4f deg north; tilt axis yaw %.4f, roll %.4f deg\n",
                c.pan_axis_tilt_east_deg, c.pan_axis_tilt_north_deg, c.tilt_axis_yaw_deg,
                c.tilt_axis_roll_deg);
  else
    std::printf("axis misalignment not fitted (needs >= 3 views spread in both pan and tilt)\n");
  return 0;
}

const Registration reg{
    "calibrate-pose", [](CLI::App& app) {
      auto args = std::make_shared<CalibrateArgs>();
      auto* cmd = app.add_subcommand(
          "calibrate-pose",
          "camera pose and pan-tilt calibration from a level checkerboard with one axis north");
      cmd->add_option("images", args->images, "images of the board")->required()->check(CLI::ExistingFile);
      cmd->add_option("--intrinsics", args->intrinsics, "recording.json with the camera intrinsics")
          ->required()
          ->check(CLI::ExistingFile);
      cmd->add_option("--board", args->board, "inner corners, COLSxROWS (e.g. 9x6)")->required();
      cmd->add_option("--square", args->square_m, "square size, metres")->required();
      cmd->add_option("--pan-tilt", args->pan_tilt, "encoder angles PAN,TILT (deg) for each image, in order")
          ->allow_extra_args(false);
      cmd->add_flag("--json", args->json, "print one JSON line");
      cmd->callback([args] { run_command("calibrate-pose", [args] { return run(*args); }); });
    }};

}  // namespace
}  // namespace probeless::cli

// The synthetic stereo camera: pinhole intrinsics, the left camera's pose from
// height, pitch and view azimuth, pan/tilt composition (recording-v1 rules) and
// per-pixel rays. Camera frame = OpenCV (x right, y down, z forward).
#pragma once

#include "probeless/rig.hpp"
#include "probeless/synth.hpp"
#include "synth/primitives.hpp"

#include <vector>

namespace probeless::synth {

// fx for a horizontal field of view of 66 deg when config.fx == 0.
double focal_length_px(const SynthConfig& config);

// The rig written to recording.json (pose at pan = tilt = 0).
Rig make_rig(const SynthConfig& config);

// R_world_from_camera of a camera looking towards azimuth az (deg, from North,
// clockwise), pitched down by pitch (deg), without roll.
cv::Matx33d look_rotation(double view_azimuth_deg, double pitch_down_deg);

// Pan about world Up (positive turns the view from North towards East), then
// tilt about the camera x axis (positive looks up):
//   R = Rz(-pan) * R0 * Rx(tilt),   Rx(a) = [1 0 0; 0 cos a -sin a; 0 sin a cos a].
cv::Matx33d pan_tilt_rotation(const cv::Matx33d& R0, double pan_deg, double tilt_deg);

// The pan/tilt schedule of a --pan-tilt recording: still for the first third,
// a smooth move to (6 deg pan, -3 deg tilt) over the middle third, then still.
struct PanTilt {
  double pan_deg = 0;
  double tilt_deg = 0;
};
PanTilt pan_tilt_at(int frame, int frame_count);

// One view of the rig at one pose.
struct ViewCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  cv::Matx33d R_world_from_camera;
  cv::Vec3d centre;  // optical centre, world
  Ray pixel_ray(int x, int y) const;
  // World direction of the optical axis (camera +z).
  cv::Vec3d axis() const;
};

// view 0 = left, 1 = right (the left camera moved by the baseline along its +x).
ViewCamera make_view(const Rig& rig, const cv::Matx33d& R_world_from_camera, int view);

}  // namespace probeless::synth

// Scene geometry of one frame, in the left camera: disparity, depth, 3-D points,
// normals and the sky view factor. See src/geometry/ for the methods.
#pragma once

#include <opencv2/core.hpp>

namespace probeless {

// Conventions: every map is the left image's size; NaN marks "no value".
struct FrameGeometry {
  cv::Mat disparity;     // CV_32FC1, pixels
  cv::Mat depth;         // CV_32FC1, metres along the camera z axis
  cv::Mat points_world;  // CV_32FC3, ENU metres
  cv::Mat normals_world; // CV_32FC3, unit ENU normals pointing towards the camera side
  cv::Mat vsky;          // CV_32FC1, cosine-weighted sky view factor in [0, 1]
};

}  // namespace probeless

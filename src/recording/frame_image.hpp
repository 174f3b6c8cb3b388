// Internal: a frame's image files, from their bytes to the pixels the pipeline
// takes, with every check the reader applies (recording-v1: PNG only; colour
// 8- or 16-bit at the camera's size, disparity 16-bit single-channel).
#pragma once

#include "probeless/rig.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

namespace probeless {

// Where an image came from, for error messages: its path and the frames.jsonl
// line that names it ("frames.jsonl:12").
struct ImageOrigin {
  std::string file;
  std::string referenced_from;
};

// PNG bytes -> RGB image (CV_8UC3 or CV_16UC3). The size in the PNG header is
// checked against the camera's before anything is decoded, so a corrupt or
// hostile header cannot make the decoder allocate more than one frame.
// `Required` for the left image: it feeds the shadow stage's chromaticity
// test, which a grey image would pass everywhere; the right one only feeds
// stereo matching and may be grey.
enum class ColourNeed { Required, GreyAllowed };
cv::Mat decode_colour_image(std::string_view bytes, const CameraIntrinsics& camera, const ImageOrigin& origin,
                            ColourNeed need = ColourNeed::GreyAllowed);

// 16-bit PNG bytes -> disparity in pixels (CV_32FC1, NaN where `invalid`).
cv::Mat decode_disparity_image(std::string_view bytes, const CameraIntrinsics& camera,
                               const DisparityEncoding& encoding, const ImageOrigin& origin);

}  // namespace probeless

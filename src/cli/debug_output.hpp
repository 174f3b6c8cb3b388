// Debug images of one processed frame, for `replay --debug-dir`: what the
// shadow detector decided per pixel, and the geometry it stood on, in the
// recording formats' own encodings so they can be compared with truth.
#pragma once

#include "probeless/pipeline.hpp"

#include <filesystem>

namespace probeless::cli {

// Writes into dir (created): shadow_NNNNNN_{verified,moving,candidates,classes}.png
// (see write_debug_images), disparity_NNNNNN.png (16-bit, px * 256, 0 = invalid:
// recording-v1's disparity encoding) and vsky_NNNNNN.png (16-bit, V * 65535:
// truth-v1's vsky encoding) and normal_NNNNNN.png (16-bit RGB, (n + 1) / 2 *
// 65535 of the world ENU normal: truth-v1's normal encoding). Throws InputError when a file cannot be
// written.
void write_frame_debug(const Pipeline& pipeline, std::int64_t index, const std::filesystem::path& dir);

}  // namespace probeless::cli

// PNG files as recordings store them, written with libpng: 8- or 16-bit RGB
// views (pixels in RGB order, as frames hold them: no channel swap) and
// 16-bit grey disparity. Level 0 stores the rows unfiltered in uncompressed deflate
// blocks, so writing costs little more than the copy and the checksums;
// levels 1..9 compress with libpng's adaptive row filters.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>

namespace probeless {

// Writes `image` (CV_8U or CV_16U, grey or RGB) to `path`, fsyncs it if `sync`.
// InputError naming the path (and the system's or libpng's reason) on failure.
void write_png_file(const std::filesystem::path& path, const cv::Mat& image, int level, bool sync);

}  // namespace probeless

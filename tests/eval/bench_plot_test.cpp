// The speed/accuracy plot: written, the presets drawn in their colours, the
// legend inside the canvas.
#include "probeless/bench.hpp"
#include "test_support.hpp"

#include "probeless/image_file.hpp"

#include <gtest/gtest.h>

using namespace probeless;

namespace {

BenchRow row(const std::string& preset, double fps, double err) {
  BenchRow r;
  r.preset = preset;
  r.recording = "a";
  r.whole.throughput_fps = fps;
  r.accuracy = {{"ratio_rel_err_rgb", {err, err, err}}};
  return r;
}

// Pixels of exactly this BGR colour.
int count_colour(const cv::Mat& img, cv::Vec3b bgr) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) n += img.at<cv::Vec3b>(y, x) == bgr;
  return n;
}

}  // namespace

TEST(BenchPlot, DrawsEveryPresetAndTheFront) {
  test::TempDir tmp;
  const auto png = tmp.path() / "plot.png";
  write_bench_plot({row("fast", 62, 0.09), row("balanced", 27, 0.06), row("accurate", 11, 0.07)}, png);
  const cv::Mat img = probeless::read_png(png, probeless::PngPixels::Colour8);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 820);
  EXPECT_EQ(img.rows, 560);
  // Each preset's colour (blue, orange, purple) is there: point and legend mark.
  for (cv::Vec3b c : {cv::Vec3b(200, 110, 30), cv::Vec3b(30, 130, 240), cv::Vec3b(160, 60, 150)})
    EXPECT_GT(count_colour(img, c), 100) << c;
  // The front joins fast and balanced (accurate is beaten by balanced on both).
  EXPECT_GT(count_colour(img, cv::Vec3b(60, 160, 60)), 50);
}

TEST(BenchPlot, AnUnwritablePathIsAnError) {
  EXPECT_THROW(write_bench_plot({row("fast", 60, 0.1)}, "/nonexistent-dir/plot.png"), std::exception);
}

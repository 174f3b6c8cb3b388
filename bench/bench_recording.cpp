// Linearising one 640x480 frame (8-bit sRGB): the linear image and the
// per-pixel flags, as the pipeline's first stage makes them.
#include "probeless/response.hpp"

#include <benchmark/benchmark.h>

#include <random>

namespace {

using namespace probeless;

// Levels over the whole range, some clipped and some dark, as a sunny scene has.
cv::Mat encoded_frame() {
  cv::Mat img(480, 640, CV_8UC3);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> level(0, 255);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(level(rng)), static_cast<uchar>(level(rng)),
                                          static_cast<uchar>(level(rng)));
  return img;
}

void BM_Linearise640x480(benchmark::State& state) {
  const cv::Mat img = encoded_frame();
  const CameraResponse srgb{CameraResponse::Kind::Srgb, 0};
  for (auto _ : state) {
    LinearImage lin = linearise(img, srgb, ResponseConfig{});
    benchmark::DoNotOptimize(lin.rgb.data);
  }
}
BENCHMARK(BM_Linearise640x480)->Unit(benchmark::kMillisecond);

}  // namespace

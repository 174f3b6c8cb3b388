// The speed/accuracy plot of `probeless bench`: throughput against the mean
// RGB ratio error, the Pareto front of the presets over all recordings.
#include "probeless/bench.hpp"
#include "probeless/image_file.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace probeless {

namespace {

constexpr int kWidth = 820, kHeight = 560;
constexpr int kLeft = 20, kRight = 20, kTop = 50, kBottom = 20;  // the axes' box inside the canvas
const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kFront(60, 160, 60);

// Plot colours (BGR) by preset position: blue, orange, purple, then repeated.
cv::Scalar colour_of(std::size_t i) {
  static const cv::Scalar colours[] = {{200, 110, 30}, {30, 130, 240}, {160, 60, 150}, {90, 90, 90}};
  return colours[i % 4];
}

// A "round" step (1, 2 or 5 times a power of ten) giving about `ticks` ticks over [0, max].
double round_step(double max, int ticks) {
  const double raw = max / ticks;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}

struct Axes {
  double max_x = 1, max_y = 1, step_x = 1, step_y = 1;
  cv::Point at(double x, double y) const {
    return {kLeft + static_cast<int>(x / max_x * (kWidth - kLeft - kRight)),
            kHeight - kBottom - static_cast<int>(y / max_y * (kHeight - kTop - kBottom))};
  }
};

// Axes from 0 to a round value above the largest point (fps, error fraction).
Axes axes_for(const std::vector<BenchRow>& rows) {
  double fps = 1, err = 0.01;
  for (const auto& r : rows) {
    if (std::isfinite(r.whole.throughput_fps)) fps = std::max(fps, r.whole.throughput_fps);
    if (std::isfinite(ratio_error_of(r))) err = std::max(err, ratio_error_of(r));
  }
  Axes a;
  a.step_x = round_step(fps * 1.1, 6);
  a.step_y = round_step(err * 1.15, 5);
  a.max_x = std::ceil(fps * 1.1 / a.step_x) * a.step_x;
  a.max_y = std::ceil(err * 1.15 / a.step_y) * a.step_y;
  return a;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double size = 0.45,
          const cv::Scalar& colour = kInk) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, size, colour, 1, cv::LINE_AA);
}

// Grid lines at round values, their labels inside the axes' box.
void draw_axes(cv::Mat& img, const Axes& a) {
  char buf[32];
  for (double x = 0; x <= a.max_x + 1e-9; x += a.step_x) {
    cv::line(img, a.at(x, 0), a.at(x, a.max_y), kGrid);
    std::snprintf(buf, sizeof buf, "%g", x);
    // Right of its line, except the last, which would leave the canvas.
    const bool last = x + a.step_x > a.max_x + 1e-9;
    if (x > 0)
      text(img, buf, a.at(x, 0) + cv::Point(last ? -8 - 9 * static_cast<int>(std::strlen(buf)) : 3, -6));
  }
  for (double y = 0; y <= a.max_y + 1e-9; y += a.step_y) {
    cv::line(img, a.at(0, y), a.at(a.max_x, y), kGrid);
    std::snprintf(buf, sizeof buf, "%g%%", std::round(y * 1000) / 10);
    if (y > 0) text(img, buf, a.at(0, y) + cv::Point(4, 15));
  }
  cv::line(img, a.at(0, 0), a.at(a.max_x, 0), kInk, 2);
  cv::line(img, a.at(0, 0), a.at(0, a.max_y), kInk, 2);
  text(img, "throughput, frames/s (higher is better)", a.at(a.max_x, 0) + cv::Point(-330, -24), 0.5);
  text(img, "k error, mean RGB (lower is better)", a.at(0, a.max_y) + cv::Point(6, 34), 0.5);
  text(img, "probeless bench: speed / accuracy of the presets", cv::Point(kLeft, 30), 0.65);
}

// The presets no other beats on both throughput and error, fastest first.
std::vector<const BenchSummary*> pareto_front(const std::vector<BenchSummary>& s) {
  std::vector<const BenchSummary*> pts;
  for (const auto& p : s)
    if (std::isfinite(p.whole.throughput_fps) && std::isfinite(p.ratio_error)) pts.push_back(&p);
  std::sort(pts.begin(), pts.end(), [](const BenchSummary* a, const BenchSummary* b) {
    return a->whole.throughput_fps > b->whole.throughput_fps;
  });
  std::vector<const BenchSummary*> front;
  double best = INFINITY;
  for (const BenchSummary* p : pts)
    if (p->ratio_error < best) {
      best = p->ratio_error;
      front.push_back(p);
    }
  return front;
}

void draw_legend(cv::Mat& img, const std::vector<BenchSummary>& s) {
  const int x = kWidth - kRight - 250, y0 = kTop + 20;
  const int h = 22 * static_cast<int>(s.size() + 2) + 8;
  cv::rectangle(img, cv::Rect(x - 10, y0 - 18, 240, h), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, cv::Rect(x - 10, y0 - 18, 240, h), kInk);
  int y = y0;
  for (std::size_t i = 0; i < s.size(); ++i, y += 22) {
    cv::circle(img, {x + 6, y - 4}, 7, colour_of(i), cv::FILLED, cv::LINE_AA);
    text(img, s[i].preset + " (over " + std::to_string(s[i].recordings) + " recordings)", {x + 20, y});
  }
  cv::circle(img, {x + 6, y - 4}, 3, kInk, cv::FILLED, cv::LINE_AA);
  text(img, "one recording", {x + 20, y});
  y += 22;
  cv::line(img, {x - 2, y - 4}, {x + 14, y - 4}, kFront, 2, cv::LINE_AA);
  text(img, "Pareto front", {x + 20, y});
}

}  // namespace

void write_bench_plot(const std::vector<BenchRow>& rows, const std::filesystem::path& png) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes a = axes_for(rows);
  draw_axes(img, a);
  const std::vector<BenchSummary> summaries = summarise(rows);
  auto index_of = [&](const std::string& preset) {
    for (std::size_t i = 0; i < summaries.size(); ++i)
      if (summaries[i].preset == preset) return i;
    return std::size_t{0};
  };
  for (const auto& r : rows)
    if (std::isfinite(r.whole.throughput_fps) && std::isfinite(ratio_error_of(r)))
      cv::circle(img, a.at(r.whole.throughput_fps, ratio_error_of(r)), 3, colour_of(index_of(r.preset)),
                 cv::FILLED, cv::LINE_AA);
  std::vector<cv::Point> front;
  for (const BenchSummary* p : pareto_front(summaries))
    front.push_back(a.at(p->whole.throughput_fps, p->ratio_error));
  if (front.size() >= 2) cv::polylines(img, front, false, kFront, 2, cv::LINE_AA);
  for (std::size_t i = 0; i < summaries.size(); ++i) {
    const BenchSummary& s = summaries[i];
    if (!std::isfinite(s.whole.throughput_fps) || !std::isfinite(s.ratio_error)) continue;
    const cv::Point p = a.at(s.whole.throughput_fps, s.ratio_error);
    cv::circle(img, p, 8, colour_of(i), cv::FILLED, cv::LINE_AA);
    text(img, s.preset, p + cv::Point(-20, -14), 0.5);
  }
  draw_legend(img, summaries);
  write_png(png, img);
}

}  // namespace probeless

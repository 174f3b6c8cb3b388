// CSV and the accuracy-vs-speed plot of `probeless bench`.
#include "probeless/bench.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace probeless {

namespace {

const char* kAccuracyKeys[] = {
    "disparity_bad2_pct",   "disparity_density", "normal_median_err_deg",   "vsky_mae",
    "shadow_precision",     "shadow_recall",     "wet_false_positive_rate", "sun_present_accuracy",
    "ratio_rel_err_rgb",    "sky_color_err_deg", "sun_color_err_deg",       "level_tracking_rel_err",
    "sun_direction_err_deg"};
const char* kStages[] = {"linearise", "disparity", "geometry", "vsky",
                         "sun",       "shadow",    "samples",  "estimate"};

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string cell(const nlohmann::json& j) {
  if (j.is_number()) return num(j.get<double>());
  if (j.is_array()) {
    std::string s;
    for (const auto& e : j) s += (s.empty() ? "" : " ") + cell(e);
    return s;
  }
  return "";
}

// The accuracy a plot shows: mean ratio error over RGB (lower is better).
double plotted_error(const BenchRow& r) {
  if (!r.accuracy.is_object() || !r.accuracy.contains("ratio_rel_err_rgb")) return NAN;
  const auto& e = r.accuracy["ratio_rel_err_rgb"];
  if (!e.is_array()) return NAN;
  double s = 0;
  for (const auto& c : e) s += c.get<double>();
  return s / 3.0;
}

}  // namespace

std::string bench_csv(const std::vector<BenchRow>& rows) {
  std::ostringstream out;
  out << "preset,recording,ms_per_frame_median,fps,bare_disparity_ms,ratio_to_bare_disparity,peak_rss_mb,"
         "frames";
  for (const char* s : kStages) out << ",stage_" << s << "_ms";
  for (const char* k : kAccuracyKeys) out << "," << k;
  out << "\n";
  for (const auto& r : rows) {
    out << r.preset << "," << r.recording << "," << num(r.ms_per_frame_median) << "," << num(r.fps) << ","
        << num(r.bare_disparity_ms) << "," << num(r.ratio_to_bare_disparity) << "," << num(r.peak_rss_mb)
        << "," << r.frames;
    for (const char* s : kStages) out << "," << (r.stage_ms.count(s) ? num(r.stage_ms.at(s)) : "");
    for (const char* k : kAccuracyKeys)
      out << "," << (r.accuracy.is_object() && r.accuracy.contains(k) ? cell(r.accuracy[k]) : "");
    out << "\n";
  }
  return out.str();
}

void write_bench_plot(const std::vector<BenchRow>& rows, const std::filesystem::path& png) {
  const int W = 800, H = 560, left = 90, right = 30, top = 50, bottom = 70;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double max_ms = 1, max_err = 0.01;
  for (const auto& r : rows) {
    if (std::isfinite(r.ms_per_frame_median)) max_ms = std::max(max_ms, r.ms_per_frame_median);
    if (std::isfinite(plotted_error(r))) max_err = std::max(max_err, plotted_error(r));
  }
  max_ms *= 1.15;
  max_err *= 1.2;
  auto px = [&](double ms, double err) {
    return cv::Point(left + static_cast<int>(ms / max_ms * (W - left - right)),
                     H - bottom - static_cast<int>(err / max_err * (H - top - bottom)));
  };
  const cv::Scalar axis(40, 40, 40), grid(225, 225, 225);
  for (int i = 0; i <= 5; ++i) {
    const double ms = max_ms * i / 5, err = max_err * i / 5;
    cv::line(img, px(ms, 0), px(ms, max_err), grid);
    cv::line(img, px(0, err), px(max_ms, err), grid);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", ms);
    cv::putText(img, buf, px(ms, 0) + cv::Point(-10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45, axis);
    std::snprintf(buf, sizeof buf, "%.1f%%", err * 100);
    cv::putText(img, buf, px(0, err) + cv::Point(-70, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, axis);
  }
  cv::line(img, px(0, 0), px(max_ms, 0), axis, 2);
  cv::line(img, px(0, 0), px(0, max_err), axis, 2);
  cv::putText(img, "ms per frame (median, end to end)", cv::Point(W / 2 - 150, H - 20),
              cv::FONT_HERSHEY_SIMPLEX, 0.6, axis);
  cv::putText(img, "probeless bench: ratio error (mean RGB) vs speed", cv::Point(left, 30),
              cv::FONT_HERSHEY_SIMPLEX, 0.65, axis);

  // Pareto front: points not beaten on both speed and error, in order of speed.
  std::vector<const BenchRow*> pts;
  for (const auto& r : rows)
    if (std::isfinite(r.ms_per_frame_median) && std::isfinite(plotted_error(r))) pts.push_back(&r);
  std::sort(pts.begin(), pts.end(), [](const BenchRow* a, const BenchRow* b) {
    return a->ms_per_frame_median < b->ms_per_frame_median;
  });
  std::vector<cv::Point> front;
  double best = INFINITY;
  for (const BenchRow* r : pts)
    if (plotted_error(*r) < best) {
      best = plotted_error(*r);
      front.push_back(px(r->ms_per_frame_median, best));
    }
  if (front.size() >= 2) cv::polylines(img, front, false, cv::Scalar(60, 160, 60), 2, cv::LINE_AA);
  for (const BenchRow* r : pts) {
    const cv::Point p = px(r->ms_per_frame_median, plotted_error(*r));
    cv::circle(img, p, 6, cv::Scalar(200, 80, 30), cv::FILLED, cv::LINE_AA);
    cv::putText(img, r->preset + " / " + r->recording, p + cv::Point(9, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                axis, 1, cv::LINE_AA);
  }
  if (!cv::imwrite(png.string(), img)) throw std::runtime_error("cannot write " + png.string());
}

}  // namespace probeless

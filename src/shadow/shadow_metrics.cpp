#include "probeless/shadow.hpp"

#include <algorithm>
#include <limits>

namespace probeless {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double ratio(std::int64_t num, std::int64_t den) {
  return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : kNaN;
}

void check_mask(const cv::Mat& m, const cv::Mat& like, const char* what) {
  if (m.type() != CV_8UC1 || m.size() != like.size())
    throw InputError("shadow metrics", 0, std::string(what) + " must be CV_8UC1 of the verified mask's size");
}

}  // namespace

double ShadowMaskScores::precision() const { return ratio(true_positives, true_positives + false_positives); }
double ShadowMaskScores::recall() const { return ratio(true_positives, true_positives + false_negatives); }
double ShadowMaskScores::wet_false_positive_rate() const { return ratio(wet_false_positives, wet_pixels); }

void ShadowMaskAccumulator::add(const cv::Mat& verified, const cv::Mat& truth, const cv::Mat& exclude,
                                const cv::Mat& classification) {
  if (verified.type() != CV_8UC1) throw InputError("shadow metrics", 0, "verified mask must be CV_8UC1");
  check_mask(truth, verified, "truth mask");
  if (!exclude.empty()) check_mask(exclude, verified, "exclusion mask");
  if (!classification.empty()) check_mask(classification, verified, "classification map");
  for (int y = 0; y < verified.rows; ++y) {
    const auto* v = verified.ptr<std::uint8_t>(y);
    const auto* t = truth.ptr<std::uint8_t>(y);
    const auto* e = exclude.empty() ? nullptr : exclude.ptr<std::uint8_t>(y);
    const auto* c = classification.empty() ? nullptr : classification.ptr<std::uint8_t>(y);
    for (int x = 0; x < verified.cols; ++x) {
      if (e && e[x]) continue;
      if (v[x] && t[x])
        ++scores_.true_positives;
      else if (v[x])
        ++scores_.false_positives;
      else if (t[x]) {
        ++scores_.false_negatives;
        if (c) ++scores_.missed_by_class[std::min<std::size_t>(c[x], scores_.missed_by_class.size() - 1)];
      }
    }
  }
}

void ShadowMaskAccumulator::add_wet(const cv::Mat& verified, const cv::Mat& wet) {
  if (verified.type() != CV_8UC1) throw InputError("shadow metrics", 0, "verified mask must be CV_8UC1");
  check_mask(wet, verified, "wet mask");
  for (int y = 0; y < verified.rows; ++y) {
    const auto* v = verified.ptr<std::uint8_t>(y);
    const auto* w = wet.ptr<std::uint8_t>(y);
    for (int x = 0; x < verified.cols; ++x)
      if (w[x]) {
        ++scores_.wet_pixels;
        if (v[x]) ++scores_.wet_false_positives;
      }
  }
}

double wet_false_positive_rate(const cv::Mat& verified, const cv::Mat& wet) {
  ShadowMaskAccumulator acc;
  acc.add_wet(verified, wet);
  return acc.scores().wet_false_positive_rate();
}

}  // namespace probeless

// Internal: the disparity search range the scene needs. The static depth model
// knows the nearest static surface; frames search up to its disparity plus a
// margin for people walking in front of it, instead of the configured range
// (96 px at full resolution covers 0.6 m at fx*B = 59 px m, where the ground
// of a mounted camera is rarely nearer than 3 m: 20 px).
//
// A new object nearer than the searched range has no true match inside it: it
// shows as matches piled up at the range's end, or as pixels of the static
// scene that suddenly have no match. Either makes the next frames search the
// whole configured range again, and so does every `recheck_frames`-th frame
// (an object the two signs miss is found within that many frames); a range
// that covers a near object seen recently is kept for `hold_frames`.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace probeless {

struct SearchRangeConfig {
  double margin_rel = 0.25;    // of the nearest static disparity: people in front of it
  int margin_px = 16;          // at full resolution, added on top
  double end_fraction = 2e-3;  // of the valid pixels, at the searched range's end: something is nearer
  // Of the static scene's pixels, newly without a match beyond their recent share.
  double lost_fraction = 0.01;
  int hold_frames = 8;      // frames an observed near disparity keeps the range wide
  int recheck_frames = 16;  // the whole range at least this often
};

class SearchRange {
 public:
  // max_px: the configured range (full-resolution px), never exceeded.
  explicit SearchRange(int max_px, SearchRangeConfig config = {});

  // After a frame: its disparity (full-resolution px, NaN = none), the range it
  // was searched with, and the static scene's disparity (NaN = none).
  void update(const cv::Mat& disparity, int searched_px, const cv::Mat& static_disparity);
  // Starts over with the whole range (a pan/tilt move, a gap, a new config).
  void reset(int max_px);

  // The range the next frames need: a multiple of 16 in [16, max_px].
  int range_px() const { return range_px_; }

 private:
  int need_px(double nearest) const;
  // Of every 2nd row and column: the pixels with a match (valid), those of
  // them at the searched range's end, the static scene's pixels, and those
  // of them without a match now (lost).
  struct Counts {
    long valid = 0, at_end = 0, static_valid = 0, lost = 0;
  };
  Counts sample(const cv::Mat& disparity, int searched_px, const cv::Mat& static_disparity);
  bool something_nearer(const Counts& counts, int searched_px);

  SearchRangeConfig config_;
  int max_px_;
  int range_px_;
  int held_frames_ = 0;                            // frames left that keep held_px_
  double held_px_ = 0;                             // the nearest disparity observed recently
  int since_full_ = 0;                             // frames since the whole range was searched
  double lost_mean_ = NAN;                         // running mean of the static pixels without a match
  std::vector<float> now_values_, static_values_;  // sample()'s finite values of the two maps
};

// The q-quantile of a map's finite values on every 2nd row and column (NaN when none).
double finite_quantile(const cv::Mat& map, double q);
// The q-quantile of finite `values` (reorders them; NaN when empty): the
// floor(q (n - 1))-th smallest, as a sort would give it.
double quantile_of(std::vector<float>& values, double q);

}  // namespace probeless

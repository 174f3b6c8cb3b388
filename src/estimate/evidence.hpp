// The estimator's temporal evidence: the vote histograms of the last
// `window_s` seconds, each frame weighted exp(-age / forgetting_s), kept as
// running sums so a frame costs one pass over the bins instead of a re-vote
// of the whole window:
//   H(t) = exp(-(t - t_prev) / tau) H(t_prev) + h_new - sum_expired exp(-age / tau) h_expired
// Each frame's own histograms are kept until it leaves the window (to remove
// it exactly); their buffers are recycled, so a steady stream allocates nothing.
#pragma once

#include "accumulator.hpp"

#include "probeless/time.hpp"

#include <deque>
#include <vector>

namespace probeless::estimate_detail {

class EvidenceWindow {
 public:
  void configure(const EstimatorConfig& config);
  void clear();

  // Decays the sums to time t and drops frames older than the window. Time
  // running backwards (a restarted replay) forgets everything.
  void advance(TimePoint t);
  // Adds one frame's screened samples (voted at weight 1 at time t).
  void add(TimePoint t, std::vector<Sample>& usable);

  const Histograms& ratio() const { return ratio_; }
  const Histograms& lines() const { return lines_; }
  std::int64_t votes() const { return votes_; }            // samples voted in the window
  std::int64_t line_votes() const { return line_votes_; }  // of which carried G
  bool empty() const { return frames_.empty(); }

  // The kept samples of the window with their temporal weight set, at most
  // `max_candidates` (deterministic stride over the window, newest included).
  void candidates(TimePoint t, std::vector<const Sample*>& out);

  const LogAxis& k_axis() const { return k_axis_; }
  const LogAxis& line_k_axis() const { return lk_axis_; }
  const LogAxis& line_s_axis() const { return ls_axis_; }

 private:
  struct Frame {
    TimePoint t;
    Histograms ratio, lines;
    std::vector<Sample> kept;
    std::int64_t votes = 0, line_votes = 0;
  };
  void subtract(const Frame& f, TimePoint t);

  EstimatorConfig cfg_;
  LogAxis k_axis_, lk_axis_, ls_axis_;
  std::deque<Frame> frames_;
  std::vector<Frame> spare_;  // recycled buffers
  Histograms ratio_, lines_;
  bool have_t_ = false;
  TimePoint sum_t_;
  std::int64_t votes_ = 0, line_votes_ = 0;
  std::vector<Sample> line_subset_;
  std::vector<std::size_t> line_index_;  // the frame's samples that carry G
};

}  // namespace probeless::estimate_detail

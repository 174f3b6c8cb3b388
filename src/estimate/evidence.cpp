// Running vote histograms with exponential forgetting (see evidence.hpp).
#include "evidence.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {
namespace {

// Every `step`-th element so that at most `limit` remain, deterministic.
void stride_copy(const std::vector<Sample>& in, int limit, std::vector<Sample>& out) {
  out.clear();
  if (static_cast<int>(in.size()) <= limit) {
    out.insert(out.end(), in.begin(), in.end());
    return;
  }
  const double step = static_cast<double>(in.size()) / limit;
  for (int i = 0; i < limit; ++i) out.push_back(in[static_cast<std::size_t>(i * step)]);
}

}  // namespace

void EvidenceWindow::configure(const EstimatorConfig& c) {
  cfg_ = c;
  k_axis_ = LogAxis(c.k_min, c.k_max, c.ratio_bins);
  lk_axis_ = LogAxis(c.k_min, c.k_max, c.line_k_bins);
  ls_axis_ = LogAxis(c.s_min, c.s_max, c.line_s_bins);
  spare_.clear();
  clear();
}

void EvidenceWindow::clear() {
  while (!frames_.empty()) {
    spare_.push_back(std::move(frames_.front()));
    frames_.pop_front();
  }
  ratio_.clear(cfg_.ratio_bins);
  lines_.clear(cfg_.line_k_bins * cfg_.line_s_bins);
  votes_ = line_votes_ = 0;
  have_t_ = false;
}

void EvidenceWindow::subtract(const Frame& f, TimePoint t) {
  const float w = static_cast<float>(std::exp(-seconds_between(f.t, t) / cfg_.forgetting_s));
  ratio_.add_scaled(f.ratio, -w);
  if (f.line_votes > 0) lines_.add_scaled(f.lines, -w);
  votes_ -= f.votes;
  line_votes_ -= f.line_votes;
}

void EvidenceWindow::advance(TimePoint t) {
  if (have_t_ && t < sum_t_) clear();
  if (have_t_ && t > sum_t_) {
    const float f = static_cast<float>(std::exp(-seconds_between(sum_t_, t) / cfg_.forgetting_s));
    for (float& v : ratio_.bins) v *= f;
    if (line_votes_ > 0)
      for (float& v : lines_.bins) v *= f;
  }
  sum_t_ = t;
  have_t_ = true;
  while (!frames_.empty() && seconds_between(frames_.front().t, t) > cfg_.window_s) {
    subtract(frames_.front(), t);
    spare_.push_back(std::move(frames_.front()));
    frames_.pop_front();
  }
  if (frames_.empty()) {  // exact zero instead of accumulated rounding
    std::fill(ratio_.bins.begin(), ratio_.bins.end(), 0.0f);
    std::fill(lines_.bins.begin(), lines_.bins.end(), 0.0f);
    votes_ = line_votes_ = 0;
  }
}

void EvidenceWindow::add(TimePoint t, std::vector<Sample>& usable) {
  if (usable.empty()) return;
  advance(t);
  Frame f;
  if (!spare_.empty()) {
    f = std::move(spare_.back());
    spare_.pop_back();
  }
  f.t = t;
  f.votes = static_cast<std::int64_t>(usable.size());
  f.ratio.clear(cfg_.ratio_bins);
  vote_ratio(usable, k_axis_, f.ratio);
  ratio_.add_scaled(f.ratio, 1.0f);

  // The 2-D vote costs line_k_bins per sample and channel: a stride subset votes.
  // Only the subset is copied: the stride is taken over the indices.
  line_index_.clear();
  for (std::size_t i = 0; i < usable.size(); ++i)
    if (usable[i].has_indirect) line_index_.push_back(i);
  f.line_votes = static_cast<std::int64_t>(line_index_.size());
  if (f.line_votes > 0) {
    const int limit = cfg_.max_line_votes;
    line_subset_.clear();
    if (static_cast<int>(line_index_.size()) > limit) {
      const double step = static_cast<double>(line_index_.size()) / limit;
      for (int i = 0; i < limit; ++i)
        line_subset_.push_back(usable[line_index_[static_cast<std::size_t>(i * step)]]);
    } else {
      for (const std::size_t i : line_index_) line_subset_.push_back(usable[i]);
    }
    f.lines.clear(cfg_.line_k_bins * cfg_.line_s_bins);
    vote_lines(line_subset_, lk_axis_, ls_axis_, f.lines);
    // Scaled to all the frame's line samples, so the 2-D and 1-D masses compare.
    const float scale = static_cast<float>(f.line_votes) / static_cast<float>(line_subset_.size());
    lines_.add_scaled(f.lines, scale);
    if (scale != 1.0f)
      for (float& v : f.lines.bins) v *= scale;
  }
  stride_copy(usable, cfg_.keep_per_frame, f.kept);
  votes_ += f.votes;
  line_votes_ += f.line_votes;
  frames_.push_back(std::move(f));
}

void EvidenceWindow::candidates(TimePoint t, std::vector<const Sample*>& out) {
  out.clear();
  std::size_t total = 0;
  for (const Frame& f : frames_) total += f.kept.size();
  const double step = total > static_cast<std::size_t>(cfg_.max_candidates)
                          ? static_cast<double>(total) / cfg_.max_candidates
                          : 1.0;
  // Walk from the newest sample backwards so the newest frame is always represented.
  double next = 0;
  std::size_t index = 0;
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) {
    const double w = std::exp(-seconds_between(it->t, t) / cfg_.forgetting_s);
    for (auto s = it->kept.rbegin(); s != it->kept.rend(); ++s, ++index) {
      if (static_cast<double>(index) < next) continue;
      next += step;
      s->weight = w;
      out.push_back(&*s);
    }
  }
}

}  // namespace probeless::estimate_detail

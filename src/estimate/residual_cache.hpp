// The residuals of the window's candidates under the fits of one frame.
//
// A frame judges the same candidates under the same fitted parameters several
// times: the inlier tolerance and the inliers of a peak, the inliers of a
// refined fit, and its BICs at the tolerances of the fits it is compared
// with. Each of these needs the residual of every candidate and channel (a
// log per value); kept here, one pass per distinct fit serves them all, and
// every judgement reads exactly the values a fresh pass would compute.
#pragma once

#include "refine.hpp"

#include <cstddef>
#include <vector>

namespace probeless::estimate_detail {

class ResidualCache {
 public:
  struct Entry {
    ModelParams params;
    LightModel model = LightModel::SunUniformSky;
    const Sample* const* samples = nullptr;  // the candidates' storage and count the entry is of
    std::size_t count = 0;
    std::vector<Residual3> residuals;  // per candidate and channel, NaN where undefined
    std::vector<double> worst;         // per candidate: largest |residual| (infinite when undefined)
  };

  // Forgets every entry (a new frame's candidates); the buffers are kept.
  void clear();
  // The residuals of `candidates` under (p, model), computed on first use.
  const Entry& of(const std::vector<const Sample*>& candidates, const ModelParams& p, LightModel model);
  std::size_t size() const { return used_; }

  // Entries kept at once; the oldest is replaced first (a frame has about 10 distinct fits).
  static constexpr std::size_t kCapacity = 16;

 private:
  std::vector<Entry> entries_ = std::vector<Entry>(kCapacity);
  std::size_t used_ = 0, next_ = 0;
};

// Same parameters, field by field (exact: a cached residual is reused only
// for the very parameters it was computed at).
bool same_params(const ModelParams& a, const ModelParams& b);

}  // namespace probeless::estimate_detail

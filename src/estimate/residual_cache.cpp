// Residuals of the candidates per distinct fit (see residual_cache.hpp).
#include "residual_cache.hpp"

#include <algorithm>
#include <cmath>

namespace probeless::estimate_detail {

bool same_params(const ModelParams& a, const ModelParams& b) {
  return a.log_k == b.log_k && a.log_s == b.log_s && a.g == b.g && a.h == b.h && a.indirect == b.indirect;
}

void ResidualCache::clear() { used_ = next_ = 0; }

const ResidualCache::Entry& ResidualCache::of(const std::vector<const Sample*>& candidates,
                                              const ModelParams& p, LightModel model) {
  for (std::size_t i = 0; i < used_; ++i) {
    const Entry& e = entries_[i];
    if (e.model == model && e.samples == candidates.data() && e.count == candidates.size() &&
        same_params(e.params, p))
      return e;
  }
  Entry& e = entries_[next_];
  next_ = (next_ + 1) % kCapacity;
  used_ = std::min(kCapacity, used_ + 1);
  e.params = p;
  e.model = model;
  e.samples = candidates.data();
  e.count = candidates.size();
  e.residuals.resize(candidates.size());
  e.worst.resize(candidates.size());
  const Predictor pred(p, model);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    Residual3& r = e.residuals[i];
    pred.residuals(*candidates[i], r);
    double w = 0;
    for (const double x : r) w = std::isfinite(x) && std::isfinite(w) ? std::max(w, std::abs(x)) : INFINITY;
    e.worst[i] = w;
  }
  return e;
}

}  // namespace probeless::estimate_detail

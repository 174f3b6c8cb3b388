// The candidates' residuals per fit: computed once per distinct fit, equal
// to a fresh pass, and never reused for other parameters or candidates.
#include "estimate/residual_cache.hpp"
#include "estimate/screening.hpp"
#include "synthetic_samples.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace probeless::estimate_detail {
namespace {

struct Candidates {
  std::vector<Sample> samples;
  std::vector<const Sample*> ptr;
  explicit Candidates(int count) {
    test::SyntheticOptions o;
    o.count = count;
    o.indirect = true;
    const test::SyntheticLight L;
    screen_samples(test::make_samples(L, o), L.sun / cv::norm(L.sun), 1.0, EstimatorConfig{}, samples);
    for (const Sample& s : samples) ptr.push_back(&s);
  }
};

ModelParams params_at(double k) {
  ModelParams p;
  for (int c = 0; c < 3; ++c) p.log_k[c] = std::log(k), p.log_s[c] = std::log(0.5);
  return p;
}

TEST(ResidualCache, ValuesAreThoseOfAFreshPass) {
  const Candidates cand(200);
  ResidualCache cache;
  const ModelParams p = params_at(2.0);
  const auto& e = cache.of(cand.ptr, p, LightModel::SunUniformSky);
  ASSERT_EQ(e.residuals.size(), cand.ptr.size());
  const Predictor pred(p, LightModel::SunUniformSky);
  for (std::size_t i = 0; i < cand.ptr.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double r = pred.residual(*cand.ptr[i], c);
      const double cached = e.residuals[i][static_cast<std::size_t>(c)];
      if (std::isfinite(r))
        EXPECT_EQ(cached, r);
      else
        EXPECT_FALSE(std::isfinite(cached));
    }
    EXPECT_EQ(e.worst[i], pred.worst(*cand.ptr[i]));
  }
}

TEST(ResidualCache, SameFitIsComputedOnceOtherFitsAgain) {
  const Candidates cand(100);
  ResidualCache cache;
  const ModelParams p = params_at(2.0);
  const auto* first = &cache.of(cand.ptr, p, LightModel::SunUniformSky);
  EXPECT_EQ(&cache.of(cand.ptr, p, LightModel::SunUniformSky), first);
  EXPECT_EQ(cache.size(), 1u);
  ModelParams q = p;
  q.log_k[2] = std::nextafter(q.log_k[2], 1.0);  // one ulp away is another fit
  EXPECT_NE(&cache.of(cand.ptr, q, LightModel::SunUniformSky), first);
  cache.of(cand.ptr, p, LightModel::SkyOnly);  // another model
  ModelParams r = p;
  r.indirect = false;
  cache.of(cand.ptr, r, LightModel::SunUniformSky);
  EXPECT_EQ(cache.size(), 4u);
  cache.clear();
  EXPECT_EQ(cache.size(), 0u);
}

TEST(ResidualCache, OtherCandidatesAreNotServedFromAnEntry) {
  const Candidates a(100), b(50);
  ResidualCache cache;
  const ModelParams p = params_at(2.0);
  EXPECT_EQ(cache.of(a.ptr, p, LightModel::SunUniformSky).residuals.size(), a.ptr.size());
  EXPECT_EQ(cache.of(b.ptr, p, LightModel::SunUniformSky).residuals.size(), b.ptr.size());
  EXPECT_EQ(cache.size(), 2u);
}

TEST(ResidualCache, KeepsAtMostItsCapacity) {
  const Candidates cand(20);
  ResidualCache cache;
  for (std::size_t i = 0; i < ResidualCache::kCapacity + 5; ++i)
    cache.of(cand.ptr, params_at(1.0 + 0.1 * static_cast<double>(i)), LightModel::SunUniformSky);
  EXPECT_EQ(cache.size(), ResidualCache::kCapacity);
  // The newest is kept, its values still right.
  const ModelParams last = params_at(1.0 + 0.1 * static_cast<double>(ResidualCache::kCapacity + 4));
  const auto& e = cache.of(cand.ptr, last, LightModel::SunUniformSky);
  EXPECT_EQ(cache.size(), ResidualCache::kCapacity);
  EXPECT_EQ(e.worst[0], Predictor(last, LightModel::SunUniformSky).worst(*cand.ptr[0]));
}

}  // namespace
}  // namespace probeless::estimate_detail

// validate(): every knob out of range is rejected with its name.
#include "probeless/estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

namespace probeless {
namespace {

// validate() throws std::invalid_argument whose message names `knob`.
void expect_rejected(const std::function<void(EstimatorConfig&)>& set, const std::string& knob) {
  EstimatorConfig c;
  set(c);
  try {
    validate(c);
    ADD_FAILURE() << knob << " accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(knob), std::string::npos) << e.what();
  }
}

TEST(EstimatorConfig, DefaultsAreValid) { EXPECT_NO_THROW(validate(EstimatorConfig{})); }

TEST(EstimatorConfig, TheEstimatorRejectsABadConfig) {
  EstimatorConfig cfg;
  cfg.albedo_prior = 0;
  EXPECT_THROW(IlluminationEstimator{cfg}, std::invalid_argument);
  IlluminationEstimator est;
  EXPECT_THROW(est.set_config(cfg), std::invalid_argument);
}

TEST(EstimatorConfig, NamesTheBadKnob) {
  expect_rejected([](EstimatorConfig& c) { c.k_min = 10, c.k_max = 1; }, "k_min");
  expect_rejected([](EstimatorConfig& c) { c.albedo_prior = 0; }, "albedo_prior");
  expect_rejected([](EstimatorConfig& c) { c.albedo_log_sigma = -0.1; }, "albedo_log_sigma");
  expect_rejected([](EstimatorConfig& c) { c.correlation_px = 0; }, "correlation_px");
  expect_rejected([](EstimatorConfig& c) { c.correlation_px = 5000; }, "correlation_px");
  expect_rejected([](EstimatorConfig& c) { c.filter_drift_per_sqrt_s = 0; }, "filter_drift_per_sqrt_s");
  expect_rejected([](EstimatorConfig& c) { c.filter_change_sigmas = NAN; }, "filter_change_sigmas");
  expect_rejected([](EstimatorConfig& c) { c.filter_change_sigmas = INFINITY; }, "filter_change_sigmas");
  expect_rejected([](EstimatorConfig& c) { c.indirect_rel_sigma = -0.1; }, "indirect_rel_sigma");
  expect_rejected([](EstimatorConfig& c) { c.indirect_rel_sigma = NAN; }, "indirect_rel_sigma");
  expect_rejected([](EstimatorConfig& c) { c.vsky_rel_sigma = -0.1; }, "vsky_rel_sigma");
  expect_rejected([](EstimatorConfig& c) { c.vsky_rel_sigma = INFINITY; }, "vsky_rel_sigma");
  expect_rejected([](EstimatorConfig& c) { c.model_switch_frames = 0; }, "model_switch_frames");
  expect_rejected([](EstimatorConfig& c) { c.bic_margin = -1; }, "bic_margin");
  expect_rejected([](EstimatorConfig& c) { c.min_sun_ratio = NAN; }, "min_sun_ratio");
  expect_rejected([](EstimatorConfig& c) { c.refine_max_iterations = 0; }, "refine_max_iterations");
}

}  // namespace
}  // namespace probeless

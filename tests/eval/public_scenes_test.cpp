// The whole pipeline (balanced preset) over each public path-traced scene,
// scored by evaluate_recording against its truth, with floors (and ceilings)
// at the figures reached, so that a regression on any one scene fails.
#include "probeless/eval.hpp"
#include "probeless/pipeline_config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>
#include <string>

#include "build_paths.hpp"

namespace probeless {
namespace {

struct SceneFloors {
  const char* name;
  double min_precision;  // NaN: no sun shadow in the scene
  double min_recall;
  double max_k_err;               // worst channel of ratio_rel_err_rgb; NaN: no sun
  double min_sun_present = 0.98;  // from the first frame with a 0.5 s predecessor
  double max_verified_fraction = 0.02;
  double max_wet_false_positive = 0.005;
  double min_coverage = NAN;                // ratio_coverage_2sigma; NaN: not asserted
  double max_gradient_fraction = NAN;       // gradient_sky_fraction on a uniform sky; NaN: not asserted
  double max_level_tracking = NAN;          // level_tracking_rel_err (auto-gain); NaN: not asserted
  double max_confidence_correlation = NAN;  // confidence_error_correlation; NaN: not asserted
};

// Every sun scene: the uncertainty is neither inflated nor overconfident
// (ratio_error_over_sigma_median, 0.22-1.01 with this revision; a calibrated
// 1-sigma gives 0.67), and no sun estimate is published with a confidence
// below the floor reached (0.056-0.126: a sun's first frames, whose inliers
// lie in a few image cells, count as few measurements), and the confidence
// does not rise with the error on the scenes where it no longer does
// (confidence_error_correlation <= 0; winter-low-sun's error grows with its
// evidence, +0.38, see docs/estimator.md "Confidence").
constexpr double kMinErrorOverSigma = 0.15;
constexpr double kMaxErrorOverSigma = 1.2;
constexpr double kMinSunConfidence = 0.05;

// Reached with this revision (docs/estimator.md's table): precision and recall
// 0.02 below, k error ceilings ~0.03 above, coverage ~0.05 below, so
// build-type rounding does not flip them. Every sky but bright-horizon's is
// uniform: the gradient model in at most a fifth of their frames.
const SceneFloors kScenes[] = {
    {.name = "courtyard-demo",
     .min_precision = 0.96,
     .min_recall = 0.90,
     .max_k_err = 0.16,
     .min_coverage = 0.9,  // 11 of 12 frames (the target)
     .max_gradient_fraction = 0.2,
     .max_confidence_correlation = 0.0},
    {.name = "agc-gusty",
     .min_precision = 0.955,
     .min_recall = 0.83,
     .max_k_err = 0.14,
     .min_coverage = 0.9,  // 11 of 12: frame 9 pairs its shadows with lit pixels from before the cloud
     .max_gradient_fraction = 0.2,
     .max_level_tracking = 0.03,
     .max_confidence_correlation = 0.0},
    {.name = "winter-low-sun",
     .min_precision = 0.975,
     .min_recall = 0.89,
     .max_k_err = 0.25,
     .min_coverage = 0.95,  // 10 of 10: red -20 % at the wall, within the albedo's spread of G's level
     .max_gradient_fraction = 0.2},
    {.name = "wet-glossy-square",
     .min_precision = 0.965,
     .min_recall = 0.86,
     .max_k_err = 0.14,
     .min_coverage = 0.95,
     .max_gradient_fraction = 0.2,
     .max_confidence_correlation = 0.0},
    {.name = "bright-horizon",
     .min_precision = 0.975,
     .min_recall = 0.92,
     .max_k_err = 0.09,
     .min_coverage = 0.95,
     .max_confidence_correlation = 0.0},
    {.name = "overcast-plaza",
     .min_precision = NAN,
     .min_recall = NAN,
     .max_k_err = NAN,
     .min_sun_present = 0.98,
     .max_verified_fraction = 1e-5},
};

// gtest prints a parameter's bytes unless told how: the scene's name.
void PrintTo(const SceneFloors& f, std::ostream* os) { *os << f.name; }

std::filesystem::path scene_dir(const std::string& name) {
  return probeless::test::source_dir() / ".." / "shared" / "data" / name;
}

double number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}

// One recording scored with a preset; the geometry is scored elsewhere and is
// costly here.
nlohmann::json evaluate_preset(const std::filesystem::path& dir, const char* preset) {
  EvalOptions options;
  options.pipeline = preset_config(preset);
  options.geometry_every = 0;
  return evaluate_recording(dir, options);
}

class PublicScene : public ::testing::TestWithParam<SceneFloors> {};

TEST_P(PublicScene, MeetsItsFloors) {
  const SceneFloors& f = GetParam();
  const auto dir = scene_dir(f.name);
  if (!std::filesystem::exists(dir / "truth.json")) {
    PROBELESS_SKIP_WITHOUT_SHARED(dir);
  }
  const nlohmann::json r = evaluate_preset(dir, "balanced");
  SCOPED_TRACE(r.dump());
  if (std::isfinite(f.min_precision)) {
    EXPECT_GE(number(r, "shadow_precision"), f.min_precision);
    EXPECT_GE(number(r, "shadow_recall"), f.min_recall);
  } else {
    EXPECT_FALSE(std::isfinite(number(r, "shadow_recall")));  // no truth shadow to find
  }
  if (std::isfinite(f.max_k_err)) {
    ASSERT_TRUE(r["ratio_rel_err_rgb"].is_array());
    for (const auto& e : r["ratio_rel_err_rgb"]) EXPECT_LE(e.get<double>(), f.max_k_err);
  }
  if (std::isfinite(f.min_coverage)) {
    EXPECT_GE(number(r, "ratio_coverage_2sigma"), f.min_coverage);
  }
  if (std::isfinite(f.max_k_err)) {
    EXPECT_GE(number(r, "ratio_error_over_sigma_median"), kMinErrorOverSigma);
    EXPECT_LE(number(r, "ratio_error_over_sigma_median"), kMaxErrorOverSigma);
    EXPECT_GE(number(r, "sun_confidence_min"), kMinSunConfidence);
  }
  if (std::isfinite(f.max_gradient_fraction)) {
    EXPECT_LE(number(r, "gradient_sky_fraction"), f.max_gradient_fraction);
  }
  if (std::isfinite(f.max_confidence_correlation)) {
    EXPECT_LE(number(r, "confidence_error_correlation"), f.max_confidence_correlation);
  }
  if (std::isfinite(f.max_level_tracking)) {
    EXPECT_LE(number(r, "level_tracking_rel_err"), f.max_level_tracking);
  }
  EXPECT_GE(number(r, "sun_present_accuracy"), f.min_sun_present);
  EXPECT_LE(number(r, "verified_pixel_fraction"), f.max_verified_fraction);
  if (r["wet_false_positive_rate"].is_number()) {
    EXPECT_LE(number(r, "wet_false_positive_rate"), f.max_wet_false_positive);
  }
}

INSTANTIATE_TEST_SUITE_P(Balanced, PublicScene, ::testing::ValuesIn(kScenes),
                         [](const ::testing::TestParamInfo<SceneFloors>& info) {
                           std::string n = info.param.name;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// The sun / no-sun decision holds on every preset: fast lets a little more of
// the walker's own sky occlusion through the shadow stage, which must not be
// read as a sun.
TEST(PublicSceneFast, OvercastHasNoSun) {
  const auto dir = scene_dir("overcast-plaza");
  if (!std::filesystem::exists(dir / "truth.json")) {
    PROBELESS_SKIP_WITHOUT_SHARED(dir);
  }
  const nlohmann::json r = evaluate_preset(dir, "fast");
  SCOPED_TRACE(r.dump());
  EXPECT_GE(number(r, "sun_present_accuracy"), 0.98);
}

// Fast's uncertainty, which misses more than balanced's (its coarser stereo,
// its fits switching between explanations of the window): the coverage of
// +-2 sigma reached with this revision, 0.05 below, and neither inflated nor
// overconfident. agc-gusty stays short of the 0.9 target: its frames 2-3,
// the sun's first, are -23 % in red at sigma 13 %, before any innovation
// shows a scatter, and frame 9 is the cloud step's differencing lag.
struct FastFloor {
  const char* name;
  double min_coverage;
};
void PrintTo(const FastFloor& f, std::ostream* os) { *os << f.name; }
const FastFloor kFastScenes[] = {{"courtyard-demo", 0.95},
                                 {"agc-gusty", 0.7},
                                 {"winter-low-sun", 0.85},
                                 {"wet-glossy-square", 0.95},
                                 {"bright-horizon", 0.95}};

class PublicSceneFastSigma : public ::testing::TestWithParam<FastFloor> {};

TEST_P(PublicSceneFastSigma, CoversTheTruth) {
  const auto dir = scene_dir(GetParam().name);
  if (!std::filesystem::exists(dir / "truth.json")) {
    PROBELESS_SKIP_WITHOUT_SHARED(dir);
  }
  const nlohmann::json r = evaluate_preset(dir, "fast");
  SCOPED_TRACE(r.dump());
  EXPECT_GE(number(r, "ratio_coverage_2sigma"), GetParam().min_coverage);
  EXPECT_GE(number(r, "ratio_error_over_sigma_median"), kMinErrorOverSigma);
  EXPECT_LE(number(r, "ratio_error_over_sigma_median"), kMaxErrorOverSigma);
}

INSTANTIATE_TEST_SUITE_P(Fast, PublicSceneFastSigma, ::testing::ValuesIn(kFastScenes),
                         [](const ::testing::TestParamInfo<FastFloor>& info) {
                           std::string n = info.param.name;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace probeless

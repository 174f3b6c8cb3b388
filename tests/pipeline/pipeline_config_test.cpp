#include "probeless/pipeline_config.hpp"
#include "probeless/error.hpp"
#include "probeless/stage_configs.hpp"

#include <gmock/gmock.h>

using namespace probeless;
using ::testing::HasSubstr;

namespace {

PipelineConfig parse(const std::string& text) {
  return parse_pipeline_config(toml::parse(std::string_view(text), std::string_view("test.toml")),
                               "test.toml");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PipelineConfig, PresetsDifferAndValidate) {
  for (const auto& name : preset_names()) {
    const PipelineConfig c = preset_config(name);
    EXPECT_EQ(c.preset, name);
    EXPECT_NO_THROW(validate(c)) << name;
  }
  const auto fast = preset_config("fast"), accurate = preset_config("accurate");
  EXPECT_LT(fast.processing_scale, accurate.processing_scale);
  EXPECT_LT(fast.vsky_directions, accurate.vsky_directions);
  EXPECT_LT(fast.max_votes, accurate.max_votes);
  // The coarser V_sky's shared error is wider, and reaches the estimator.
  EXPECT_GT(fast.vsky_rel_sigma, accurate.vsky_rel_sigma);
  EXPECT_DOUBLE_EQ(estimator_config(fast).vsky_rel_sigma, fast.vsky_rel_sigma);
  EXPECT_THROW(preset_config("turbo"), std::invalid_argument);
}

TEST(PipelineConfig, MissingTableGivesBalanced) {
  const PipelineConfig c = parse("[service]\nx = 1\n");
  EXPECT_EQ(c.preset, "balanced");
}

TEST(PipelineConfig, KnobsOverrideThePreset) {
  const PipelineConfig c = parse(
      "[pipeline]\npreset = \"fast\"\n[pipeline.disparity]\nmethod = \"sgbm\"\nprocessing_scale = 0.25\n"
      "[pipeline.estimate]\nrobust_refinement = false\nvsky_rel_sigma = 0.2\nrefine_max_iterations = 300\n"
      "[pipeline.sun]\ndelta_t_s = "
      "69.2\n"
      "[pipeline.normals]\ngravity_snap_deg = 0.0\n[pipeline.vsky]\nmin_interval_s = 0.5\n"
      "join_after_s = 1.5\n");
  EXPECT_EQ(c.preset, "fast");
  EXPECT_EQ(c.disparity_method, "sgbm");
  EXPECT_DOUBLE_EQ(c.processing_scale, 0.25);
  EXPECT_FALSE(c.robust_refinement);
  EXPECT_DOUBLE_EQ(c.normal_gravity_snap_deg, 0.0);
  EXPECT_DOUBLE_EQ(c.vsky_rel_sigma, 0.2);
  EXPECT_EQ(c.refine_max_iterations, 300);
  EXPECT_EQ(estimator_config(c).refine_max_iterations, 300);
  EXPECT_DOUBLE_EQ(c.vsky_min_interval_s, 0.5);
  EXPECT_DOUBLE_EQ(c.vsky_join_after_s, 1.5);
  EXPECT_EQ(c.vsky_directions, preset_config("fast").vsky_directions);  // untouched knob keeps the preset's
  ASSERT_TRUE(c.delta_t_s);
  EXPECT_DOUBLE_EQ(*c.delta_t_s, 69.2);
}

TEST(PipelineConfig, TheGathersFrontFaceRuleReachesItsConfig) {
  const VskyConfig off = gather_config(parse("[pipeline.estimate]\ngather_sky_front_faces = true\n"));
  EXPECT_FALSE(off.front_faces_only);
  EXPECT_FALSE(off.sky_front_faces_only) << "the sky's part only with the rule itself";
  const PipelineConfig c = parse(
      "[pipeline.estimate]\ngather_front_faces = true\nback_face_margin_deg = 12.5\n"
      "gather_sky_front_faces = true\n");
  const VskyConfig g = gather_config(c);
  EXPECT_TRUE(g.front_faces_only);
  EXPECT_TRUE(g.sky_front_faces_only);
  EXPECT_FLOAT_EQ(g.back_face_margin_deg, 12.5f);
  EXPECT_FALSE(vsky_config(c).front_faces_only) << "the dense V_sky does not take it";
  EXPECT_THAT(error_of("[pipeline.estimate]\nback_face_margin_deg = 95.0\n"),
              HasSubstr("estimate.back_face_margin_deg"));
}

TEST(PipelineConfig, TheAlbedoPriorReachesTheEstimator) {
  EXPECT_DOUBLE_EQ(estimator_config(parse("[pipeline.estimate]\nalbedo_prior = 0.37\n")).albedo_prior, 0.37);
  EXPECT_DOUBLE_EQ(estimator_config(preset_config("balanced")).albedo_prior, EstimatorConfig{}.albedo_prior);
  EXPECT_THAT(error_of("[pipeline.estimate]\nalbedo_prior = 0.0\n"), HasSubstr("estimate.albedo_prior"));
}

TEST(PipelineConfig, ErrorsNameFileLineAndKey) {
  EXPECT_THAT(error_of("[pipeline]\npreset = \"turbo\"\n"), HasSubstr("test.toml:2: pipeline.preset"));
  EXPECT_THAT(error_of("[pipeline]\n[pipeline.disparity]\nmethdo = \"bm\"\n"),
              HasSubstr("test.toml:3: pipeline.disparity.methdo: unknown key"));
  EXPECT_THAT(error_of("[pipeline.vsky]\ndirections = \"many\"\n"),
              HasSubstr("test.toml:2: pipeline.vsky.directions: expected an integer"));
  EXPECT_THAT(error_of("[pipeline.disparity]\n\nmethod = \"magic\"\n"),
              HasSubstr("test.toml:3: pipeline.disparity.method: \"magic\" is not one of"));
  EXPECT_THAT(error_of("[pipeline.disparity]\nblock_size = 4\n"), HasSubstr("block_size: must be odd"));
  EXPECT_THAT(
      error_of("[pipeline.disparity]\n\nprocessing_scale = 0.3\n"),
      HasSubstr("test.toml:3: pipeline.disparity.processing_scale: 0.300000 is not one of 1, 0.5, 0.25"));
  EXPECT_THAT(error_of("[pipeline]\nspeed = 3\n"), HasSubstr("pipeline.speed: unknown key"));
  EXPECT_THAT(error_of("[pipeline.normals]\ngravity_snap_deg = 60.0\n"), HasSubstr("gravity_snap_deg"));
  EXPECT_THAT(error_of("pipeline = 3\n"), HasSubstr("pipeline: expected a table"));
  EXPECT_THAT(error_of("[pipeline.estimate]\nrobust_refinement = 1\n"), HasSubstr("expected true or false"));
  EXPECT_THAT(error_of("[pipeline.estimate]\nvsky_rel_sigma = -0.1\n"), HasSubstr("estimate.vsky_rel_sigma"));
  EXPECT_THAT(error_of("[pipeline.vsky]\nmin_interval_s = -1.0\n"), HasSubstr("vsky.min_interval_s"));
  EXPECT_THAT(error_of("[pipeline.vsky]\njoin_after_s = -0.5\n"), HasSubstr("vsky.join_after_s"));
}

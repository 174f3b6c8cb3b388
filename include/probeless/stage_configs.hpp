// The pipeline's knobs (PipelineConfig) mapped onto each stage's own
// configuration struct: one place decides what a preset means to a stage, for
// the pipeline and for tools that run one stage alone (probeless bench).
#pragma once

#include "probeless/estimate.hpp"
#include "probeless/geometry.hpp"
#include "probeless/pipeline_config.hpp"
#include "probeless/pose.hpp"
#include "probeless/response.hpp"
#include "probeless/shadow.hpp"
#include "probeless/sun.hpp"

namespace probeless {

ResponseConfig response_config(const PipelineConfig& c);
DisparityConfig disparity_config(const PipelineConfig& c);
NormalConfig normal_config(const PipelineConfig& c);
VskyConfig vsky_config(const PipelineConfig& c);
VskyConfig gather_config(const PipelineConfig& c);
ShadowConfig shadow_config(const PipelineConfig& c);
EstimatorConfig estimator_config(const PipelineConfig& c);
SolarOptions solar_options(const PipelineConfig& c);
PanTiltCalibration pan_tilt_calibration(const PipelineConfig& c);

}  // namespace probeless

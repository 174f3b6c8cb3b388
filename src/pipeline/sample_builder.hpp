// Internal: verified shadow pixels + geometry -> the estimator's ShadowSamples.
#pragma once

#include "pipeline/gather_maps.hpp"
#include "probeless/geometry.hpp"
#include "probeless/illumination.hpp"
#include "probeless/shadow_types.hpp"

#include <vector>

namespace probeless {

struct SampleBuilderConfig {
  int max_samples = 4000;  // vote subsampling: a deterministic stride over the observations
  bool indirect = true;    // gather indirect light (else only V_sky)
  VskyConfig gather;       // hemisphere directions and march
};

// Builds one sample per (subsampled) observation with a finite normal. V_sky,
// the sky moment and the indirect light come from a hemisphere gather in `now`
// (the shadowed frame, moving object included) and in `lit` (the reference
// frame; when null, the shadowed frame's values stand in for it).
std::vector<ShadowSample> build_samples(const ShadowFrameResult& shadows, const cv::Mat& normals_world,
                                        const GatherMaps& now, const GatherMaps* lit,
                                        const SampleBuilderConfig& config);

}  // namespace probeless

// One frame's context over a window filled with synthetic samples of a known
// light, for the tests of the estimate's steps (attempt, sky_fit, ...).
#pragma once

#include "estimate/frame_context.hpp"
#include "estimate/screening.hpp"
#include "synthetic_samples.hpp"

#include <memory>

namespace probeless::test {

struct FrameFixture {
  EstimatorConfig cfg;
  estimate_detail::EvidenceWindow window;
  std::vector<estimate_detail::Sample> usable;
  std::vector<const estimate_detail::Sample*> candidates;
  ExposureInput exposure;
  estimate_detail::PreviousFit previous;
  estimate_detail::FrameBuffers buffers;
  TimePoint t{};
  double sun_z = 1;

  // One frame of samples of `light` at time t (the window holds only it).
  FrameFixture(const SyntheticLight& light, const SyntheticOptions& options, EstimatorConfig config = {})
      : cfg(config) {
    window.configure(cfg);
    const cv::Vec3d s = light.sun / cv::norm(light.sun);
    sun_z = s[2];
    estimate_detail::screen_samples(make_samples(light, options), s, 1.0, cfg, usable);
    window.advance(t);
    window.add(t, usable);
    window.candidates(t, candidates);
  }
  estimate_detail::FrameContext context() {
    return {cfg,      window,   candidates, estimate_detail::cell_fraction(candidates), t, sun_z,
            exposure, previous, buffers};
  }
};

}  // namespace probeless::test

// What one frame's sun estimate reads, handed to each of its steps (attempt,
// attempt_choice, sky_fit, published_sigma, frame_level): the evidence window
// and its candidates, the configuration, the frame's inputs and the state
// carried from the previous frame. The steps are free functions of this
// context so each can be tested on its own inputs, without an estimator.
#pragma once

#include "evidence.hpp"
#include "refine.hpp"
#include "residual_cache.hpp"

#include "probeless/estimate.hpp"
#include "probeless/time.hpp"

#include <vector>

namespace probeless::estimate_detail {

// The last refined fit: the next frame's warm start when its peak has not moved.
struct PreviousFit {
  bool have = false;
  ModelParams params;
};

// Work buffers reused from frame to frame, so a steady stream allocates little.
struct FrameBuffers {
  std::vector<const Sample*> fit_set;  // the refinement's samples (a stride of the inliers)
  std::vector<double> spread;          // residuals for the inlier tolerance
  ResidualCache residuals;             // the candidates' residuals per fit, this frame's
};

struct FrameContext {
  const EstimatorConfig& cfg;
  const EvidenceWindow& window;
  // The window's kept samples with their temporal weight set (EvidenceWindow::candidates).
  const std::vector<const Sample*>& candidates;
  // Distinct image cells per candidate (cell_fraction): what the BICs count.
  double eff = 1;
  TimePoint t;
  double sun_z = 1;               // the sun direction's up component
  const ExposureInput& exposure;  // this frame's exposure (level, frame median)
  const PreviousFit& previous;
  FrameBuffers& buffers;
};

}  // namespace probeless::estimate_detail

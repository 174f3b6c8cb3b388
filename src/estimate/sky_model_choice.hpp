// The choice between the uniform and the gradient sky, stable across frames.
//
// Each frame's evidence is the BIC difference d = BIC_uniform - BIC_gradient
// over the window's candidates, with the samples counted as image cells
// (refine.hpp: neighbouring samples share their errors, so ~10 k pixels are
// worth a few hundred independent samples and d is no longer 1-100 from
// noise). The published sky changes only when the other model is favoured by
// more than `margin` in `frames` consecutive frames: one frame's swing does
// not switch it, a persistent one does (after `frames` frames).
#pragma once

#include "probeless/illumination.hpp"

namespace probeless::estimate_detail {

class SkyModelChoice {
 public:
  // The sky model to publish given this frame's BIC difference
  // (bic_uniform - bic_gradient; NaN when the gradient was not fitted).
  LightModel decide(double bic_uniform_minus_gradient, double margin, int frames);
  void reset() { current_ = LightModel::SunUniformSky, streak_ = 0; }
  LightModel current() const { return current_; }

 private:
  LightModel current_ = LightModel::SunUniformSky;
  int streak_ = 0;  // consecutive frames favouring the other model
};

}  // namespace probeless::estimate_detail

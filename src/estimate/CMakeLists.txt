probeless_stage(estimate
  SOURCES sample_model.cpp screening.cpp accumulator.cpp evidence.cpp refine.cpp residual_cache.cpp attempt.cpp attempt_choice.cpp sky_fit.cpp published_sigma.cpp frame_level.cpp level.cpp level_bracket.cpp level_history.cpp confidence.cpp output.cpp sun_presence.cpp ratio_filter.cpp sky_model_choice.cpp config.cpp estimator.cpp sh.cpp
          estimate_metrics.cpp
  DEPENDS probeless_recording Ceres::ceres ${OpenCV_LIBS})

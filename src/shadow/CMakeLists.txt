probeless_stage(shadow
  SOURCES frame_history.cpp noise_estimate.cpp blue_shift_vote.cpp sun_sky_ratio_vote.cpp shadow_detector.cpp debug_images.cpp
          shadow_metrics.cpp pixel_class.cpp quantisation_noise.cpp view_consistency.cpp depth_change.cpp colour_change.cpp
          point_box_sums.cpp select.cpp
  DEPENDS probeless_recording ${OpenCV_LIBS})

probeless_test(shadow_tests
  SOURCES shadow_detector_test.cpp frame_history_test.cpp noise_estimate_test.cpp blue_shift_vote_test.cpp
          sun_sky_ratio_vote_test.cpp quantisation_noise_test.cpp view_consistency_test.cpp
          debug_images_test.cpp shadow_metrics_test.cpp courtyard_demo_test.cpp courtyard_stereo_test.cpp
          shadow_detector_exposure_test.cpp depth_change_test.cpp colour_change_test.cpp
          shadow_detector_passes_test.cpp point_box_sums_test.cpp select_test.cpp
  DEPENDS probeless_shadow probeless_geometry)

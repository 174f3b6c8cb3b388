probeless_test(estimate_tests
  SOURCES estimator_test.cpp attempt_test.cpp attempt_choice_test.cpp sky_fit_test.cpp published_sigma_test.cpp frame_level_test.cpp sun_presence_test.cpp ratio_filter_test.cpp sky_model_choice_test.cpp sample_model_test.cpp screening_test.cpp level_history_test.cpp level_test.cpp level_bracket_test.cpp confidence_test.cpp config_test.cpp sh_test.cpp output_test.cpp metrics_test.cpp units_test.cpp solver_test.cpp residual_cache_test.cpp accumulator_test.cpp
          courtyard_truth_test.cpp
  DEPENDS probeless_estimate probeless_geometry nlohmann_json::nlohmann_json)

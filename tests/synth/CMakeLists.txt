probeless_test(synth_tests
  SOURCES primitives_test.cpp scene_test.cpp texture_test.cpp sky_sampling_test.cpp sky_shape_test.cpp camera_test.cpp
          sun_setup_test.cpp image_formation_test.cpp renderer_test.cpp truth_test.cpp options_test.cpp
          synth_test.cpp
  DEPENDS probeless_synth probeless_recording)

probeless_test(pipeline_tests
  SOURCES pipeline_config_test.cpp static_depth_test.cpp gather_maps_test.cpp pipeline_test.cpp pipeline_runner_test.cpp
          frame_measures_test.cpp search_range_test.cpp static_scene_updates_test.cpp mat_pool_test.cpp
          sample_builder_test.cpp occluder_radiance_test.cpp
  DEPENDS probeless_pipeline probeless_synth probeless_publish)

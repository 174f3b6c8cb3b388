probeless_test(pipeline_tests
  SOURCES pipeline_config_test.cpp
  DEPENDS probeless_pipeline)

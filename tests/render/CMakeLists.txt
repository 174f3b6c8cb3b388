probeless_test(render_tests
  SOURCES scene_model_test.cpp
  DEPENDS probeless_render)

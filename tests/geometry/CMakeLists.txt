probeless_test(geometry_tests
  SOURCES disparity_test.cpp wls_filter_test.cpp depth_test.cpp normals_test.cpp hemisphere_test.cpp hemisphere_marcher_test.cpp static_geometry_cache_test.cpp sky_view_field_test.cpp
          frame_geometry_test.cpp geometry_metrics_test.cpp demo_geometry_test.cpp
          indirect_diagnostic_test.cpp sun_visibility_test.cpp
  DEPENDS probeless_geometry)

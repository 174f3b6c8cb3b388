probeless_stage(geometry
  SOURCES disparity.cpp wls_filter.cpp depth.cpp normals.cpp hemisphere_marcher.cpp hemisphere.cpp sky_view_factor.cpp sky_view_field.cpp sun_visibility.cpp
          static_geometry_cache.cpp
          frame_geometry.cpp geometry_metrics.cpp
  DEPENDS probeless_recording ${OpenCV_LIBS} PkgConfig::FLANN)

probeless_stage(pipeline
  SOURCES pipeline_config.cpp toml_fields.cpp stage_configs.cpp static_depth.cpp search_range.cpp gather_maps.cpp
          sample_builder.cpp occluder_radiance.cpp frame_measures.cpp static_scene_updates.cpp pipeline.cpp pipeline_runner.cpp
  DEPENDS probeless_recording probeless_geometry probeless_sun probeless_shadow probeless_estimate
          PkgConfig::TOMLPP Threads::Threads)

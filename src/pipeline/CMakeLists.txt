probeless_stage(pipeline
  SOURCES pipeline_config.cpp toml_fields.cpp
  DEPENDS probeless_recording PkgConfig::TOMLPP)

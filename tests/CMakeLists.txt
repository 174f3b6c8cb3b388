# One test directory per stage, mirroring src/ (and drivers/).
foreach(stage recording geometry sun shadow estimate pipeline publish client drivers synth eval service cli)
  add_subdirectory(${stage})
endforeach()

# The synthetic recording renderer (probeless synth). solar_position() comes
# from the sun stage when it is built; without it the sun must be given.
set(synth_depends probeless_recording probeless_geometry nlohmann_json::nlohmann_json ${OpenCV_LIBS})
if(TARGET probeless_sun)
  list(APPEND synth_depends probeless_sun)
endif()
probeless_stage(synth
  SOURCES primitives.cpp scene.cpp texture.cpp sky_sampling.cpp camera.cpp sun_setup.cpp
          image_formation.cpp renderer.cpp truth_images.cpp truth_json.cpp options.cpp synth.cpp
  DEPENDS ${synth_depends})
target_compile_definitions(probeless_synth PRIVATE PROBELESS_SYNTH_HAVE_SOLAR=$<BOOL:$<TARGET_EXISTS:probeless_sun>>)

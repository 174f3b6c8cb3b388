# The synthetic recording renderer (probeless synth); the sun's position comes
# from the sun stage's solar_position() unless given.
probeless_stage(synth
  SOURCES primitives.cpp scene.cpp texture.cpp sky_sampling.cpp sky_shape.cpp camera.cpp sun_setup.cpp
          image_formation.cpp renderer.cpp truth_images.cpp truth_json.cpp options.cpp synth.cpp
  DEPENDS probeless_recording probeless_geometry probeless_sun nlohmann_json::nlohmann_json ${OpenCV_LIBS})

# The static scene for renderers: decimated mesh and albedo map (section 7 of
# the estimator's paper), from the pipeline's snapshot and the estimate.
probeless_stage(render
  SOURCES scene_grid.cpp scene_model.cpp
  DEPENDS probeless_geometry ${OpenCV_LIBS})

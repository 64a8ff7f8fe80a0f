# activecal::simulation - scenarios, the simulator, posture sampling and the
# renderer of image datasets.
add_library(activecal_simulation
  posture_sampling.cc
  render.cc
  render_dataset.cc
  simulate.cc)
add_library(activecal::simulation ALIAS activecal_simulation)
target_link_libraries(activecal_simulation PUBLIC activecal::dataset opencv_core
  PRIVATE yaml-cpp opencv_imgproc)

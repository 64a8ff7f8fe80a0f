# activecal::experiments - Monte Carlo experiments over scenarios and the
# active-calibration experiment.
add_library(activecal_experiments
  experiment.cc
  random_scene.cc
  parallel_trials.cc
  posture_experiment.cc)
add_library(activecal::experiments ALIAS activecal_experiments)
target_link_libraries(activecal_experiments PUBLIC activecal::planning PRIVATE opencv_core)

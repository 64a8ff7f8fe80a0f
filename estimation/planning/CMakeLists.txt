# activecal::planning - the posture planner (predicted station covariance of
# candidate postures) and the active-calibration loop.
add_library(activecal_planning
  posture_loop.cc
  posture_planner.cc)
add_library(activecal::planning ALIAS activecal_planning)
target_link_libraries(activecal_planning PUBLIC activecal::refine activecal::simulation)

# activecal::refine - the joint refinement: the frame chain on Jets, one cost
# per residual (costs/), the problem, its information (Fisher, Schur over the
# stations), observability, the Cramer-Rao bound, seeds, the refinement
# driver, covariance, the OpenCV baseline, the calibration that runs the
# closed form then the refinement, and its result file (activecal-result/1).
add_library(activecal_refine
  calibration.cc
  chi_square.cc
  convention_check.cc
  covariance.cc
  exports.cc
  global_search.cc
  motion_strength.cc
  cramer_rao.cc
  information.cc
  observability.cc
  opencv_baseline.cc
  options.cc
  problem.cc
  refine.cc
  result.cc
  robot_noise.cc
  seeds.cc
  uncertainty.cc)
add_library(activecal::refine ALIAS activecal_refine)
target_link_libraries(activecal_refine PUBLIC activecal::closed_form Ceres::ceres
  PRIVATE yaml-cpp opencv_core opencv_calib3d)

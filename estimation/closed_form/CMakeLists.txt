# activecal::closed_form - the paper's closed forms: lines and points
# (eqs. 9-26, RANSAC), circles and spheres (eqs. 27-30), the whole dataset's
# seed, the closed form of the whole chain. Ceres only for the two local fits of
# one conic (an ellipse to its edge points, a circle of known radius to its
# views), never the full problem; IPPE (planar landmarks) or OpenCV's SQPNP for a
# view's pose once the intrinsics are known.
add_library(activecal_closed_form
  chain_closed_form.cc
  chain_residuals.cc
  circle_pose.cc
  circle_refine.cc
  closed_form_seed.cc
  conic_refine.cc
  conic_views.cc
  hand_eye.cc
  line_solver.cc
  minimize_1d.cc
  planar_intrinsics.cc
  planar_pose.cc
  point_thinning.cc
  station_pose.cc)
add_library(activecal::closed_form ALIAS activecal_closed_form)
target_link_libraries(activecal_closed_form PUBLIC activecal::dataset Ceres::ceres PRIVATE opencv_calib3d)

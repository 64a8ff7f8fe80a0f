# activecal::closed_form - the paper's closed forms: lines and points
# (eqs. 9-26, RANSAC), circles and spheres (eqs. 27-30), the whole dataset's
# seed. Ceres only for the two local fits of one conic (an ellipse to its edge
# points, a circle of known radius to its views), never the full problem.
add_library(activecal_closed_form
  circle_pose.cc
  circle_refine.cc
  closed_form_seed.cc
  conic_refine.cc
  line_solver.cc)
add_library(activecal::closed_form ALIAS activecal_closed_form)
target_link_libraries(activecal_closed_form PUBLIC activecal::dataset Ceres::ceres)

# estimation/: one library per concern, in dependency order (each folder may
# include only the folders it links; tests/layout/check_includes.cmake
# enforces it at configure time and in the suite):
#
#   io           -> geometry
#   dataset      -> io, geometry, kinematics
#   closed_form  -> dataset
#   simulation   -> dataset
#   detection    -> dataset
#   recording    -> detection (ROS bags: librosbag-storage, tf2)
#   refine       -> closed_form, dataset
#   report       -> refine, detection
#   planning     -> refine, simulation
#   experiments  -> planning, refine, simulation, closed_form
add_subdirectory(io)
add_subdirectory(dataset)
add_subdirectory(closed_form)
add_subdirectory(simulation)
add_subdirectory(detection)
add_subdirectory(recording)
add_subdirectory(refine)
add_subdirectory(report)
add_subdirectory(planning)
add_subdirectory(experiments)

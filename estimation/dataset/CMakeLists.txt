# activecal::dataset - the dataset contract (datasets/FORMAT.md): its structs,
# reader and writer, the target layouts, estimates and their errors, the
# users' pose and camera files; every file read and written through
# estimation/io/.
add_library(activecal_dataset
  camera_formats.cc
  dataset.cc
  dataset_io.cc
  estimate.cc
  pose_formats.cc
  section_readers.cc
  target_layout.cc
  threads.cc)
add_library(activecal::dataset ALIAS activecal_dataset)
target_link_libraries(activecal_dataset PUBLIC activecal::kinematics activecal::io yaml-cpp glog::glog opencv_core)

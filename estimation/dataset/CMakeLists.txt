# activecal::dataset - the dataset contract (datasets/FORMAT.md): its structs,
# reader and writer, the target layouts, estimates and their errors, JSON, the
# YAML reading and writing layer the other file readers and writers share, the
# input guard every file a program reads goes through, and strict numbers.
add_library(activecal_dataset
  dataset.cc
  dataset_io.cc
  estimate.cc
  input_guard.cc
  json_emit.cc
  pose_formats.cc
  section_readers.cc
  strict_number.cc
  target_layout.cc
  yaml_reader.cc
  yaml_writer.cc)
add_library(activecal::dataset ALIAS activecal_dataset)
target_link_libraries(activecal_dataset PUBLIC activecal::kinematics yaml-cpp glog::glog PRIVATE opencv_core)

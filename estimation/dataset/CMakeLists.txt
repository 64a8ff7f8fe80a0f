# activecal::dataset - the dataset contract (datasets/FORMAT.md): its structs,
# reader and writer, the target layouts, estimates and their errors, JSON.
add_library(activecal_dataset
  dataset.cc
  dataset_io.cc
  estimate.cc
  json_emit.cc
  target_layout.cc
  yaml_util.cc)
add_library(activecal::dataset ALIAS activecal_dataset)
target_link_libraries(activecal_dataset PUBLIC activecal::kinematics yaml-cpp glog::glog)

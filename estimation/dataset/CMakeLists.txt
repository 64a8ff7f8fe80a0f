# activecal::dataset - the dataset contract (datasets/FORMAT.md): its structs,
# reader and writer, the target layouts, estimates and their errors, JSON, the
# YAML reading and writing layer the other file readers and writers share, the
# input guard every file a program reads goes through, strict numbers, and the
# image codecs (image_codec.h).
add_library(activecal_dataset
  camera_formats.cc
  dataset.cc
  dataset_io.cc
  estimate.cc
  image_codec.cc
  input_guard.cc
  json_emit.cc
  plain_yaml.cc
  pose_formats.cc
  section_readers.cc
  strict_number.cc
  target_layout.cc
  threads.cc
  yaml_reader.cc
  yaml_writer.cc)
add_library(activecal::dataset ALIAS activecal_dataset)
target_link_libraries(activecal_dataset PUBLIC activecal::kinematics yaml-cpp glog::glog opencv_core
  PRIVATE ${CMAKE_DL_LIBS})

# OpenCV's image codecs as a module loaded on the first image
# (image_codec.h says why): the only target that links opencv_imgcodecs. It
# is written beside the programs, and its path in this build is compiled into
# the loader for the tests and benchmarks that run from other folders.
add_library(activecal_image_codec MODULE image_codec_module.cc)
target_include_directories(activecal_image_codec PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(activecal_image_codec PRIVATE opencv_core opencv_imgcodecs)
set_target_properties(activecal_image_codec PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(ACTIVECAL_FUZZ)
  # Glue around uninstrumented OpenCV: nothing for the fuzzers to cover.
  target_compile_options(activecal_image_codec PRIVATE -fno-sanitize=fuzzer-no-link)
endif()
add_dependencies(activecal_dataset activecal_image_codec)
set_source_files_properties(image_codec.cc PROPERTIES
  COMPILE_DEFINITIONS "ACTIVECAL_IMAGE_CODEC_MODULE=\"${PROJECT_BINARY_DIR}/bin/libactivecal_image_codec.so\";ACTIVECAL_INSTALLED_IMAGE_CODEC_MODULE=\"${CMAKE_INSTALL_FULL_LIBDIR}/activecal/libactivecal_image_codec.so\";ACTIVECAL_INSTALL_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\"")
install(TARGETS activecal_image_codec LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/activecal COMPONENT runtime)

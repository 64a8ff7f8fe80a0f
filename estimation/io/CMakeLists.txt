# activecal::io - the one way in and out: the input guard every file a
# program reads goes through (input_guard.h: regular files only, size
# limits, no FIFO, device or /proc file), strict numbers, the YAML and JSON
# readers and writers the other file readers share, and OpenCV's image
# codecs (image_codec.h). No other library opens a file to read it
# (tests/layout/check_opens.cmake); dataset/ above it keeps the contract.
add_library(activecal_io
  image_codec.cc
  input_guard.cc
  json_emit.cc
  plain_yaml.cc
  strict_number.cc
  yaml_reader.cc
  yaml_writer.cc)
add_library(activecal::io ALIAS activecal_io)
target_link_libraries(activecal_io PUBLIC activecal::geometry yaml-cpp glog::glog opencv_core PRIVATE ${CMAKE_DL_LIBS})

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
add_dependencies(activecal_io activecal_image_codec)
set_source_files_properties(image_codec.cc PROPERTIES
  COMPILE_DEFINITIONS "ACTIVECAL_IMAGE_CODEC_MODULE=\"${PROJECT_BINARY_DIR}/bin/libactivecal_image_codec.so\";ACTIVECAL_INSTALLED_IMAGE_CODEC_MODULE=\"${CMAKE_INSTALL_FULL_LIBDIR}/activecal/libactivecal_image_codec.so\";ACTIVECAL_INSTALL_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\"")
install(TARGETS activecal_image_codec LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/activecal COMPONENT runtime)

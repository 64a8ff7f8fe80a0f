# activecal::recording - hand-eye data from recordings: the still frames of a
# ROS 1 bag with the hand's pose from /tf (bag_import.h), chosen by
# still_frames.h, and the camera-to-robot time offset (time_offset.h). The
# bag container is Debian's librosbag-storage-dev (its chunks checked first
# with libbz2 and roslz4), the lookups libtf2-dev; their headers stay in
# the .cc files (the public headers are ROS-free).
add_library(activecal_recording
  bag_import.cc
  bag_sources.cc
  still_frames.cc
  time_offset.cc)
add_library(activecal::recording ALIAS activecal_recording)
# rosbag/bag.h reaches pluginlib, class_loader, rcpputils, rcutils and
# ament_index_cpp through the nested include folders Debian installs them
# in; the packages ship no CMake or pkg-config file that names them all.
set(activecal_ros_include_dirs "")
foreach(header pluginlib/class_loader.hpp class_loader/class_loader.hpp rcpputils/shared_library.hpp
       rcutils/types.h ament_index_cpp/get_package_prefix.hpp)
  get_filename_component(pkg ${header} DIRECTORY)
  find_path(activecal_${pkg}_include NAMES ${header} PATHS /usr/include/${pkg} NO_DEFAULT_PATH)
  if(NOT activecal_${pkg}_include)
    message(FATAL_ERROR "${pkg}'s headers not found: run scripts/install-deps.sh (librosbag-dev)")
  endif()
  list(APPEND activecal_ros_include_dirs ${activecal_${pkg}_include})
endforeach()
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common tf2 console_bridge roslz4 bz2 sqlite3 zstd lz4)
  find_library(activecal_lib_${lib} ${lib} REQUIRED)
endforeach()
# The ROS 1 libraries as one target: the reader's, and the tests' (their
# bags are written by rosbag::Bag itself, tests/estimation/recording/ros1_bag_writer.h).
add_library(activecal_ros1 INTERFACE)
target_include_directories(activecal_ros1 SYSTEM INTERFACE ${activecal_ros_include_dirs})
target_link_libraries(activecal_ros1 INTERFACE ${activecal_lib_rosbag_storage} ${activecal_lib_roscpp_serialization}
  ${activecal_lib_rostime} ${activecal_lib_cpp_common} ${activecal_lib_tf2} ${activecal_lib_console_bridge}
  ${activecal_lib_roslz4} ${activecal_lib_bz2} ${activecal_lib_sqlite3} ${activecal_lib_zstd} ${activecal_lib_lz4})
target_link_libraries(activecal_recording PUBLIC activecal::detection
  PRIVATE opencv_core opencv_imgproc opencv_calib3d activecal_ros1)

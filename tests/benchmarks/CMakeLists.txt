# Google Benchmark programs: speed is measured here and reported in notes,
# never asserted in tests. Not run by ctest.
function(activecal_benchmark name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

activecal_benchmark(bundle_benchmark activecal::refine activecal::simulation)
activecal_benchmark(conic_fit_benchmark activecal::closed_form opencv_imgproc)
activecal_benchmark(line_solver_benchmark activecal::closed_form opencv_calib3d)
activecal_benchmark(render_detect_benchmark activecal::detection activecal::simulation opencv_calib3d)
activecal_benchmark(calibrate_benchmark activecal::simulation activecal::dataset opencv_calib3d opencv_imgcodecs
  opencv_imgproc yaml-cpp)
# The programs it times (build/bin), overridable by $ACTIVECAL_CALIBRATE.
target_compile_definitions(calibrate_benchmark PRIVATE ACTIVECAL_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
activecal_benchmark(chessboard_detector_benchmark activecal::detection activecal::simulation opencv_calib3d
  opencv_imgcodecs opencv_imgproc)
# The real sets are read from ../shared/datasets/real beside the checkout.
target_compile_definitions(chessboard_detector_benchmark PRIVATE ACTIVECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
activecal_benchmark(framed_board_benchmark activecal::detection activecal::simulation opencv_calib3d opencv_imgproc)
# ROS 1 bags written by rosbag::Bag (tests/estimation/recording/ros1_bag_writer.h).
activecal_benchmark(bag_read_benchmark activecal::recording activecal_ros1 opencv_imgcodecs)
